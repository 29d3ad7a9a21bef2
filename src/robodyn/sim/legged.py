"""Legged robots under whole-body control, simulated with hard contacts.

Two scenarios, each returning a :class:`LeggedRun` (the log, the controller and the
figures that say whether it worked):

- :func:`anymal`: ANYmal C (example-robot-data) standing on four feet under the
  hierarchical QP (equations of motion, fixed feet, friction cones μ, torque limits;
  base pose; posture; minimal torque and force), tracking a base ``motion``:
  "stand", "height" (a 5 cm height and ±0.1 rad roll/pitch/yaw wave), "circle"
  (a horizontal base circle of 5 cm), "three-legs" (shift the base over three
  feet, lift the fourth 10 cm and put it back down) or "walk" (a statically stable
  crawl, :class:`~robodyn.sim.legged_gait.CrawlGait`: 8 cm strides, one leg at a time);
- :func:`exercise3`: the planar quadruped with an arm of exercise 3
  (``../shared/course/exercises.md``): "circle" (the base follows a circle of
  0.15 m at 1 Hz in x–z, the hand holds its pose) or "wall" (the hand pushes the
  spring-damper wall at x = 0.8 m with 0.7 N while holding its height).

Figures (``metrics``): ``slip`` max foot speed while in contact [m/s];
``cone_margin`` min over contacts and time of μ F_n − ‖F_t‖ of the *simulated*
contact forces [N] (≥ 0: inside the cone); ``torque_ratio`` max |τ|/τ_max;
``base_error_max`` / ``base_error_rms`` base position tracking error [m] (after the
first ``settle`` seconds); scenario extras (``wall_force``, ``hand_error``, ``lift``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from robodyn.control.kinematic.tasks import FramePoseTask, PositionTask, PostureTask
from robodyn.control.wbc import (
    Contact,
    ContactConstraint,
    ContactForceMinimization,
    EquationsOfMotion,
    ForceTask,
    FrictionCones,
    MotionTask,
    TorqueLimits,
    TorqueMinimization,
    WholeBodyController,
)
from robodyn.errors import InputError
from robodyn.kinematics.forward import frame_pose
from robodyn.kinematics.jacobians import frame_jacobian
from robodyn.sim.contacts import HardContacts, Plane, SoftContact
from robodyn.sim.legged_gait import CrawlGait
from robodyn.sim.loop import simulate
from robodyn.sim.robot import RobotSystem
from robodyn.sim.trajectory import Trajectory

__all__ = ["ANYMAL_FEET", "LeggedRun", "anymal", "anymal_standing", "exercise3"]

ANYMAL_FEET = ("LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT")
_ANYMAL_MOTIONS = ("stand", "height", "circle", "three-legs", "walk")


@dataclass
class LeggedRun:
    """A simulated scenario: ``trajectory``, ``controller``, ``metrics`` (see the module doc),
    ``reference`` (t → desired base position, (N, 3)) and the ``system``."""

    trajectory: Trajectory
    controller: WholeBodyController
    system: RobotSystem
    metrics: dict = field(default_factory=dict)
    reference: np.ndarray | None = None


def anymal_standing(model=None) -> np.ndarray:
    """ANYmal C's standing configuration: knees bent (HFE ±0.4, KFE ∓0.8), feet on z = 0."""
    from robodyn.model.robots import anymal_c

    m = anymal_c() if model is None else model
    q = m.neutral()
    for leg, s in (("LF", 1), ("RF", 1), ("LH", -1), ("RH", -1)):
        q[m.q_slice(leg + "_HFE")] = 0.4 * s
        q[m.q_slice(leg + "_KFE")] = -0.8 * s
    q[2] = -min(frame_pose(m, q, f)[2, 3] for f in ANYMAL_FEET)
    return q


def _smooth(s: float) -> tuple[float, float, float]:
    """Quintic 0 → 1 blend on s ∈ [0, 1] and its first two derivatives (per unit s)."""
    s = min(max(s, 0.0), 1.0)
    return (10 * s**3 - 15 * s**4 + 6 * s**5, 30 * s**2 - 60 * s**3 + 30 * s**4,
            60 * s - 180 * s**2 + 120 * s**3)


def _rpy(r, p, y) -> np.ndarray:
    from robodyn.spatial import rotx, roty, rotz

    return rotz(y) @ roty(p) @ rotx(r)


