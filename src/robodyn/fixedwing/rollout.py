"""Fast simulation: the compiled closed loop (single and batched) and the generic route.

:func:`rollout` and :func:`rollout_batch` step the Techpod-style models
(:class:`CoefficientModel` / :class:`BeardMcLainAero` aerodynamics,
:class:`QuadraticThrust`) with fixed-step RK4 and the autopilot entirely in
compiled code, under a constant NED wind. :func:`simulate` runs any aircraft
(plug-in models, Dryden gusts, the quaternion variant) through
``robodyn.sim.simulate`` — or, where that engine is not installed, a small
fixed-step RK4 loop with the same zero-order-hold controller semantics.

>>> from robodyn.fixedwing import techpod, trim
>>> r = trim(techpod(), 13.0)
>>> tr = rollout(techpod(), r.state, 2.0, inputs=r.inputs)
>>> bool(abs(tr.x[-1, 0] - r.state[0]) < 1e-9)
True
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from robodyn._typing import ArrayLike
from robodyn.errors import InputError, SimulationError

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    from robodyn.fixedwing.aircraft import Aircraft
    from robodyn.fixedwing.autopilot import Autopilot
    from robodyn.fixedwing.eom import FixedWing
    from robodyn.sim.trajectory import Trajectory

__all__ = ["FastTrajectory", "rollout", "rollout_batch", "simulate"]


@dataclass
class FastTrajectory:
    """t (N,) [s], x (N, 12), u (N, 4) (u[0] is the first step's input)."""

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray
    info: dict = field(default_factory=dict)


def _setup(aircraft, autopilot, inputs, wind):
    from robodyn.fixedwing._kernels import pack

    P, AP, TP = pack(aircraft)
    w = np.zeros(3) if wind is None else np.asarray(wind, dtype=float).reshape(3)
    if autopilot is None and inputs is None:
        raise InputError("give an autopilot or constant inputs")
    u0 = np.zeros(4) if inputs is None else np.asarray(inputs, dtype=float).reshape(4)
    return P, AP, TP, w, u0


def rollout(aircraft: Aircraft, x0: ArrayLike, duration: float, dt: float = 1.0 / 120.0, *,
            autopilot: Autopilot | None = None,
            inputs: ArrayLike | None = None, wind: ArrayLike | None = None,
            every: int = 1) -> FastTrajectory:
    """Closed-loop (``autopilot``) or open-loop (constant ``inputs``) RK4 run, compiled.

    The autopilot is called before every step (its rate becomes 1/dt); its memory
    carries over, so call ``autopilot.reset()`` for a fresh start. ``every``: keep
    every k-th state. ``wind``: constant NED vector [m/s].
    """
    from robodyn.fixedwing._kernels import rollout as _ro

    P, AP, TP, w, u0 = _setup(aircraft, autopilot, inputs, wind)
    n = round(duration / dt)
    if n < 1 or every < 1:
        raise InputError("duration must cover at least one step and every >= 1")
    m = n // every
    xs = np.empty((m + 1, 12))
    us = np.empty((m, 4))
    x0 = np.ascontiguousarray(np.asarray(x0, dtype=float)[:12])
    if autopilot is not None:
        autopilot.config[39] = dt
        autopilot.rate = 1.0 / dt
        G, mem = autopilot.config, autopilot.memory
        wind_ap = w
    else:
        G, mem, wind_ap = np.zeros(64), np.zeros(12), w
    _ro(P, AP, TP, G, mem, x0, wind_ap, dt, n, every, u0, autopilot is not None, xs, us)
    if not np.isfinite(xs).all():
        raise SimulationError(f"{aircraft.name}: the rollout diverged (non-finite state)")
    u = np.vstack([us, us[-1:]]) if m else np.tile(u0, (1, 1))
    return FastTrajectory(np.arange(m + 1) * dt * every, xs, u, {"steps": n, "dt": dt})


def rollout_batch(aircraft: Aircraft, x0: ArrayLike, duration: float, dt: float = 1.0 / 120.0, *,
                  autopilot: Autopilot | Sequence[Autopilot] | None = None,
                  inputs: ArrayLike | None = None, wind: ArrayLike | None = None) -> np.ndarray:
    """Final states (B, 12) of B independent rollouts from x0 (B, 12), in parallel.

    ``autopilot``: one (copied per rollout) or a list of B; ``inputs``: (4,) or (B, 4).
    """
    from robodyn.fixedwing._kernels import rollout_batch as _rb

    x0 = np.ascontiguousarray(np.asarray(x0, dtype=float))
    if x0.ndim != 2 or x0.shape[1] != 12:
        raise InputError(f"x0 must have shape (B, 12), got {x0.shape}")
    B = x0.shape[0]
    P, AP, TP, w, _ = _setup(aircraft, autopilot, None if inputs is None else
                             np.asarray(inputs, float).reshape(-1, 4)[0], wind)
    n = round(duration / dt)
    U = np.zeros((B, 4)) if inputs is None else np.ascontiguousarray(
        np.broadcast_to(np.asarray(inputs, float), (B, 4)))
    if autopilot is not None:
        aps = autopilot if isinstance(autopilot, list | tuple) else [autopilot] * B
        if len(aps) != B:
            raise InputError(f"give one autopilot or {B}, got {len(aps)}")
        G = np.stack([a.config for a in aps]).copy()
        G[:, 39] = dt
        mem = np.stack([a.memory for a in aps]).copy()
    else:
        G, mem = np.zeros((B, 64)), np.zeros((B, 12))
    xf = np.empty((B, 12))
    _rb(P, AP, TP, G, mem, x0, w, dt, n, U, autopilot is not None, xf)
    return xf


def _local_rk4(system, x0, t_final, dt, controller, u):
    """Fixed-step RK4 with a zero-order-hold controller (used when robodyn.sim is absent)."""
    n = round(t_final / dt)
    x = np.asarray(x0, dtype=float).copy()
    xs, us, ts = [x.copy()], [], [0.0]
    integ = getattr(system, "integrate", None) or (lambda x, d: x + d)
    period = 1.0 / controller.rate if controller is not None and getattr(
        controller, "rate", None) else dt
    uk = np.zeros(system.nu) if u is None else np.asarray(u, float)
    next_ctrl = 0.0
    for k in range(n):
        t = k * dt
        if controller is not None and t >= next_ctrl - 1e-12:
            uk = np.asarray(controller(t, x), float)
            next_ctrl += period
        k1 = system.f(t, x, uk)
        k2 = system.f(t + dt / 2, integ(x, 0.5 * dt * k1), uk)
        k3 = system.f(t + dt / 2, integ(x, 0.5 * dt * k2), uk)
        k4 = system.f(t + dt, integ(x, dt * k3), uk)
        x = integ(x, dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4))
        if not np.isfinite(x).all():
            raise SimulationError(f"simulation diverged at t = {t + dt:.3f} s")
        xs.append(x.copy())
        us.append(uk.copy())
        ts.append((k + 1) * dt)
    us.append(uk.copy())
    return FastTrajectory(np.array(ts), np.array(xs), np.array(us), {"engine": "local rk4"})


