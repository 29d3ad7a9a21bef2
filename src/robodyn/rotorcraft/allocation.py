"""Control allocation: wrench (T, M_x, M_y, M_z) → rotor speeds, with saturation and failures.

The allocation matrix A (:meth:`Multirotor.allocation_matrix`) maps squared rotor speeds to
the wrench, U = A ω². Its pseudo-inverse gives the minimum-norm ω² = A⁺ U. Two ways to
respect ω_min² ≤ ω² ≤ ω_max²:

* ``"clip"`` — the course: ω² = clip(A⁺ U) (at zero below).
* ``"prioritized"`` — thrust, then roll/pitch, then yaw. Each level is solved by the
  redistributed pseudo-inverse (rotors that would leave their limits are fixed at the bound
  and the wrench re-solved with the others, which uses the null space of redundant
  layouts): the exact wrench if it fits; else (T, M_x, M_y) exactly and the largest part of
  M_z that fits (bisection); else T with the largest fraction of (M_x, M_y); else the
  largest thrust.

A failed rotor (efficiency 0) has a zero column in A, so A⁺ never commands it.

>>> import numpy as np, robodyn as rd
>>> hexa = rd.rotorcraft.hexacopter()
>>> alloc = Allocator(hexa)
>>> U = np.array([15.0, 0.1, -0.2, 0.05])
>>> bool(np.allclose(hexa.allocation_matrix() @ alloc(U) ** 2, U))
True
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from robodyn._checks import as_array
from robodyn.errors import InputError
from robodyn.rotorcraft.vehicle import Multirotor

__all__ = ["ALLOCATION_METHODS", "Allocator", "delivered_wrench"]

ALLOCATION_METHODS = ("clip", "prioritized")
CLIP, PRIORITIZED = 0, 1
_ALL4, _RP3, _T1, _YAW, _RP_AXES, _THRUST_AXIS = (np.arange(4), np.arange(3), np.arange(1),
                                                  np.array([3]), np.array([1, 2]), np.array([0]))


@njit(cache=True, error_model="numpy")
def _solve_small(M, r, k):
    """Solve M[:k, :k] y = r[:k] in place (partial pivoting); False if singular."""
    big = 0.0
    for i in range(k):
        for j in range(k):
            big = max(big, abs(M[i, j]))
    for c in range(k):
        p = c
        for i in range(c + 1, k):
            if abs(M[i, c]) > abs(M[p, c]):
                p = i
        if abs(M[p, c]) <= 1e-13 * big:
            return False
        if p != c:
            for j in range(k):
                M[c, j], M[p, j] = M[p, j], M[c, j]
            r[c], r[p] = r[p], r[c]
        for i in range(c + 1, k):
            f = M[i, c] / M[c, c]
            for j in range(c, k):
                M[i, j] -= f * M[c, j]
            r[i] -= f * r[c]
    for c in range(k - 1, -1, -1):
        acc = r[c]
        for j in range(c + 1, k):
            acc -= M[c, j] * r[j]
        r[c] = acc / M[c, c]
    return True


@njit(cache=True, error_model="numpy")
def _solve_psd(M, r, k):
    """r ← y with M y = r for a PSD M = B Bᵀ that may be singular: damped solves with
    iterative refinement (→ the min-norm B ᵀy when the system is consistent). False if the
    residual stays large (the wrench rows cannot be met)."""
    tr = 0.0
    rn = 0.0
    for i in range(k):
        tr += M[i, i]
        rn += r[i] * r[i]
    if tr <= 0.0:
        return rn == 0.0
    eps = 1e-11 * tr
    Md = np.empty((4, 4))
    y = np.zeros(4)
    res = np.empty(4)
    for i in range(k):
        res[i] = r[i]
    for _ in range(4):
        for i in range(k):
            for j in range(k):
                Md[i, j] = M[i, j] + (eps if i == j else 0.0)
        if not _solve_small(Md, res, k):
            return False
        for i in range(k):
            y[i] += res[i]
        err = 0.0
        for i in range(k):
            acc = r[i]
            for j in range(k):
                acc -= M[i, j] * y[j]
            res[i] = acc
            err += acc * acc
    if err > 1e-18 * max(rn, 1e-300) and err > 1e-28:
        return False
    for i in range(k):
        r[i] = y[i]
    return True


@njit(cache=True, error_model="numpy")
def _bounded(A, U, rows, lo, hi, w2, fixed):
    """Redistributed pseudo-inverse: min-norm ω² meeting the wrench rows ``rows`` (a prefix
    list of row indices) within [lo, hi], fixing the worst-violating rotor at its bound and
    re-solving with the others. True if an exact solution within the bounds was found."""
    n = A.shape[1]
    k = rows.shape[0]
    M = np.empty((4, 4))
    r = np.empty(4)
    for i in range(n):
        fixed[i] = hi[i] <= lo[i]
        if fixed[i]:
            w2[i] = lo[i]
    for _ in range(n + 1):
        for a in range(k):
            ra = rows[a]
            acc = U[ra]
            for i in range(n):
                if fixed[i]:
                    acc -= A[ra, i] * w2[i]
            r[a] = acc
            for b in range(k):
                rb = rows[b]
                acc = 0.0
                for i in range(n):
                    if not fixed[i]:
                        acc += A[ra, i] * A[rb, i]
                M[a, b] = acc
        if not _solve_psd(M, r, k):
            return False
        worst, wi, wb = 0.0, -1, 0.0
        for i in range(n):
            if fixed[i]:
                continue
            v = 0.0
            for a in range(k):
                v += A[rows[a], i] * r[a]
            w2[i] = v
            scale = max(hi[i] - lo[i], 1.0) if hi[i] < np.inf else max(abs(v), 1.0)
            if v < lo[i] and (lo[i] - v) / scale > worst:
                worst, wi, wb = (lo[i] - v) / scale, i, lo[i]
            elif v > hi[i] and (v - hi[i]) / scale > worst:
                worst, wi, wb = (v - hi[i]) / scale, i, hi[i]
        if wi < 0 or worst < 1e-12:
            return True
        fixed[wi] = True
        w2[wi] = wb
    return False


@njit(cache=True, error_model="numpy")
def _scaled(A, U, rows, lo, hi, w2, fixed, V, axes, base, goal):
    """Largest s ∈ [0, 1] (bisection) with V = base + s (goal − base) on ``axes`` solvable."""
    for j in range(4):
        V[j] = U[j]
    for a in range(axes.shape[0]):
        V[axes[a]] = goal[a]
    if _bounded(A, V, rows, lo, hi, w2, fixed):
        return 1.0
    s_lo, s_hi = 0.0, 1.0
    for _ in range(12):
        s = 0.5 * (s_lo + s_hi)
        for a in range(axes.shape[0]):
            V[axes[a]] = base[a] + s * (goal[a] - base[a])
        if _bounded(A, V, rows, lo, hi, w2, fixed):
            s_lo = s
        else:
            s_hi = s
    for a in range(axes.shape[0]):
        V[axes[a]] = base[a] + s_lo * (goal[a] - base[a])
    _bounded(A, V, rows, lo, hi, w2, fixed)
    return s_lo


@njit(cache=True, error_model="numpy", inline="always")
def _unsaturated(A, P, U, lo, hi, w2):
    """w2 ← A⁺ U; True if it lies within [lo, hi] and meets U exactly (A w2 = U to round-off),
    i.e. it is the min-norm solution :func:`_bounded` would find with no rotor fixed."""
    n = P.shape[0]
    for i in range(n):
        if hi[i] <= lo[i]:
            return False
        v = P[i, 0] * U[0] + P[i, 1] * U[1] + P[i, 2] * U[2] + P[i, 3] * U[3]
        if v < lo[i] or v > hi[i]:
            return False
        w2[i] = v
    err = 0.0
    rn = 0.0
    for a in range(4):
        acc = U[a]
        for i in range(n):
            acc -= A[a, i] * w2[i]
        err += acc * acc
        rn += U[a] * U[a]
    return err <= 1e-24 * rn or err <= 1e-28


@njit(cache=True, error_model="numpy")
def allocate(A, P, U, lo, hi, mode, w2, tmp):
    """w2 ← ω² for the wrench U (4,); A (4, n), P = A⁺ (n, 4); tmp (2, n) workspace.

    ``prioritized``: exact if possible; else (T, M_x, M_y) exactly and as much of M_z as
    fits; else T and a scaled (M_x, M_y); else a scaled T. Each level is solved by the
    redistributed pseudo-inverse (saturated rotors fixed at their bounds, the rest re-solved).
    """
    n = P.shape[0]
    if mode == CLIP:
        for i in range(n):
            v = P[i, 0] * U[0] + P[i, 1] * U[1] + P[i, 2] * U[2] + P[i, 3] * U[3]
            w2[i] = lo[i] if v < lo[i] else (hi[i] if v > hi[i] else v)
        return
    if _unsaturated(A, P, U, lo, hi, w2):
        return
    fixed = tmp[0] > 1e300  # boolean workspace
    all4 = _ALL4
    if _bounded(A, U, all4, lo, hi, w2, fixed):
        return
    V = np.empty(4)
    rp = _RP3
    if _bounded(A, U, rp, lo, hi, w2, fixed):
        # yaw as far as it goes, starting from the yaw this solution gives
        y0 = 0.0
        for i in range(n):
            y0 += A[3, i] * w2[i]
        _scaled(A, U, all4, lo, hi, w2, fixed, V, _YAW, np.array([y0]), np.array([U[3]]))
        return
    t_only = _T1
    zero2 = np.zeros(2)
    goal = np.array([U[1], U[2]])
    V[0], V[1], V[2], V[3] = U[0], 0.0, 0.0, 0.0
    if _bounded(A, V, rp, lo, hi, w2, fixed):
        _scaled(A, V, rp, lo, hi, w2, fixed, tmp[1, :4], _RP_AXES, zero2, goal)
        return
    _scaled(A, V, t_only, lo, hi, w2, fixed, tmp[1, :4], _THRUST_AXIS, np.array([0.0]),
            np.array([U[0]]))
    for i in range(n):
        w2[i] = lo[i] if w2[i] < lo[i] else (hi[i] if w2[i] > hi[i] else w2[i])


@njit(cache=True, error_model="numpy")
def allocate_speeds(A, P, U, lo, hi, mode, out, tmp):
    """out ← ω = √ω² (see :func:`allocate`)."""
    allocate(A, P, U, lo, hi, mode, out, tmp)
    for i in range(out.shape[0]):
        out[i] = math.sqrt(out[i])


class Allocator:
    """Wrench → rotor speeds for one vehicle: ``alloc(U) -> ω`` [rad/s], ``alloc.squared(U)``.

    ``method`` is ``"clip"`` (the course's pseudo-inverse with ω² clipped to the limits) or
    ``"prioritized"`` (thrust, roll/pitch, then yaw; see the module docstring). The matrix
    honours the vehicle's failed rotors.
    """

    def __init__(self, vehicle: Multirotor, method: str = "prioritized") -> None:
        if method not in ALLOCATION_METHODS:
            raise InputError(f"unknown allocation method {method!r}; choose one of: "
                             f"{', '.join(ALLOCATION_METHODS)}")
        if not isinstance(vehicle, Multirotor):
            raise InputError(f"vehicle must be a Multirotor, got {type(vehicle).__name__}")
        p = vehicle.params
        self.vehicle = vehicle
        self.method = method
        self.mode = CLIP if method == "clip" else PRIORITIZED
        self.A = np.ascontiguousarray(vehicle.allocation_matrix())
        self.P = np.ascontiguousarray(np.linalg.pinv(self.A))
        self.rank = int(np.linalg.matrix_rank(self.A))
        alive = p.efficiency > 0
        self.lo = np.where(alive, p.omega_min**2, 0.0)
        self.hi = np.where(alive, p.omega_max**2, 0.0)
        self._tmp = np.zeros((2, max(p.n_rotors, 4)))

    def squared(self, U: ArrayLike) -> np.ndarray:
        """ω² (n,) for the wrench U = (T [N], M_x, M_y, M_z [N m])."""
        U = as_array(U, "U", (4,))
        if U.shape != (4,):
            raise InputError(f"U must have shape (4,), got {U.shape}")
        out = np.empty(self.P.shape[0])
        allocate(self.A, self.P, U, self.lo, self.hi, self.mode, out, self._tmp)
        return out

    def __call__(self, U: ArrayLike) -> np.ndarray:
        return np.sqrt(self.squared(U))


def delivered_wrench(vehicle: Multirotor, omega: ArrayLike) -> np.ndarray:
    """(T, M_x, M_y, M_z) that rotor speeds ω produce: A ω².

    >>> import robodyn as rd
    >>> hexa = rd.rotorcraft.hexacopter()
    >>> delivered_wrench(hexa, hexa.hover_rotor_speeds()).round(6).tolist()
    [14.715, 0.0, 0.0, 0.0]
    """
    w = as_array(omega, "omega", (vehicle.n_rotors,))
    return (vehicle.allocation_matrix() @ (w**2)[..., None])[..., 0]
