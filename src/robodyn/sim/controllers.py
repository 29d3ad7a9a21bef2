"""Minimal controllers for simulations: joint PD (with optional gravity compensation).

The full controller library (impedance, inverse dynamics, operational space,
whole-body QPs) is ``robodyn.control``; this one exists so that a simulation,
its tests and its benchmark need nothing more. It follows the
:class:`~robodyn.sim.system.Controller` protocol and works on batches.

>>> import numpy as np, robodyn as rd
>>> sys = rd.sim.RobotSystem(rd.models.pendulum())
>>> pd = JointPD(sys, kp=10.0, kd=1.0, q_des=[0.2])
>>> pd(0.0, sys.state([0.0]))
array([2.])
"""

from __future__ import annotations

import dataclasses
import warnings
from typing import TYPE_CHECKING

import numpy as np

from robodyn._typing import ArrayLike, FloatArray
from robodyn.errors import InputError
from robodyn.model.joint import JointType

if TYPE_CHECKING:
    from collections.abc import Callable

    from robodyn.sim.integrators import Integrator
    from robodyn.sim.robot import RobotSystem
    from robodyn.sim.system import Controller

__all__ = ["JointPD", "StiffGainWarning", "gain_stability", "joint_gains", "warn_unstable_gains"]


class JointPD:
    """u = K_p (q* − q) + K_d (v* − v) [+ g(q)] on a RobotSystem's actuated joints.

    ``kp``, ``kd``: scalars or (nu,) gains; ``q_des`` (nu,) (default: the
    state's configuration at the first call), ``v_des`` (default 0);
    ``gravity_compensation`` adds the actuated rows of g(q); ``rate`` [Hz]
    (None: every step). Publishes ``signals["q_error"]``. Works on stacked states.
    """

    batched = True

    def __init__(self, system: RobotSystem, kp: ArrayLike, kd: ArrayLike,
                 q_des: ArrayLike | None = None, v_des: ArrayLike | None = None,
                 gravity_compensation: bool = False, rate: float | None = None) -> None:
        model = system.model
        self.system = system
        act = np.asarray(system.actuated)
        vq = {}
        for i, b in enumerate(model.bodies):
            if b.joint.nq == 1 and b.joint.type != JointType.FREE:
                vq[model.idx_v[i]] = model.idx_q[i]
        try:
            self.q_index = np.array([vq[int(k)] for k in act], dtype=np.int64)
        except KeyError as exc:
            raise InputError("JointPD needs one-coordinate actuated joints") from exc
        self.v_index = act + model.nq
        nu = system.nu
        self.kp = np.broadcast_to(np.asarray(kp, dtype=float), (nu,)).copy()
        self.kd = np.broadcast_to(np.asarray(kd, dtype=float), (nu,)).copy()
        self._q_des0 = None if q_des is None else np.asarray(q_des, dtype=float)
        self.v_des = np.zeros(nu) if v_des is None else np.asarray(v_des, dtype=float)
        self.gravity_compensation = bool(gravity_compensation)
        self.rate = rate
        self.reset()

    def reset(self) -> None:
        self.q_des = None if self._q_des0 is None else self._q_des0.copy()
        self.signals: dict = {}

    def __call__(self, t: float, x: np.ndarray) -> np.ndarray:
        q = x[..., self.q_index]
        if self.q_des is None:
            self.q_des = q.copy()
        e = self.q_des - q
        u = self.kp * e + self.kd * (self.v_des - x[..., self.v_index])
        if self.gravity_compensation:
            from robodyn.dynamics import gravity_forces

            g = gravity_forces(self.system.model, x[..., : self.system.nq])
            u = u + g[..., self.system.actuated]
        self.signals = {"q_error": e}
        return u

    def joint_gains(self) -> tuple[np.ndarray, np.ndarray]:
        """(K_p, K_d), each (nu,), on the system's inputs (for the step-size check and
        ``integrator="implicitfast"``)."""
        return self.kp, self.kd


class StiffGainWarning(UserWarning):
    """A joint-space gain that the fixed-step integrator cannot hold at the chosen dt: the
    joint oscillates at the step rate, or limit-cycles at its torque limit, instead of
    converging (see :func:`gain_stability`)."""


def joint_gains(controller, system) -> tuple[np.ndarray, np.ndarray] | None:
    """(K_p, K_d) (nu,) of a joint-space controller on ``system``'s inputs, or None.

    A controller declares them with a ``joint_gains()`` method (:class:`JointPD` does);
    :class:`robodyn.control.dynamic.JointImpedance` is recognized (diagonal of matrix
    gains). Task-space and model-based controllers give None.
    """
    if controller is None or not hasattr(system, "model"):
        return None
    nu = int(system.nu)
    g = getattr(controller, "joint_gains", None)
    if callable(g):
        kp, kd = g()
    else:
        from robodyn.control.dynamic.impedance import JointImpedance

        if type(controller) is not JointImpedance or controller.n != nu:
            return None
        kp, kd = controller.kp, controller.kd
    try:
        kp, kd = (np.asarray(k, dtype=float) for k in (kp, kd))
        kp, kd = (np.broadcast_to(np.diagonal(k) if k.ndim == 2 else k, (nu,)).copy()
                  for k in (kp, kd))
    except (TypeError, ValueError):
        return None
    return kp, kd