def anymal(motion: str = "circle", duration: float = 3.0, *, rate: float = 400.0,
           dt: float = 1e-3, mu: float = 0.6, progress: bool = False,
           solver: str = "daqp") -> LeggedRun:
    """Simulate ANYmal C under the whole-body controller (see the module doc).

    >>> run = anymal("stand", duration=0.1)
    >>> run.metrics["slip"] < 1e-3 and run.metrics["cone_margin"] > 0
    True
    """
    if motion not in _ANYMAL_MOTIONS:
        raise InputError(f"motion must be one of {_ANYMAL_MOTIONS}, got {motion!r}")
    if not (duration > 0 and math.isfinite(duration)):
        raise InputError(f"duration must be positive and finite, got {duration!r}")
    from robodyn.model.robots import anymal_c

    m = anymal_c()
    q0 = anymal_standing(m)
    T0 = frame_pose(m, q0, "base")
    feet0 = {f: frame_pose(m, q0, f)[:3, 3] for f in ANYMAL_FEET}
    base = FramePoseTask("base", T0, kp=[400.0] * 3 + [300.0] * 3, kd=[40.0] * 3 + [35.0] * 3)
    posture = PostureTask(q0, joints=m.joint_names, kp=50.0, kd=10.0)  # all 12 joints
    swing = PositionTask("RH_FOOT", feet0["RH_FOOT"], kp=400.0, kd=40.0)
    contacts = [Contact(f, mu=mu) for f in ANYMAL_FEET]
    hard = [EquationsOfMotion(), ContactConstraint(kd=10.0), FrictionCones(), TorqueLimits()]
    hierarchy = [hard, [MotionTask(base), MotionTask(swing, name="swing foot")],
                 [MotionTask(posture)],
                 [TorqueMinimization(weight=1e-4), ContactForceMinimization(weight=1e-5)]]
    r0 = T0[:3, 3].copy()
    tri = np.mean([feet0[f] for f in ANYMAL_FEET if f != "RH_FOOT"], axis=0)
    shift = 0.55 * (tri[:2] - r0[:2])
    phases = (1.0, 1.6, 2.2, 2.8)                 # shift, lift, hold, lower (three-legs)

    def base_ref(t: float):
        """(r, v, a, C) of the base at t."""
        r, v, a, C = r0.copy(), np.zeros(3), np.zeros(3), T0[:3, :3]
        w, dw = np.zeros(3), np.zeros(3)
        if motion == "height":
            om = 2 * math.pi * 0.5
            s, c = math.sin(om * t), math.cos(om * t)
            r[2] += 0.05 * s
            v[2], a[2] = 0.05 * om * c, -0.05 * om * om * s
            ang = 0.1 * s
            C = _rpy(ang, 0.5 * ang, 0.5 * ang) @ T0[:3, :3]
            # ω ≈ (1, 0.5, 0.5) dang/dt for small angles (feed-forward only)
            w = np.array([1.0, 0.5, 0.5]) * 0.1 * om * c
            dw = -np.array([1.0, 0.5, 0.5]) * 0.1 * om * om * s
        elif motion == "circle":
            om, rad = 2 * math.pi * 0.5, 0.05
            ramp, dramp, _ = _smooth(t / 0.5)
            s, c = math.sin(om * t), math.cos(om * t)
            r[0] += rad * ramp * (c - 1.0) * 0 + rad * ramp * s
            r[1] += rad * ramp * (1.0 - c)
            v[0] = rad * (ramp * om * c + dramp / 0.5 * s)
            v[1] = rad * (ramp * om * s + dramp / 0.5 * (1.0 - c))
            a[0] = -rad * ramp * om * om * s
            a[1] = rad * ramp * om * om * c
        elif motion == "three-legs":
            p, dp, ddp = _smooth(t / phases[0])
            r[:2] += p * shift
            v[:2] = dp / phases[0] * shift
            a[:2] = ddp / phases[0] ** 2 * shift
        return r, v, a, C, w, dw

    def reference(t: float, ctrl: WholeBodyController) -> None:
        r, v, a, C, w, dw = base_ref(t)
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = C, r
        base.set_target(T, np.concatenate([v, w]), np.concatenate([a, dw]))
        if motion != "three-legs":
            return
        f0 = feet0["RH_FOOT"]
        if t < phases[0]:
            return
        if len(ctrl.active) == 4 and t < phases[1]:
            ctrl.set_contacts(ANYMAL_FEET[:3])
            swing.weight = np.ones(1)
        if len(ctrl.active) == 4:
            return
        h, depth = 0.10, 0.01              # lift 10 cm; aim 1 cm below ground on the way down
        if t < phases[1]:
            p, dp, ddp = _smooth((t - phases[0]) / (phases[1] - phases[0]))
            k, z0, dz = 1.0 / (phases[1] - phases[0]), 0.0, h
        elif t < phases[2]:
            p, dp, ddp, k, z0, dz = 1.0, 0.0, 0.0, 1.0, 0.0, h
        else:
            p, dp, ddp = _smooth((t - phases[2]) / (phases[3] - phases[2]))
            k, z0, dz = 1.0 / (phases[3] - phases[2]), h, -(h + depth)
            if frame_pose(m, ctrl.q, "RH_FOOT")[2, 3] <= f0[2] + 1e-3:     # touchdown
                ctrl.set_contacts(ANYMAL_FEET)
                swing.weight = np.zeros(1)
                return
        swing.set_target(f0 + np.array([0, 0, z0 + dz * p]), [0, 0, dz * dp * k],
                         [0, 0, dz * ddp * k * k])

    swing.weight = np.zeros(1)
    gait = None
    if motion == "walk":
        gait = CrawlGait(m, q0, ANYMAL_FEET, base, swing)
        reference = gait
        base_ref = gait.base_reference
    ctrl = WholeBodyController(m, contacts, hierarchy, rate=rate, reference=reference,
                               solver=solver)
    hc = HardContacts(ANYMAL_FEET, initially_active=ANYMAL_FEET)
    sys = RobotSystem(m, hard_contacts=hc)
    tr = simulate(sys, sys.state(q0), duration, dt, ctrl, progress=progress)
    ref = np.array([base_ref(t)[0] for t in tr.t])
    metrics = _metrics(m, tr, ANYMAL_FEET, mu, ctrl, ref, "base", settle=0.0)
    if gait is not None:
        metrics["distance"] = float(frame_pose(m, tr.x[-1, : m.nq], "base")[0, 3] - T0[0, 3])
        metrics["steps"] = float(sum(1 for e in gait.history if e[1] == "touchdown"))
    if motion == "three-legs":
        z = np.array([frame_pose(m, x[: m.nq], "RH_FOOT")[2, 3] for x in tr.x])
        metrics["lift"] = float(z.max() - feet0["RH_FOOT"][2])
    return LeggedRun(tr, ctrl, sys, metrics, ref)