def simulate(system: Aircraft | FixedWing, x0: ArrayLike, t_final: float, dt: float = 0.01,
             controller: Callable[..., ArrayLike] | None = None,
             u: ArrayLike | None = None) -> Trajectory | FastTrajectory:
    """Run a System (an :class:`Aircraft` or :class:`FixedWing`) with fixed-step RK4.

    Uses ``robodyn.sim.simulate`` when available (its :class:`Trajectory` comes
    back), else the local RK4 loop (a :class:`FastTrajectory`, ``info["engine"]``
    says which).

    >>> from robodyn.fixedwing import techpod, trim
    >>> r = trim(techpod(), 13.0)
    >>> tr = simulate(techpod(), r.state, 0.1, 0.01, u=r.inputs)
    >>> tr.x.shape[1]
    12
    """
    if controller is not None:
        controller.reset()
    try:
        from robodyn.sim import simulate as sim_simulate
    except ImportError:
        sim_simulate = None
    if sim_simulate is not None:
        kw = {} if u is None else {"u": np.asarray(u, float)}
        tr = sim_simulate(system, np.asarray(x0, float), t_final, dt, controller=controller,
                          integrator="rk4", progress=False, **kw)
        tr.info["engine"] = "robodyn.sim"
        return tr
    return _local_rk4(system, x0, t_final, dt, controller, u)