class _Joint:
    """One joint per entry: q̈ = (u − d q̇) / m with u held (the integrators' test system)."""

    nx, nu, ndx, split, batched = 2, 1, 2, 1, True

    def __init__(self, m, d):
        self.m, self.d = m, d

    def f(self, t, x, u):
        out = np.empty_like(x)
        out[..., 0] = x[..., 1]
        out[..., 1] = (u[..., 0] - self.d * x[..., 1]) / self.m
        return out

    def configuration_rate(self, t, x):
        return x[..., 1:].copy()

    def implicit_acceleration(self, t, x, u, h, velocity_gain=None):
        k = self.d + (0.0 if velocity_gain is None else velocity_gain)
        return ((u[..., 0] - self.d * x[..., 1]) / (self.m + h * k))[..., None]


# the closed-form regions for d = 0, a = K_d h / M_ii, b = K_p h² / M_ii (Jury's test on the
# 2x2 map of one step with u = −K_p q − K_d v held over it)
_REGIONS = {
    "euler": "K_p·dt ≤ K_d and K_d·dt/M_ii ≤ 2 + K_p·dt²/(2 M_ii)",
    "semi-implicit": "2 K_d·dt/M_ii + K_p·dt²/M_ii ≤ 4",
    "rk4": "K_d·dt/M_ii ≤ 2 and K_p·dt ≤ 2 K_d",
    "implicitfast": "K_p·dt² ≤ 4 M_ii + 2 K_d·dt",
}


def _radius(integ, m, d, kp, kd, h, n):
    """Spectral radius per joint of the closed loop over one controller period: n steps of
    h with u = −K_p q − K_d v held (computed with the integrator itself)."""
    from robodyn.sim.integrators import ImplicitFast

    if isinstance(integ, ImplicitFast):
        integ = dataclasses.replace(integ, velocity_gain=kd, stats={})
    step = integ.bind(_Joint(m, d))
    nj = m.shape[0]
    S = np.zeros((nj, 3, 3))
    for c, (x, u) in enumerate((((1.0, 0.0), 0.0), ((0.0, 1.0), 0.0), ((0.0, 0.0), 1.0))):
        X = np.tile(np.array(x), (nj, 1))
        S[:, :2, c] = step(0.0, X, np.full((nj, 1), u), h)
    S[:, 2, 2] = 1.0
    P = np.linalg.matrix_power(S, n) if n > 1 else S
    K = np.stack([-kp, -kd], axis=-1)[:, None, :]  # (nj, 1, 2)
    Phi = P[:, :2, :2] + P[:, :2, 2:] @ K
    return np.abs(np.linalg.eigvals(Phi)).max(axis=-1)