def _metrics(m, tr: Trajectory, feet, mu: float, ctrl, ref, base_frame: str,
             settle: float, axes: str = "xyz") -> dict:
    nq = m.nq
    active = tr.signals["contact_active"] > 0.5
    F = tr.signals["contact_force"]
    rows = ["xyz".index(c) for c in axes]
    zi = rows.index(2)
    slip, margin = 0.0, math.inf
    for k, x in enumerate(tr.x):
        q, v = x[:nq], x[nq:]
        for i, f in enumerate(feet):
            if active[k, i]:
                vel = frame_jacobian(m, q, f)[:3] @ v
                slip = max(slip, float(np.linalg.norm(vel)))
                fn = F[k, i, zi]
                ft = np.linalg.norm(np.delete(F[k, i], zi))
                margin = min(margin, mu * fn - ft)
    lim = np.asarray(m.effort_limit)[np.argmax(ctrl.S, axis=1)]
    ratio = float((np.abs(tr.u) / lim).max())
    keep = tr.t >= settle
    r = np.array([frame_pose(m, x[:nq], base_frame)[:3, 3] for x in tr.x])
    err = np.linalg.norm((r - ref)[keep], axis=1)
    return {"slip": slip, "cone_margin": float(margin), "torque_ratio": ratio,
            "base_error_max": float(err.max()), "base_error_rms": float(np.sqrt(np.mean(err**2))),
            "solve_ms_median": float(np.nanmedian(tr.signals["solve_ms"]))
            if "solve_ms" in tr.signals else math.nan}


# -- exercise 3: the planar quadruped with an arm --------------------------------------

_EX3_FEET = ("foot_hind", "foot_front")


