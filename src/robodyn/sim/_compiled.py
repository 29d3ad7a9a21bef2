"""A compiled (numba) simulation loop for the common cases: a robot under joint PD with RK4.

:func:`~robodyn.sim.loop.simulate` hands a run here when it is eligible
(:func:`eligible`): a :class:`~robodyn.sim.robot.RobotSystem` (fixed or
floating base, with :class:`~robodyn.sim.contacts.SoftContact` sets or with
:class:`~robodyn.sim.contacts.HardContacts`, not both; no external wrenches or
sensor) under a
:class:`~robodyn.sim.controllers.JointPD` whose period is a multiple of dt (or
no controller: a constant input), with RK4. The whole loop — PD (with gravity
compensation), torque limits, Coulomb friction, the soft-contact forces, four
ABA calls per step, the divergence check and the log — runs compiled, one
rollout per thread for batches. Its results equal the Python loop's to rounding.

Three kernels: a fixed-base robot without contacts runs :func:`_rollout` here;
a floating base or soft contacts run the general kernel of
:mod:`robodyn.sim._compiled_contacts` (x ⊕ δ on the manifold, the contact
points' frame plans through the kinematics core); hard contacts run
:mod:`robodyn.sim._compiled_hard` (the KKT forward dynamics, the impact map and
the release rule of ``RobotSystem.discrete_update`` after each step; the events
go back into the HardContacts object).

It calls the dynamics kernels ``aba1(P, q, v, tau, qdd, mode)``,
``gravity1(P, q, tau)`` (and ``minv1(P, q, MI)`` for hard contacts) on the
model's packed plan P directly; when they are not available (another version of
the dynamics core), ``available`` is False and the Python loop runs instead.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from robodyn.sim.trajectory import Trajectory

try:  # the dynamics core's njit-callable single-state kernels
    from robodyn.dynamics._aba import aba1 as _aba1
    from robodyn.dynamics._entry import cache as _dyn_cache
    from robodyn.dynamics._rnea import gravity1 as _gravity1
    from robodyn.dynamics._spatial import USE_A, USE_DAMPING, USE_GRAVITY, USE_V

    available = True
except ImportError:  # pragma: no cover - depends on the dynamics core's version
    available = False

__all__ = ["available", "eligible", "run", "worth_it"]

PARALLEL_MIN = 8  # rollouts from which a batch runs one rollout per thread
AUTO_MIN_STEPS = 100_000  # engine="auto" compiles the loop (~30 s once) from this many steps


def _general(system, controller) -> bool:
    """True when the run needs the general kernel (floating base, soft contacts, no PD)."""
    return bool(system.contacts) or len(system._fq) > 0 or controller is None


def _kernels(general):
    """(_rollout, _rollouts) of the fixed-base, the general or ("hard") the hard-contact
    kernel."""
    if general == "hard":
        from robodyn.sim import _compiled_hard as ch

        return ch._rollout, ch._rollouts
    if general:
        from robodyn.sim import _compiled_contacts as cc

        return cc._rollout, cc._rollouts
    return _rollout, _rollouts


def worth_it(steps: int, system=None, controller=False) -> bool:
    """engine="auto": use the compiled loop when it is compiled already or the run is long
    (the kernel that would take ``system`` and ``controller``; without them the fixed-base one)."""
    general = system is not None and _general(system, controller)
    if system is not None and getattr(system, "hard", None) is not None:
        general = "hard"
    return steps >= AUTO_MIN_STEPS or bool(_kernels(general)[0].signatures)


def eligible(system, controller, integrator, sensor, x0) -> bool:
    """True when :func:`run` can take this simulation."""
    if not available or sensor is not None:
        return False
    from robodyn.sim.controllers import JointPD
    from robodyn.sim.integrators import RK4
    from robodyn.sim.robot import RobotSystem

    if type(system) is not RobotSystem or not (controller is None or type(controller) is JointPD):
        return False
    if not (integrator == "rk4" or type(integrator) is RK4):
        return False
    if system._fext_const is not None or system._fext_fun is not None:
        return False
    if system.hard is not None:
        ax = system.hard.axes
        if system.contacts or not (isinstance(ax, str) and 0 < len(ax) == len(set(ax.lower()))
                                   and set(ax.lower()) <= set("xyz")):
            return False  # hard and soft contacts together, or bad axes: the Python loop
    if controller is not None and controller.system is not system:
        return False
    return np.ndim(x0) in (1, 2)


def _every(controller, dt: float) -> int | None:
    rate = None if controller is None else controller.rate
    if rate is None:
        return 1
    k = round(1.0 / (float(rate) * dt))
    if k < 1 or abs(k * float(rate) * dt - 1.0) > 1e-9:
        return None
    return k


@njit(cache=True, inline="always")
def _deriv(P, x, nq, nv, act, u, lim, coul, veps, mode, tau, qdd, out):
    for i in range(nv):
        tau[i] = 0.0
    for i in range(act.shape[0]):
        ui = u[i]
        if ui > lim[i]:
            ui = lim[i]
        elif ui < -lim[i]:
            ui = -lim[i]
        tau[act[i]] = ui
    for i in range(nv):
        if coul[i] != 0.0:
            tau[i] -= coul[i] * np.tanh(x[nq + i] / veps)
    st = _aba1(P, x[:nq], x[nq:], tau, qdd, mode)
    for i in range(nv):
        out[i] = x[nq + i]
        out[nv + i] = qdd[i]
    return st


@njit(cache=True)
def _rollout(P, x0, nq, nv, act, qidx, kp, kd, qd, vd, gcomp, lim, coul, veps, mode, n, dt,
             every, log_every, bound2, XL, UL, EL):
    """One rollout; returns (status, step): 0 fine, −1 diverged, > 0 a kernel status."""
    nx, nu = nq + nv, act.shape[0]
    x = x0.copy()
    xs = np.empty(nx)
    k1, k2, k3, k4 = np.empty(2 * nv), np.empty(2 * nv), np.empty(2 * nv), np.empty(2 * nv)
    tau, qdd, g = np.empty(nv), np.empty(nv), np.empty(nv)
    u, e = np.zeros(nu), np.zeros(nu)
    h2, h6 = 0.5 * dt, dt / 6.0
    j = 0
    for k in range(n):
        if k % every == 0:
            if gcomp:
                _gravity1(P, x[:nq], g)
            for i in range(nu):
                e[i] = qd[i] - x[qidx[i]]
                u[i] = kp[i] * e[i] + kd[i] * (vd[i] - x[nq + act[i]])
                if gcomp:
                    u[i] += g[act[i]]
        if k % log_every == 0:
            XL[j, :] = x
            UL[j, :] = u
            EL[j, :] = e
            j += 1
        st = _deriv(P, x, nq, nv, act, u, lim, coul, veps, mode, tau, qdd, k1)
        for i in range(nq):  # fixed base: the tangent of q is v, x ⊕ δ = x + δ
            xs[i] = x[i] + h2 * k1[i]
            xs[nq + i] = x[nq + i] + h2 * k1[nv + i]
        st |= _deriv(P, xs, nq, nv, act, u, lim, coul, veps, mode, tau, qdd, k2)
        for i in range(nq):
            xs[i] = x[i] + h2 * k2[i]
            xs[nq + i] = x[nq + i] + h2 * k2[nv + i]
        st |= _deriv(P, xs, nq, nv, act, u, lim, coul, veps, mode, tau, qdd, k3)
        for i in range(nq):
            xs[i] = x[i] + dt * k3[i]
            xs[nq + i] = x[nq + i] + dt * k3[nv + i]
        st |= _deriv(P, xs, nq, nv, act, u, lim, coul, veps, mode, tau, qdd, k4)
        if st != 0:
            return st, k
        s = 0.0
        for i in range(2 * nv):
            x[i] = x[i] + h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])
            s += x[i] * x[i]
        if not s <= bound2:
            XL[j, :] = x
            return -1, k + 1
    XL[j, :] = x
    UL[j, :] = u
    EL[j, :] = e
    return 0, n


@njit(cache=True, parallel=True)
def _rollouts(P, X0, nq, nv, act, qidx, kp, kd, QD, vd, gcomp, lim, coul, veps, mode, n, dt,
              every, log_every, bound2, XL, UL, EL, ST):
    for b in prange(X0.shape[0]):
        Pb = P.copy()  # the plan carries the kernels' scratch: one per thread
        st, k = _rollout(Pb, X0[b], nq, nv, act, qidx, kp, kd, QD[b], vd, gcomp, lim, coul,
                         veps, mode, n, dt, every, log_every, bound2, XL[b], UL[b], EL[b])
        ST[b, 0], ST[b, 1] = st, k


def _error(st: int, k: int, b: int, XL, UL, T, t0: float, dt: float, log_every: int,
           n_log: int):
    """The SimulationError of rollout b whose kernel stopped at step k with status st."""
    from robodyn.errors import SimulationError

    # diverged (st = −1, k = the step after it): the kernel wrote x after the logs so far;
    # a failed step k: x_bad is the last state logged before it
    jk = (k - 1) // log_every if st == -1 else k // log_every
    x_bad = XL[min(jk + 1, n_log - 1)] if st == -1 else XL[jk]
    err = SimulationError(
        f"the state diverged at t = {t0 + k * dt:.6g} s (step {k}, rollout {b}): x = "
        f"{np.array2string(x_bad, precision=5, threshold=40)}" if st == -1 else
        f"the dynamics failed at t = {t0 + k * dt:.6g} s (rollout {b}, kernel status {st})")
    err.t = t0 + k * dt
    err.x = x_bad
    err.x_prev = XL[jk]
    err.trajectory = Trajectory(T[:jk + 1], XL[:jk + 1], UL[:jk + 1])
    return err


def run(system, x0: np.ndarray, t0: float, n: int, dt: float, controller, log_every: int,
        divergence_bound: float, u=None):
    """The compiled loop; returns (T, X, U, signals, info) or None when not applicable.

    Without a controller the input is the constant ``u`` (default zeros), (nu,) or (B, nu).
    """
    every = _every(controller, dt)
    if every is None:
        return None
    import time

    from robodyn.errors import InputError

    model = system.model
    nq, nv, nu = model.nq, model.nv, system.nu
    batched = x0.ndim == 2
    X0 = np.ascontiguousarray(x0.reshape(-1, nq + nv))
    B = X0.shape[0]
    # inputs as writable copies: a read-only array would compile another signature
    if controller is None:
        uc = np.zeros(nu) if u is None else np.asarray(u, dtype=float)
        try:
            UF = np.array(np.broadcast_to(uc, (B, nu) if batched else (nu,)),
                          dtype=float).reshape(B, nu)
        except ValueError:
            raise InputError(f"u must broadcast to ({'B, ' if batched else ''}{nu},), got "
                             f"shape {uc.shape}") from None
        QD, vd = np.zeros((B, nu)), np.zeros(nu)
        qidx = np.zeros(nu, dtype=np.int64)
        kp = kd = np.zeros(nu)
        gcomp = False
    else:
        controller.reset()
        qd = controller.q_des
        QD = X0[:, controller.q_index].copy() if qd is None else \
            np.array(np.broadcast_to(qd, (B, nu)), dtype=float)
        vd = np.array(np.broadcast_to(controller.v_des, (nu,)), dtype=float)
        UF = np.zeros((B, nu))
        qidx, kp, kd = controller.q_index, controller.kp, controller.kd
        gcomp = bool(controller.gravity_compensation)
    mode = USE_V | USE_A | USE_GRAVITY | (USE_DAMPING if system.damping else 0)
    n_log = n // log_every + 1 + (1 if n % log_every else 0)
    XL = np.full((B, n_log, nq + nv), np.nan)
    UL = np.zeros((B, n_log, nu))
    EL = np.zeros((B, n_log, nu))
    ST = np.zeros((B, 2), dtype=np.int64)
    P = _dyn_cache(model).P
    args = (nq, nv, system.actuated, qidx, kp, kd)
    tail = (gcomp, system.torque_limit, system.coulomb, float(system.friction_velocity),
            int(mode))
    loop = (int(n), float(dt), int(every), int(log_every), float(divergence_bound) ** 2)
    if system.hard is not None:
        from robodyn.sim._compiled_hard import run_hard

        return run_hard(system, X0, P, args, QD, vd, UF, tail, loop, batched, t0, n, dt,
                        controller, every, log_every, n_log)
    general = _general(system, controller)
    one, many = _kernels(general)
    if general:
        from robodyn.sim._compiled_contacts import contact_tables

        PL, CP = contact_tables(system)
        tail = (*tail, PL, CP, system._sq, system._sv, system._fq, system._fv, float(t0))
    wall0 = time.perf_counter()
    if B < PARALLEL_MIN:  # serial: small batches do not pay for the parallel kernel
        Pb = P.copy()
        for b in range(B):
            uf = (UF[b],) if general else ()
            ST[b] = one(Pb, X0[b], *args, QD[b], vd, *uf, *tail, *loop, XL[b], UL[b],
                        EL[b])
    else:
        uf = (UF,) if general else ()
        many(P, X0, *args, QD, vd, *uf, *tail, *loop, XL, UL, EL, ST)
    wall = time.perf_counter() - wall0
    T = t0 + dt * np.minimum(np.arange(n_log) * log_every, n)
    bad = np.flatnonzero(ST[:, 0] != 0)
    if bad.size:
        b = int(bad[0])
        raise _error(int(ST[b, 0]), int(ST[b, 1]), b, XL[b], UL[b], T, t0, dt, log_every,
                     n_log)
    X = XL.transpose(1, 0, 2) if batched else XL[0]
    U = UL.transpose(1, 0, 2) if batched else UL[0]
    E = EL.transpose(1, 0, 2) if batched else EL[0]
    info = {"engine": "compiled", "wall_time": wall,
            "controller_calls": 0 if controller is None else math.ceil(n / every),
            "controller": None if controller is None else "JointPD"}
    return T, X, U, ({} if controller is None else {"q_error": E}), info