def gain_stability(system: RobotSystem,
                   controller: Controller | Callable[[float, FloatArray], ArrayLike], dt: float,
                   integrator: str | Integrator = "rk4",
                   x0: ArrayLike | None = None) -> list[dict]:
    """The joints whose joint-space gains the integrator cannot hold at step dt.

    Per actuated joint i, the linear model M_ii q̈ = u − d_i q̇ (M_ii at x0's q, d_i the
    joint damping) under u = −K_p q − K_d q̇, evaluated at each controller tick and held
    (zero-order) over the controller's period (dt, or 1/rate), one step after another of
    the integrator itself; unstable when the spectral radius of that map is above 1 while
    the continuous joint is stable (K_d + d_i > 0). Without damping the regions are, with
    a = K_d dt/M_ii and b = K_p dt²/M_ii: Euler b ≤ a ≤ 2 + b/2; semi-implicit Euler
    2a + b ≤ 4; RK4 (exact for the held input: also the adaptive methods) a ≤ 2 and
    b ≤ 2a; implicitfast b ≤ 4 + 2a. Returns one dict per failing joint (name, index,
    M_ii, a, b, radius, dt_max: the largest stable step without a controller rate), worst
    first (``joint``: the 1-based place in ``model.joint_names``, ``index``: the dof);
    [] when all are stable, the controller declares no joint gains, or the system
    has hard contacts (whose constraint changes the joints' effective inertia).
    """
    from robodyn.sim.integrators import get_integrator

    gains = joint_gains(controller, system)
    if gains is None or getattr(system, "hard", None) is not None:
        return []  # hard contacts: the constraint changes the joints' effective inertia
    kp, kd = gains
    model = system.model
    act = np.asarray(system.actuated)
    x0 = np.asarray(x0 if x0 is not None else np.r_[model.neutral(), np.zeros(model.nv)],
                    dtype=float).reshape(-1, system.nx)[0]
    try:
        integ = get_integrator(integrator, system)
    except InputError:
        return []
    if integ.adaptive:  # error-controlled sub-steps: the held input's exact map, as RK4's
        integ = get_integrator("rk4")
    from robodyn.dynamics.composite_rigid_body import mass_matrix

    m = np.diagonal(mass_matrix(model, x0[: model.nq]))[act].copy()
    d = np.asarray(model.damping, dtype=float)[act] if getattr(system, "damping", True) \
        else np.zeros(act.shape[0])
    period = getattr(controller, "rate", None)
    period = None if period is None else 1.0 / float(period)
    n, h = (1, dt) if period is None else (max(1, round(period / dt)), 0.0)
    if period is not None:
        h = period / n
    live = (kd + d > 0) & (kp >= 0) & (kd >= 0) & (m > 0)
    if not live.any():
        return []
    try:
        rho = _radius(integ, m, d, kp, kd, h, n)
    except Exception:  # an integrator that cannot step stacked states: no check
        return []
    bad = np.flatnonzero(live & (rho > 1.0 + 1e-9))
    out = []
    for i in bad:
        dt_max = None
        if period is None:  # bisection on the step for this joint
            lo, hi = 0.0, h
            for _ in range(40):
                mid = 0.5 * (lo + hi)
                r = _radius(integ, m[i:i + 1], d[i:i + 1], kp[i:i + 1], kd[i:i + 1], mid, 1)
                lo, hi = (mid, hi) if r[0] <= 1.0 + 1e-9 else (lo, mid)
            dt_max = lo
        dof = int(act[i])
        name = _dof_name(model, dof)
        names = list(model.joint_names)
        out.append({"index": dof, "name": name, "M_ii": float(m[i]),
                    "joint": names.index(name) + 1 if name in names else dof + 1,
                    "kp": float(kp[i]), "kd": float(kd[i]), "a": float(kd[i] * h / m[i]),
                    "b": float(kp[i] * h * h / m[i]), "radius": float(rho[i]), "h": h,
                    "dt_max": dt_max})
    out.sort(key=lambda r: -r["radius"])
    return out


def _dof_name(model, dof: int) -> str:
    for i, b in enumerate(model.bodies):
        if model.idx_v[i] <= dof < model.idx_v[i] + b.joint.nv:
            return b.joint.name
    return f"dof {dof}"


def warn_unstable_gains(system, controller, dt: float, integrator="rk4", x0=None) -> None:
    """Issue a :class:`StiffGainWarning` naming the joints :func:`gain_stability` finds."""
    from robodyn.errors import RobodynError

    try:  # a check that cannot run (a state M(q) refuses) never stops a simulation
        bad = gain_stability(system, controller, dt, integrator, x0)
    except (RobodynError, ValueError, np.linalg.LinAlgError):
        return
    if not bad:
        return
    from robodyn.sim.integrators import get_integrator

    integ = get_integrator(integrator, system)
    name = "rk4" if integ.adaptive else integ.name
    held = "dt" if getattr(controller, "rate", None) is None else \
        f"the controller's period 1/rate (steps of {bad[0]['h'] * 1e3:.3g} ms)"
    lines = []
    for r in bad:
        j, k = r["joint"], r["index"] + 1
        sub = f"{k}{k}" if k < 10 else f"{k},{k}"
        lines.append(f"joint {j} ({r['name']}): M_{sub} = {r['M_ii']:.3g} kg m² at x0, "
                     f"K_p = {r['kp']:.3g}, K_d = {r['kd']:.3g}: K_d·h/M_ii = {r['a']:.3g}, "
                     f"K_p·h²/M_ii = {r['b']:.3g} (step map radius {r['radius']:.3g} > 1)")
    fix = []
    dts = [r["dt_max"] for r in bad if r["dt_max"] is not None]
    if dts:
        fix.append(f"a smaller step, dt ≤ {min(dts) * 1e3:.3g} ms")
    else:
        fix.append("a higher controller rate (the torque is held over 1/rate)")
    if name != "implicitfast":
        fix.append("integrator='implicitfast' (the velocity gain and the joint damping "
                   "taken implicitly, as MuJoCo's implicitfast)")
    fix.append("or lower gains")
    h = bad[0]["h"]
    msg = (f"the joint-space gains are too stiff for integrator {name!r} at h = {h * 1e3:.3g} "
           f"ms (the torque held over {held}; stable region {_REGIONS.get(name, 'radius ≤ 1')}"
           f"): " + "; ".join(lines) + ". The joint will oscillate at the step rate or "
           "limit-cycle at its torque limit instead of converging. Use "
           + ", ".join(fix) + ".")
    warnings.warn(msg, StiffGainWarning, stacklevel=3)
    return None
