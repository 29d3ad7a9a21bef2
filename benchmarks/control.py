"""Benchmark one tick of robodyn's dynamic controllers against the same laws on Pinocchio.

    python benchmarks/control.py [--quick] [--no-write]

PD + gravity compensation, joint-space inverse dynamics, task-space inverse dynamics,
operational space control (pose task + null-space posture on the Panda) and hybrid
motion/force control, on the IRB 120 (6 dof) and the Panda (7 dof, fingers locked).
robodyn: ``ctrl(t, x)``, the call the simulator makes. The peer: the same law
written directly on Pinocchio in Python, the way a user would (forwardKinematics
with v and a = 0, computeJointJacobians, getFrameJacobian / getFrameClassicalAcceleration
in LOCAL_WORLD_ALIGNED, crba, nonLinearEffects, log3, numpy solves); both give the
same torque (checked before timing). Median µs per tick over interleaved timeit
repeats; the ratio is Pinocchio / robodyn (> 1: robodyn is faster). Target: ≤ 100 µs
(≥ 10 kHz) per robodyn tick. Writes the "Control" section of docs/benchmarks.md.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import functools
import os
import platform
import statistics
import sys
import timeit
from pathlib import Path

import numpy as np

import robodyn as rd
from _report import write_section
from robodyn.control.dynamic import (
    HybridForceMotionControl,
    JointImpedance,
    JointInverseDynamics,
    OperationalSpaceControl,
    TaskSpaceInverseDynamics,
)

try:
    import pinocchio as pin
except ImportError:  # pragma: no cover
    pin = None

SECTION = "## Control"
DOCS = Path(__file__).resolve().parents[1] / "docs" / "benchmarks.md"
KP, KD = 100.0, 20.0
S_M = np.diag([0.0, 1.0, 1.0, 1.0, 1.0, 1.0])
F_DES = np.array([10.0, 0.0, 0.0, 0.0, 0.0, 0.0])
LAM = 1e-3


def interleaved_us(fns, number: int, repeat: int) -> list[float]:
    live = [f for f in fns if f is not None]
    for f in live:
        f()
    times: dict[int, list[float]] = {id(f): [] for f in live}
    for _ in range(repeat):
        for f in live:
            times[id(f)].append(timeit.timeit(f, number=number) / number * 1e6)
    return [statistics.median(times[id(f)]) if f is not None else float("nan") for f in fns]


# -- Pinocchio twins -------------------------------------------------------------------------

def _se3(T):
    return pin.SE3(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


def pin_from_robodyn(model):
    """The same fixed-base revolute tree in Pinocchio (joint frames = body frames)."""
    pm = pin.Model()
    ids = []
    for b in model.bodies:
        parent = 0 if b.parent < 0 else ids[b.parent]
        jm = pin.JointModelRevoluteUnaligned(np.asarray(b.joint.axis, dtype=float))
        jid = pm.addJoint(parent, jm, _se3(b.joint.placement), b.joint.name)
        I = b.inertia
        pm.appendBodyToJoint(jid, pin.Inertia(I.mass, np.asarray(I.com), np.asarray(I.inertia)),
                             pin.SE3.Identity())
        ids.append(jid)
    f = model.frame("ee")
    pm.addFrame(pin.Frame("ee", ids[f.body], 0, _se3(f.placement), pin.FrameType.OP_FRAME))
    return pm


def pin_panda():
    from robodyn.model.robots import example_robot_data_dir

    path = example_robot_data_dir() / "robots/panda_description/urdf/panda.urdf"
    full = pin.buildModelFromUrdf(str(path))
    ids = [full.getJointId(n) for n in ("panda_finger_joint1", "panda_finger_joint2")]
    pm = pin.buildReducedModel(full, ids, pin.neutral(full))
    fid = pm.getFrameId("panda_hand_tcp", pin.FrameType.BODY)
    pm.addFrame(pin.Frame("ee", pm.frames[fid].parentJoint, fid, pm.frames[fid].placement,
                          pin.FrameType.OP_FRAME))
    return pm


class PinControllers:
    """The five laws on Pinocchio, written as a user would (``tick_*(x) -> τ``)."""

    def __init__(self, pm, q_des, T_des, q_posture):
        self.pm, self.pd = pm, pm.createData()
        self.n = pm.nv
        self.fid = pm.getFrameId("ee")
        self.q_des, self.q_posture = q_des, q_posture
        self.p_des, self.R_des = T_des[:3, 3].copy(), T_des[:3, :3].copy()
        self.zero = np.zeros(self.n)
        self.Sm, self.Sf = S_M, np.eye(6) - S_M

    def _task(self, q, v):
        pm, pd, f = self.pm, self.pd, self.fid
        pin.forwardKinematics(pm, pd, q, v, self.zero)
        pin.computeJointJacobians(pm, pd, q)
        pin.updateFramePlacements(pm, pd)
        J = pin.getFrameJacobian(pm, pd, f, pin.LOCAL_WORLD_ALIGNED)
        Jdv = pin.getFrameClassicalAcceleration(pm, pd, f, pin.LOCAL_WORLD_ALIGNED).vector
        oMf = pd.oMf[f]
        e = np.concatenate([self.p_des - oMf.translation,
                            pin.log3(self.R_des @ oMf.rotation.T)])
        return J, Jdv, e

    def _M_h(self, q, v):
        M = pin.crba(self.pm, self.pd, q)
        M = np.triu(M) + np.triu(M, 1).T                 # crba fills the upper triangle
        return M, pin.nonLinearEffects(self.pm, self.pd, q, v)

    def pdg(self, x):
        q, v = x[: self.n], x[self.n:]
        return KP * (self.q_des - q) - KD * v + pin.computeGeneralizedGravity(self.pm, self.pd, q)

    def jid(self, x):
        q, v = x[: self.n], x[self.n:]
        M, h = self._M_h(q, v)
        return M @ (KP * (self.q_des - q) - KD * v) + h

    def tsid(self, x):
        q, v = x[: self.n], x[self.n:]
        J, Jdv, e = self._task(q, v)
        wdot = KP * e - KD * (J @ v)
        qdd = J.T @ np.linalg.solve(J @ J.T + LAM**2 * np.eye(6), wdot - Jdv)
        M, h = self._M_h(q, v)
        return M @ qdd + h

    def osc(self, x):
        q, v = x[: self.n], x[self.n:]
        J, Jdv, e = self._task(q, v)
        M, h = self._M_h(q, v)
        X = np.linalg.solve(M, J.T)
        Lam = np.linalg.inv(J @ X)
        wdot = KP * e - KD * (J @ v)
        tau = J.T @ (Lam @ wdot + Lam @ (X.T @ h - Jdv))
        if self.n > 6:
            tau0 = (self.q_posture - q) - v                # kp_posture = kd_posture = 1
            tau = tau + (np.eye(self.n) - J.T @ Lam @ X.T) @ tau0
        return tau

    def hybrid(self, x):
        q, v = x[: self.n], x[self.n:]
        J, Jdv, e = self._task(q, v)
        M, h = self._M_h(q, v)
        X = np.linalg.solve(M, J.T)
        Lam = np.linalg.inv(J @ X)
        wdot = KP * e - KD * (J @ v)
        return J.T @ (Lam @ (self.Sm @ wdot) + self.Sf @ F_DES + Lam @ (X.T @ h - Jdv))


# -- the run ---------------------------------------------------------------------------------

def robodyn_controllers(model, q_des, T_des, q_posture):
    post = q_posture if model.nv > 6 else None
    return {
        "PD + g": JointImpedance(model, KP, KD, q_des),
        "joint-space ID": JointInverseDynamics(model, KP, KD, q_des),
        "task-space ID": TaskSpaceInverseDynamics(model, "ee", T_des, KP, KD, damping=LAM),
        "OSC" + (" + null-space posture" if post is not None else ""):
            OperationalSpaceControl(model, "ee", T_des, KP, KD, q_posture=post),
        "hybrid motion/force": HybridForceMotionControl(model, "ee", T_des, F_DES, S_M, KP, KD),
    }


def bench(name, model, pm, number, repeat):
    rng = np.random.default_rng(0)
    q = model.random_configuration(rng)
    q_des = q + rng.uniform(-0.2, 0.2, model.nv)
    x = np.r_[q, rng.normal(size=model.nv)]
    T_des = rd.frame_pose(model, q_des, "ee")
    ours = robodyn_controllers(model, q_des, T_des, q_des)
    peers = PinControllers(pm, q_des, T_des, q_des) if pm is not None else None
    laws = ("pdg", "jid", "tsid", "osc", "hybrid")
    rows = []
    for (label, ctrl), law in zip(ours.items(), laws):
        ctrl.reset()
        f_ours = functools.partial(ctrl, 0.0, x)
        f_pin = None
        if peers is not None:
            f_pin = functools.partial(getattr(peers, law), x)
            err = np.abs(f_ours() - f_pin()).max()
            if err > 1e-6 * max(1.0, np.abs(f_pin()).max()):
                raise AssertionError(f"{name} {label}: robodyn and Pinocchio torques differ "
                                     f"by {err:.3g}")
        t_ours, t_pin = interleaved_us([f_ours, f_pin], number, repeat)
        rows.append((name, label, t_ours, t_pin))
        print(f"  {name:<10} {label:<32} robodyn {t_ours:8.2f} µs  pin {t_pin:8.2f} µs",
              file=sys.stderr)
    return rows


def environment() -> str:
    import numba

    return (f"{_dt.date.today().isoformat()}, Python {platform.python_version()}, numpy "
            f"{np.__version__}, numba {numba.__version__} ({numba.get_num_threads()} threads), "
            f"Pinocchio {getattr(pin, '__version__', '–')}, robodyn {rd.__version__}; "
            f"{platform.machine()}, {os.cpu_count()} CPUs")


def table(rows) -> str:
    lines = ["| robot | controller | robodyn µs / tick | robodyn kHz | Pinocchio-in-Python µs "
             "| pin / robodyn | ≥ 10 kHz |",
             "| --- | --- | ---: | ---: | ---: | ---: | --- |"]
    for name, label, t, tp in rows:
        ratio = "–" if np.isnan(tp) else f"{tp / t:.2f}×"
        lines.append(f"| {name} | {label} | {t:.1f} | {1e3 / t:.0f} | "
                     f"{'–' if np.isnan(tp) else f'{tp:.1f}'} | {ratio} | "
                     f"{'yes' if t <= 100.0 else 'no'} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats")
    ap.add_argument("--no-write", action="store_true", help="do not update docs/benchmarks.md")
    args = ap.parse_args(argv)
    number, repeat = (300, 5) if args.quick else (2000, 9)
    load0 = os.getloadavg()[0]
    rows = []
    irb, panda = rd.models.irb120(), rd.models.panda()
    rows += bench("IRB 120", irb, pin_from_robodyn(irb) if pin else None, number, repeat)
    rows += bench("Panda", panda, pin_panda() if pin else None, number, repeat)
    load1 = os.getloadavg()[0]
    text = table(rows)
    print(f"{environment()}; load average {load0:.2f} → {load1:.2f}")
    print(text)
    if not args.no_write:
        body = (
            f"{SECTION}\n\n"
            "`python benchmarks/control.py` (set `NUMBA_NUM_THREADS=1`): one controller tick, "
            "`ctrl(t, x) -> τ` as the simulator calls it, against the same law written "
            "directly on Pinocchio in Python (forwardKinematics, computeJointJacobians, "
            "getFrameJacobian and getFrameClassicalAcceleration in LOCAL_WORLD_ALIGNED, crba, "
            "nonLinearEffects, log3, numpy solves); both give the same torque (checked before "
            f"timing). Median µs per tick of {repeat} interleaved timeit repeats of {number:,} "
            "ticks; the ratio is Pinocchio / robodyn (above 1: robodyn is faster). Gains "
            "k_p = 100, k_d = 20; the OSC on the Panda adds the null-space posture task; "
            "hybrid: S_M = diag(0, 1, 1, 1, 1, 1), 10 N along x. Target: ≥ 10 kHz "
            "(≤ 100 µs) per robodyn tick.\n\n"
            f"Environment: {environment()}; load average {load0:.2f} → {load1:.2f} from other "
            f"jobs.\n\n{text}\n\n"
            "The task-space laws spend their time in robodyn's kinematics and dynamics calls "
            "(J, J̇ q̇, T, M, b + g: ~1–3 µs each); Λ, μ + p, the null-space projection and "
            "the damped pseudo-inverse are one compiled call "
            "(`robodyn.control.dynamic._kernels`: Cholesky of M and of J M⁻¹ Jᵀ), because "
            "numpy's and scipy's small solves cost 5–30 µs each here. Before that change the "
            "task-space ID, OSC and hybrid ticks took 90–170 µs.\n"
        )
        write_section(SECTION, body, DOCS)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
