"""Reference trajectories in the flat outputs (position and its derivatives, yaw).

Every reference is callable, ``ref(t) -> Flat`` (position r, velocity, acceleration, jerk,
snap [m/s^k], yaw ψ [rad], yaw rate [rad/s]), and describes itself as packed numbers
(``kind``, ``data``) that the compiled controllers and rollouts evaluate with the same code.

* :class:`Hover`, :class:`Step` — piecewise constant positions.
* :class:`Circle` — r = c + ρ (cos(Ωt + φ0), sin(Ωt + φ0), 0), yaw fixed or along the tangent.
* :class:`MinimumSnap` — piecewise 7th-order polynomials through waypoints at given times that
  minimize ∫‖r⁽⁴⁾‖² dt, at rest (v = a = j = 0) at both ends (Mellinger & Kumar 2011).

>>> c = Circle(radius=1.0, period=4.0, center=(0, 0, 1))
>>> c(1.0).position.round(6).tolist()
[0.0, 1.0, 1.0]
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from robodyn._checks import as_array
from robodyn.errors import InputError

__all__ = ["Circle", "Flat", "Hover", "MinimumSnap", "PiecewisePolynomial", "Reference", "Step"]

POLY, CIRCLE = 0, 1
NREF = 17  # r, v, a, j, s (3 each), yaw, yaw rate


@dataclass(frozen=True)
class Flat:
    """Flat outputs at one time: SI units, world frame."""

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray
    snap: np.ndarray
    yaw: float
    yaw_rate: float


@njit(cache=True, error_model="numpy")
def ref_eval(kind, data, t, out):
    """out (17,) ← flat outputs of the packed reference at time t."""
    if kind == CIRCLE:
        cx, cy, cz, rho, w, ph, mode, yaw0 = (data[0], data[1], data[2], data[3], data[4],
                                              data[5], data[6], data[7])
        a = w * t + ph
        for k in range(5):  # d^k/dt^k of (cos a, sin a) = w^k (cos, sin)(a + k π/2)
            f = rho * w**k
            ck, sk = math.cos(a + 0.5 * k * math.pi), math.sin(a + 0.5 * k * math.pi)
            out[3 * k], out[3 * k + 1], out[3 * k + 2] = f * ck, f * sk, 0.0
        out[0] += cx
        out[1] += cy
        out[2] = cz
        if mode == 1.0:  # yaw along the velocity
            out[15] = math.atan2(out[4], out[3])
            out[16] = w
        else:
            out[15], out[16] = yaw0, 0.0
        return
    nseg, nc = int(data[0]), int(data[1])
    tb = data[2 : 3 + nseg]
    co = data[3 + nseg :]
    k = 0
    while k < nseg - 1 and t >= tb[k + 1]:
        k += 1
    tau = min(max(t - tb[k], 0.0), tb[k + 1] - tb[k])
    for ch in range(4):
        base = (k * 4 + ch) * nc
        for der in range(5 if ch < 3 else 2):
            acc = 0.0
            for j in range(nc - 1, der - 1, -1):  # Horner on the der-th derivative
                fac = 1.0
                for q in range(der):
                    fac *= j - q
                acc = acc * tau + fac * co[base + j]
            if ch < 3:
                out[3 * der + ch] = acc
            else:
                out[15 + der] = acc


class Reference:
    """Base class: packed as (kind, data) for the compiled code; ``ref(t) -> Flat``."""

    kind: int
    data: np.ndarray

    def __call__(self, t: float) -> Flat:
        out = np.empty(NREF)
        ref_eval(self.kind, self.data, float(t), out)
        return Flat(out[0:3], out[3:6], out[6:9], out[9:12], out[12:15], float(out[15]),
                    float(out[16]))

    def sample(self, times: ArrayLike) -> np.ndarray:
        """(len(times), 17): r, v, a, j, s, yaw, yaw rate at each time."""
        ts = np.asarray(times, dtype=float).ravel()
        out = np.empty((ts.size, NREF))
        for i, t in enumerate(ts):
            ref_eval(self.kind, self.data, t, out[i])
        return out


class PiecewisePolynomial(Reference):
    """Segments k on [t_k, t_{k+1}] with r(t) = Σ_j c_kj (t − t_k)^j; yaw likewise.

    ``coeffs`` (nseg, 4, ncoef): channels x, y, z, yaw. Before t_0 and after the last break the
    first/last segment is evaluated at its end (the reference holds).
    """

    kind = POLY

    def __init__(self, breaks: ArrayLike, coeffs: ArrayLike) -> None:
        tb = as_array(breaks, "breaks")
        co = as_array(coeffs, "coeffs")
        if tb.ndim != 1 or tb.size < 2 or np.any(np.diff(tb) <= 0):
            raise InputError("breaks must be at least two strictly increasing times")
        if co.ndim != 3 or co.shape[:2] != (tb.size - 1, 4):
            raise InputError(f"coeffs must have shape ({tb.size - 1}, 4, ncoef), got {co.shape}")
        self.breaks, self.coeffs = tb, co
        self.data = np.concatenate([[tb.size - 1, co.shape[2]], tb, co.ravel()])


def _const(p: np.ndarray, yaw: float) -> np.ndarray:
    return np.array([*p, yaw])[:, None]


class Hover(PiecewisePolynomial):
    """Hold ``position`` [m] with ``yaw`` [rad]."""

    def __init__(self, position: ArrayLike = (0, 0, 0), yaw: float = 0.0) -> None:
        p = as_array(position, "position", (3,))
        super().__init__([0.0, 1.0], _const(p, yaw)[None])


class Step(PiecewisePolynomial):
    """Jump from ``start`` to ``end`` [m] at ``t_step`` [s] (a set-point step)."""

    def __init__(self, start: ArrayLike = (0, 0, 0), end: ArrayLike = (1, 0, 0),
                 t_step: float = 1.0, yaw: float = 0.0) -> None:
        if not t_step > 0:
            raise InputError(f"t_step must be positive, got {t_step}")
        a, b = as_array(start, "start", (3,)), as_array(end, "end", (3,))
        super().__init__([0.0, t_step, t_step + 1.0], np.stack([_const(a, yaw), _const(b, yaw)]))


class Circle(Reference):
    """A horizontal circle of ``radius`` [m] about ``center``, one turn per ``period`` [s]
    (negative: clockwise), starting at angle ``phase`` [rad]; ``yaw`` a fixed angle or
    ``"tangent"`` (heading along the velocity)."""

    kind = CIRCLE

    def __init__(self, radius: float = 1.0, period: float = 5.0, center: ArrayLike = (0, 0, 0),
                 phase: float = 0.0, yaw: float | str = 0.0) -> None:
        if not radius > 0 or not np.isfinite(period) or period == 0:
            raise InputError(f"radius must be positive and period nonzero, got {radius}, {period}")
        if isinstance(yaw, str) and yaw != "tangent":
            raise InputError(f"yaw must be an angle or 'tangent', got {yaw!r}")
        c = as_array(center, "center", (3,))
        mode, y0 = (1.0, 0.0) if isinstance(yaw, str) else (0.0, float(yaw))
        self.radius, self.period, self.center = float(radius), float(period), c
        self.data = np.array([*c, radius, 2 * math.pi / period, phase, mode, y0])


def _snap_system(durations: np.ndarray, deg: int = 7) -> np.ndarray:
    """The 8N×8N constraint matrix of the C⁶ septic spline in normalized segment time."""
    N, nc = durations.size, deg + 1
    A = np.zeros((nc * N, nc * N))
    row = 0
    jj = np.arange(nc)

    def drow(s, der):  # d^der/ds^der of s^j at s, for j = 0..deg
        fac = np.ones(nc)
        for q in range(der):
            fac *= jj - q
        with np.errstate(invalid="ignore"):
            pw = np.where(jj >= der, float(s) ** np.maximum(jj - der, 0), 0.0)
        return fac * pw

    for k in range(N):
        A[row, k * nc : (k + 1) * nc] = drow(0, 0)
        A[row + 1, k * nc : (k + 1) * nc] = drow(1, 0)
        row += 2
    for der in (1, 2, 3):
        A[row, 0:nc] = drow(0, der) / durations[0] ** der
        A[row + 1, (N - 1) * nc :] = drow(1, der) / durations[-1] ** der
        row += 2
    for k in range(1, N):
        for der in range(1, 7):
            A[row, (k - 1) * nc : k * nc] = drow(1, der) / durations[k - 1] ** der
            A[row, k * nc : (k + 1) * nc] = -drow(0, der) / durations[k] ** der
            row += 1
    return A


class MinimumSnap(PiecewisePolynomial):
    """Minimum-snap trajectory through ``waypoints`` (m, 3) [m] reached at ``times`` (m,) [s].

    Per axis, min Σ_k ∫ (r⁽⁴⁾)² dt over piecewise degree-7 polynomials through the waypoints,
    at rest at both ends. The optimum is the septic spline with continuous derivatives up to
    the 6th (the Euler-Lagrange condition r⁽⁸⁾ = 0 plus natural interior conditions), so it
    is the solution of one 8N×8N linear system — no QP solver needed.

    >>> ms = MinimumSnap([[0, 0, 0], [1, 2, 0], [3, 0, 1]], [0, 2, 4])
    >>> ms(2.0).position.round(9).tolist(), ms(4.0).velocity.round(9).tolist()
    ([1.0, 2.0, 0.0], [0.0, 0.0, 0.0])
    """

    def __init__(self, waypoints: ArrayLike, times: ArrayLike, yaw: float = 0.0) -> None:
        W = as_array(waypoints, "waypoints", (3,))
        T = as_array(times, "times")
        if W.ndim != 2 or W.shape[0] < 2 or T.shape != (W.shape[0],):
            raise InputError("need at least two waypoints (m, 3) and m matching times")
        dur = np.diff(T)
        if np.any(dur <= 0):
            raise InputError("times must be strictly increasing")
        N, nc = dur.size, 8
        A = _snap_system(dur)
        rhs = np.zeros((nc * N, 3))
        for k in range(N):
            rhs[2 * k], rhs[2 * k + 1] = W[k], W[k + 1]
        c = np.linalg.solve(A, rhs).reshape(N, nc, 3)  # normalized time s = τ / T_k
        scale = dur[:, None] ** -np.arange(nc)[None, :]  # c_j s^j = (c_j / T^j) τ^j
        co = np.zeros((N, 4, nc))
        co[:, :3, :] = np.transpose(c * scale[:, :, None], (0, 2, 1))
        co[:, 3, 0] = yaw
        self.waypoints, self.times = W, T
        super().__init__(T, co)

    def snap_cost(self) -> float:
        """Σ_k ∫ ‖r⁽⁴⁾‖² dt (exact, from the coefficients)."""
        return float(sum(_snap_cost(self.coeffs[k, :3], self.breaks[k + 1] - self.breaks[k])
                         for k in range(self.coeffs.shape[0])))


def _snap_cost(c: np.ndarray, T: float) -> float:
    """∫_0^T (p⁽⁴⁾)² dτ summed over the rows of c (power basis in τ)."""
    nc = c.shape[-1]
    d = np.zeros_like(c)
    for j in range(4, nc):
        d[..., j - 4] = c[..., j] * j * (j - 1) * (j - 2) * (j - 3)
    sq = np.zeros((*c.shape[:-1], 2 * nc))
    for i in range(nc):
        for j in range(nc):
            sq[..., i + j] += d[..., i] * d[..., j]
    pw = np.arange(2 * nc)
    return float(np.sum(sq * T ** (pw + 1) / (pw + 1)))
