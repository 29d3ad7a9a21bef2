"""Batched and compiled simulation of multicopters: many vehicles, one compiled loop.

* :func:`batch_dynamics` — f(params, x, u) over N states at once, (N, nx) → (N, ndx).
* :func:`rollout` — closed-loop runs of a compiled controller (:class:`GeometricController`,
  :class:`CourseCascade`, :class:`ThrustVectorController`) at its rate, with RKMK4
  sub-steps, a tabulated wind, and N vehicles in parallel (numba ``prange``). The loop is the
  same arithmetic as the Python objects (controller kernels, allocation, ``Multirotor.step``).

>>> import numpy as np, robodyn as rd
>>> quad = rd.rotorcraft.quadrotor()
>>> ref = rd.rotorcraft.Circle(radius=1.0, period=5.0, center=(0, 0, 1))
>>> ctrl = rd.rotorcraft.GeometricController(quad, ref)
>>> res = rollout(quad, ctrl, quad.hover_state((1, 0, 1)), t_final=5.0)
>>> res.x.shape, bool(np.abs(res.x[-1, :3] - ref(5.0).position).max() < 0.05)
((501, 13), True)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numba import njit, prange
from numpy.typing import ArrayLike

from robodyn._checks import as_array
from robodyn.errors import InputError, SimulationError
from robodyn.rotorcraft import _control_kernels as CK
from robodyn.rotorcraft import _kernels as K
from robodyn.rotorcraft import _lanes
from robodyn.rotorcraft.trajectories import NREF, ref_eval
from robodyn.rotorcraft.vehicle import Multirotor
from robodyn.rotorcraft.wind import Wind

if TYPE_CHECKING:
    from robodyn.rotorcraft.control import (
        CourseCascade,
        GeometricController,
        ThrustVectorController,
    )

__all__ = ["RolloutResult", "batch_dynamics", "rollout"]


def batch_dynamics(vehicle: Multirotor, X: ArrayLike, U: ArrayLike,
                   wind: ArrayLike = (0, 0, 0)) -> np.ndarray:
    """Tangent rates (N, ndx) of N states (N, nx) under inputs (N, nu) and winds ((N,) 3).

    >>> import robodyn as rd
    >>> hexa = rd.rotorcraft.hexacopter()
    >>> X = np.tile(hexa.hover_state(), (5, 1)); U = np.tile(hexa.hover_rotor_speeds(), (5, 1))
    >>> float(np.abs(batch_dynamics(hexa, X, U)).max()) < 1e-12
    True
    """
    X = as_array(X, "X", (vehicle.nx,)).reshape(-1, vehicle.nx)
    U = as_array(U, "U", (vehicle.nu,)).reshape(-1, vehicle.nu)
    if X.shape[0] != U.shape[0]:
        raise InputError(f"X and U must have the same number of rows, got {X.shape[0]}, "
                         f"{U.shape[0]}")
    W = np.ascontiguousarray(np.broadcast_to(as_array(wind, "wind", (3,)), (X.shape[0], 3)))
    out = np.empty((X.shape[0], vehicle.ndx))
    K.rates_batch(np.ascontiguousarray(X), np.ascontiguousarray(U), W, vehicle._geo,
                  vehicle._sc, vehicle._J, vehicle._Jinv, out)
    return out


CHUNK = 512  # control steps per reference table (shared by all vehicles of a batch)


@njit(cache=True, error_model="numpy")
def _ref_table(rkind, rdata, s0, ns, dtc, tab):
    """tab[j] ← the reference at t = (s0 + j) dtc, j < ns."""
    for j in range(ns):
        ref_eval(rkind, rdata, (s0 + j) * dtc, tab[j])


@njit(cache=True, error_model="numpy")
def _run(i, X, Ul, s0, ns, tab, dtc, nsub, kind, gains, A, P, lo, hi, amode, wind, wdt, geo,
         sc, J, Jinv, log_every, X_out, U_out):
    """Vehicle i from its state X[i] through control steps s0 … s0 + ns − 1 (no Python)."""
    nx = X.shape[1]
    n = geo.shape[0]
    S = np.empty((K.NWS, nx))  # S[0] is the state (RKMK4 works in place on it)
    x = np.empty(nx)
    ref = np.empty(NREF)
    for k in range(nx):
        S[0, k] = X[i, k]
    U = np.empty(4)
    u = np.empty(n)
    tmp = np.zeros((2, max(n, 4)))
    W = np.zeros((4, 3, 3))
    h = dtc / nsub
    nw = wind.shape[0]
    for j in range(ns):
        s = s0 + j
        t = s * dtc
        for k in range(nx):
            x[k] = S[0, k]
        for k in range(NREF):
            ref[k] = tab[j, k]
        CK.control_speeds(kind, gains, x, ref, sc[K.M], sc[K.G], J, A, P, lo, hi, amode, U, u,
                          tmp, W)
        for q in range(nsub):
            kw = min(int((t + q * h) / wdt + 1e-9), nw - 1)
            K.rkmk4_rows(S, u, wind[kw, 0], wind[kw, 1], wind[kw, 2], h, geo, sc, J, Jinv)
        if log_every > 0 and (s + 1) % log_every == 0:
            k = (s + 1) // log_every
            for c in range(nx):
                X_out[k, i, c] = S[0, c]
            for c in range(n):
                U_out[k - 1, i, c] = u[c]
    for k in range(nx):
        X[i, k] = S[0, k]
    for k in range(n):
        Ul[i, k] = u[k]


@njit(cache=True, error_model="numpy")
def _rollout_serial(X, Ul, nsteps, dtc, nsub, kind, gains, rkind, rdata, A, P, lo, hi, amode,
                    wind, wdt, geo, sc, J, Jinv, log_every, X_out, U_out):
    tab = np.empty((min(CHUNK, nsteps), NREF))
    for s0 in range(0, nsteps, CHUNK):
        ns = min(CHUNK, nsteps - s0)
        _ref_table(rkind, rdata, s0, ns, dtc, tab)
        for i in range(X.shape[0]):
            _run(i, X, Ul, s0, ns, tab, dtc, nsub, kind, gains, A, P, lo, hi, amode, wind, wdt,
                 geo, sc, J, Jinv, log_every, X_out, U_out)


@njit(cache=True, error_model="numpy", parallel=True)
def _rollout_parallel(X, Ul, nsteps, dtc, nsub, kind, gains, rkind, rdata, A, P, lo, hi, amode,
                      wind, wdt, geo, sc, J, Jinv, log_every, X_out, U_out):
    tab = np.empty((min(CHUNK, nsteps), NREF))
    for s0 in range(0, nsteps, CHUNK):
        ns = min(CHUNK, nsteps - s0)
        _ref_table(rkind, rdata, s0, ns, dtc, tab)
        for i in prange(X.shape[0]):
            _run(i, X, Ul, s0, ns, tab, dtc, nsub, kind, gains, A, P, lo, hi, amode, wind, wdt,
                 geo, sc, J, Jinv, log_every, X_out, U_out)


@dataclass(frozen=True)
class RolloutResult:
    """t (K,) [s]; x (K, nx) or (K, N, nx) states; u (K−1, nu) or (K−1, N, nu) the rotor-speed
    commands held over each logged interval."""

    t: np.ndarray
    x: np.ndarray
    u: np.ndarray


KERNELS = ("auto", "lanes", "rows")
LANES_MIN = 16  # "auto" runs batches of at least this many quadrotors on the lane kernel


def rollout(vehicle: Multirotor,
            controller: GeometricController | CourseCascade | ThrustVectorController,
            x0: ArrayLike, t_final: float,
            substeps: int = 2, wind: Wind | None = None, wind_dt: float = 0.01,
            log_every: int = 1, parallel: bool | None = None,
            kernel: str = "auto") -> RolloutResult:
    """Closed-loop simulation of N vehicles in one compiled loop.

    The controller runs at ``controller.rate`` (zero-order hold); each control period is
    integrated by ``substeps`` RKMK4 steps. ``x0`` (nx,) or (N, nx). ``log_every`` control
    steps are logged (0: only the final state). ``parallel`` defaults to N > 1.
    ``kernel``: ``"rows"`` steps one vehicle at a time (any rotor count); ``"lanes"``
    (quadrotors) runs blocks of vehicles as SIMD lanes, structure of arrays, the same
    arithmetic to round-off; ``"auto"`` picks lanes for batches of ≥ 16 quadrotors.
    Raises SimulationError if a state becomes non-finite.
    """
    if kernel not in KERNELS:
        raise InputError(f"unknown kernel {kernel!r}; choose one of: {', '.join(KERNELS)}")
    if kernel == "lanes" and vehicle.n_rotors != _lanes.NR:
        raise InputError(f"the lane kernel needs {_lanes.NR} rotors, the vehicle has "
                         f"{vehicle.n_rotors}")
    kinds = (CK.GEOMETRIC, CK.CASCADE, CK.THRUST_VECTOR)
    if getattr(controller, "kind", None) not in kinds or getattr(controller, "vehicle",
                                                                 None) is None:
        raise InputError("rollout needs a GeometricController, CourseCascade or "
                         "ThrustVectorController")
    if controller.vehicle.params is not vehicle.params:
        raise InputError("the controller was built for a different vehicle")
    rate = controller.rate
    if rate is None:
        raise InputError("rollout needs a controller with a rate [Hz]")
    x0 = as_array(x0, "x0", (vehicle.nx,))
    single = x0.ndim == 1
    X0 = np.ascontiguousarray(x0.reshape(-1, vehicle.nx))
    N = X0.shape[0]
    dtc = 1.0 / rate
    nsteps = round(t_final * rate)
    if nsteps < 1 or abs(nsteps * dtc - t_final) > 1e-9 * max(1.0, t_final):
        raise InputError(f"t_final ({t_final}) must be a positive multiple of 1/rate ({dtc})")
    if int(substeps) != substeps or substeps < 1:
        raise InputError(f"substeps must be a positive integer, got {substeps}")
    if int(log_every) != log_every or log_every < 0:
        raise InputError(f"log_every must be a non-negative integer, got {log_every}")
    if not (np.isfinite(wind_dt) and wind_dt > 0):
        raise InputError(f"wind_dt must be a positive number, got {wind_dt!r}")
    W = (np.zeros((1, 3)) if wind is None
         else np.ascontiguousarray(wind.sample(t_final, wind_dt)))
    nlog = 1 if log_every == 0 else nsteps // log_every
    Xo = np.empty((nlog + 1, N, vehicle.nx))
    Uo = np.empty((nlog, N, vehicle.nu))
    a = controller.allocator
    ref = controller.reference
    X = X0.copy()
    Ul = np.zeros((N, vehicle.nu))
    Xo[0] = X0
    if parallel is None:
        parallel = N > 1
    if kernel == "auto":
        kernel = "lanes" if vehicle.n_rotors == _lanes.NR and N >= LANES_MIN else "rows"
    rargs = (controller.kind, controller.gains, ref.kind, ref.data, a.A, a.P, a.lo, a.hi,
             a.mode, W, float(wind_dt))
    if kernel == "lanes":
        prm = _lanes.pack_params(vehicle._geo, vehicle._sc, vehicle._J, vehicle._Jinv)
        (_lanes.rollout_parallel if parallel else _lanes.rollout_serial)(
            X, Ul, nsteps, dtc, int(substeps), *rargs, prm, int(log_every), Xo, Uo)
        redo = np.flatnonzero(~np.isfinite(X).all(axis=1))
        if redo.size:
            # a sub-step turned by more than the attitude series covers (or it diverged):
            # those vehicles again on the row kernel, which decides
            Xr, Ulr = np.ascontiguousarray(X0[redo]), np.zeros((redo.size, vehicle.nu))
            Xor, Uor = np.empty((nlog + 1, redo.size, vehicle.nx)), np.empty((nlog, redo.size,
                                                                               vehicle.nu))
            Xor[0] = Xr
            _rollout_serial(Xr, Ulr, nsteps, dtc, int(substeps), *rargs, vehicle._geo,
                            vehicle._sc, vehicle._J, vehicle._Jinv, int(log_every), Xor, Uor)
            X[redo], Ul[redo], Xo[:, redo], Uo[:, redo] = Xr, Ulr, Xor, Uor
    else:
        (_rollout_parallel if parallel else _rollout_serial)(
            X, Ul, nsteps, dtc, int(substeps), *rargs, vehicle._geo, vehicle._sc, vehicle._J,
            vehicle._Jinv, int(log_every), Xo, Uo)
    if log_every == 0:
        Xo[1], Uo[0] = X, Ul
    if not np.isfinite(Xo[-1]).all():
        raise SimulationError("the rollout diverged (non-finite state)")
    step = dtc * (log_every if log_every else nsteps)
    t = np.arange(nlog + 1) * step
    if single:
        return RolloutResult(t, Xo[:, 0], Uo[:, 0])
    return RolloutResult(t, Xo, Uo)