def exercise3(variant: str = "circle", duration: float = 3.0, *, radius: float = 0.075,
              rate: float = 400.0,
              dt: float = 1e-3, progress: bool = False, solver: str = "daqp") -> LeggedRun:
    """Exercise 3's whole-body controllers on the planar legged robot (see the module doc).

    Tasks in order: equations of motion with |τ| ≤ 50 N m and friction cones μ = 0.5
    (planned with 0.9 μ, a reserve for the forces' drift between ticks);
    feet static; base motion (PD in task space); hand pose (or, for "wall", hand
    height and a hand force of 0.7 N on the wall); nominal posture; minimal torque;
    minimal contact force. Hard contacts with Baumgarte (10, 2√10), dt = 1 ms,
    controller at 400 Hz.

    >>> run = exercise3("circle", duration=0.05)
    >>> run.metrics["slip"] < 1e-3
    True
    """
    from robodyn.model.robots import PLANAR_LEGGED_START, planar_legged

    if variant not in ("circle", "wall"):
        raise InputError(f"variant must be 'circle' or 'wall', got {variant!r}")
    if not (duration > 0 and math.isfinite(duration)):
        raise InputError(f"duration must be positive and finite, got {duration!r}")
    m = planar_legged()
    q0 = np.array(PLANAR_LEGGED_START, dtype=float)
    act = m.joint_names[3:]
    mu = 0.5
    Tb = frame_pose(m, q0, "base")
    Th = frame_pose(m, q0, "hand")
    rb0 = Tb[:3, 3].copy()
    base = PositionTask("base", rb0, kp=150.0, kd=2 * math.sqrt(150.0))
    hand = FramePoseTask("hand", Th, kp=100.0, kd=20.0)
    # the wall variant leaves the arm free (damped only) in the force direction
    kp_arm = 0.0 if variant == "wall" else 20.0
    posture = PostureTask(q0, joints=act, kp=[20.0] * 4 + [kp_arm] * 3, kd=2 * math.sqrt(20.0))
    # the plan keeps a 10 % friction reserve: between 400 Hz ticks the simulated forces
    # drift from the planned ones, and the true cone (μ = 0.5) must still hold
    contacts = [Contact(f, axes="xz", mu=0.9 * mu) for f in _EX3_FEET]
    hard = [EquationsOfMotion(), FrictionCones(), TorqueLimits(50.0)]
    wall_x = 0.8
    if variant == "wall":
        contacts.append(Contact("hand", axes="x", normal=(-1.0, 0.0, 0.0), mu=None,
                                fixed=False))
        hand_z = PositionTask("hand", Th[:3, 3], kp=100.0, kd=20.0)
        hand_level = [MotionTask(_Rows(hand_z, [2]), name="hand height"),
                      ForceTask("hand", [-0.7])]
    else:
        hand_level = [MotionTask(hand)]
    hierarchy = [hard, [ContactConstraint()],
                 [MotionTask(base)],
                 hand_level, [MotionTask(posture)],
                 [TorqueMinimization()], [ContactForceMinimization()]]
    om = 2 * math.pi * 1.0

    def base_ref(t: float):
        if variant == "wall":
            return rb0, np.zeros(3), np.zeros(3)
        ramp, dramp, ddramp = _smooth(t / 1.0)
        s, c = math.sin(om * t), math.cos(om * t)
        # circle through the start point: r = r0 + R ramp (sin ωt, 0, 1 − cos ωt) ... in x–z
        e = np.array([s, 0.0, 1.0 - c]) * radius
        de = np.array([c, 0.0, s]) * radius * om
        dde = np.array([-s, 0.0, c]) * radius * om * om
        r = rb0 + ramp * e
        v = ramp * de + dramp * e
        a = ramp * dde + 2 * dramp * de + ddramp * e
        return r, v, a

    def reference(t: float, ctrl) -> None:
        r, v, a = base_ref(t)
        base.set_target(r, v, a)

    ctrl = WholeBodyController(m, contacts, hierarchy, actuated=act, rate=rate,
                               reference=reference, solver=solver)
    soft = []
    if variant == "wall":
        K = 1000.0
        soft = [SoftContact(("hand",), Plane.wall(wall_x), stiffness=K, damping=2 * math.sqrt(K))]
    hc = HardContacts(_EX3_FEET, axes="xz", initially_active=_EX3_FEET)
    sys = RobotSystem(m, actuated=act, hard_contacts=hc, contacts=soft)
    tr = simulate(sys, sys.state(q0), duration, dt, ctrl, progress=progress)
    ref = np.array([base_ref(t)[0] for t in tr.t])
    metrics = _metrics(m, tr, _EX3_FEET, mu, ctrl, ref, "base", settle=0.0, axes="xz")
    qs = tr.x[:, : m.nq]
    rh = np.array([frame_pose(m, q, "hand")[:3, 3] for q in qs])
    if variant == "circle":
        metrics["hand_error_max"] = float(np.linalg.norm(rh - Th[:3, 3], axis=1).max())
    else:
        w = soft[0]
        fw = np.array([w.forces(m, x[: m.nq], x[m.nq:])[0][0] for x in tr.x])
        late = tr.t >= tr.t[-1] - min(0.5, 0.3 * duration)
        metrics["wall_force"] = float(-fw[late, 0, 0].mean()) if fw.ndim == 3 else \
            float(-fw[late, 0].mean())
        metrics["hand_height_error_max"] = float(np.abs(rh[late, 2] - Th[2, 3]).max())
    return LeggedRun(tr, ctrl, sys, metrics, ref)


class _Rows(PositionTask):
    """A position task restricted to some of its rows (x, y, z indices)."""

    def __init__(self, task: PositionTask, rows):
        self.__dict__.update(task.__dict__)
        self._base = task
        self._sel = list(rows)
        self.name = f"{task.name}{self._sel}"

    def acceleration(self, model, q, v):
        from robodyn.control.kinematic.tasks import TaskRows

        r = self._base.acceleration(model, q, v)
        return TaskRows(r.A[self._sel], r.b[self._sel], r.weight[self._sel])
