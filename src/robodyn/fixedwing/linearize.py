"""Linearization at a trim: Jacobians, the longitudinal/lateral split, dimensional derivatives.

ẋ ≈ A δx + B δu with A = ∂f/∂x, B = ∂f/∂u at the trim, by central differences
(step h_j = ``step`` · max(1, |x_j|), error O(h²)) or by the complex step
(``method="complex"``: ∂f/∂x_j = Im f(x + i h e_j)/h, exact to rounding).
Longitudinal states (u, w, q, θ) with inputs (δt, δe), or (V, α, q, θ);
lateral states (v, p, r, φ) with inputs (δa, δr), or (β, p, r, φ). The split
drops the coupling terms, which vanish for straight, wings-level trims.

>>> from robodyn.fixedwing import techpod, trim
>>> lin = linearize(techpod(), trim(techpod(), 13.0))
>>> lin.longitudinal.states, lin.lateral.inputs
(('u', 'w', 'q', 'theta'), ('aileron', 'rudder'))
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from robodyn._typing import ArrayLike, FloatArray
from robodyn.errors import InputError
from robodyn.fixedwing.aircraft import INPUT_NAMES, STATE_NAMES

if TYPE_CHECKING:
    from robodyn.fixedwing.aircraft import Aircraft
    from robodyn.fixedwing.eom import Wind
    from robodyn.fixedwing.trim import TrimResult

__all__ = [
    "LinearModel",
    "Linearization",
    "dimensional_derivatives",
    "jacobians",
    "lateral_from_derivatives",
    "linearize",
    "longitudinal_from_derivatives",
]

_LON_X = (0, 2, 4, 7)
_LON_U = (0, 2)
_LAT_X = (1, 3, 5, 6)
_LAT_U = (1, 3)


@dataclass(frozen=True, eq=False)
class LinearModel:
    """δẋ = A δx + B δu with named states and inputs (SI units, angles in rad)."""

    A: np.ndarray
    B: np.ndarray
    states: tuple[str, ...]
    inputs: tuple[str, ...]

    @property
    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues of A [1/s], sorted by magnitude."""
        ev = np.linalg.eigvals(self.A)
        return ev[np.argsort(np.abs(ev), kind="stable")]


@dataclass(frozen=True, eq=False)
class Linearization:
    """Full 12-state model and its longitudinal and lateral parts at ``trim``."""

    full: LinearModel
    longitudinal: LinearModel
    lateral: LinearModel
    longitudinal_alpha: LinearModel
    lateral_beta: LinearModel
    trim: object = field(repr=False)
    method: str = "central"
    step: float = 1e-6


def _f_of(ac, wind):
    from robodyn.fixedwing.eom import dynamics

    return lambda x, u: dynamics(ac, x, u, wind)


def jacobians(ac: Aircraft, x0: ArrayLike, u0: ArrayLike, *, method: str = "central",
              step: float | None = None,
              wind: Wind | ArrayLike | None = None) -> tuple[FloatArray, FloatArray]:
    """(A (12, 12), B (12, 4)) of the Euler-angle dynamics at (x0, u0).

    >>> from robodyn.fixedwing import techpod, trim
    >>> r = trim(techpod(), 13.0)
    >>> A, B = jacobians(techpod(), r.state, r.inputs, method="complex")
    >>> A.shape, B.shape
    ((12, 12), (12, 4))
    """
    f = _f_of(ac, wind)
    x0 = np.asarray(x0, dtype=float)
    u0 = np.asarray(u0, dtype=float)
    z0 = np.concatenate([x0, u0])
    n = z0.size
    J = np.empty((12, n))
    if method == "complex":
        h = 1e-30 if step is None else step
        for j in range(n):
            z = z0.astype(complex)
            z[j] += 1j * h
            J[:, j] = np.imag(f(z[:12], z[12:])) / h
    elif method == "central":
        h0 = 1e-6 if step is None else step
        for j in range(n):
            h = h0 * max(1.0, abs(z0[j]))
            zp, zm = z0.copy(), z0.copy()
            zp[j] += h
            zm[j] -= h
            J[:, j] = (f(zp[:12], zp[12:]) - f(zm[:12], zm[12:])) / (2 * h)
    else:
        raise InputError(f"method must be 'central' or 'complex', got {method!r}")
    return J[:, :12], J[:, 12:]


def _sub(A, B, xs, us, names_x=None):
    return LinearModel(A[np.ix_(xs, xs)].copy(), B[np.ix_(xs, us)].copy(),
                       names_x or tuple(STATE_NAMES[i] for i in xs),
                       tuple(INPUT_NAMES[i] for i in us))


def linearize(aircraft: Aircraft, trim_result: TrimResult, *, method: str = "central",
              step: float | None = None,
              wind: Wind | ArrayLike | None = None) -> Linearization:
    """Linear models of ``aircraft`` about ``trim_result`` (see the module docstring).

    >>> from robodyn.fixedwing import techpod, trim
    >>> lin = linearize(techpod(), trim(techpod(), 13.0))
    >>> lin.longitudinal_alpha.states
    ('V', 'alpha', 'q', 'theta')
    """
    x0 = trim_result.state
    A, B = jacobians(aircraft, x0, trim_result.inputs, method=method, step=step, wind=wind)
    full = LinearModel(A, B, STATE_NAMES, INPUT_NAMES)
    lon = _sub(A, B, _LON_X, _LON_U)
    lat = _sub(A, B, _LAT_X, _LAT_U)
    # (V, α, β) coordinates: δ(V, α, β) = T δ(u, v, w) at the trim
    u, v, w = x0[0:3]
    V = float(np.sqrt(u * u + v * v + w * w))
    Tl = np.eye(4)
    Tl[0, 0], Tl[0, 1] = u / V, w / V
    Tl[1, 0], Tl[1, 1] = -w / (u * u + w * w), u / (u * u + w * w)
    lon_a = LinearModel(Tl @ lon.A @ np.linalg.inv(Tl), Tl @ lon.B,
                        ("V", "alpha", "q", "theta"), lon.inputs)
    Tb = np.eye(4)
    Tb[0, 0] = 1.0 / (V * np.sqrt(max(1.0 - (v / V) ** 2, 1e-300)))
    lat_b = LinearModel(Tb @ lat.A @ np.linalg.inv(Tb), Tb @ lat.B,
                        ("beta", "p", "r", "phi"), lat.inputs)
    return Linearization(full, lon, lat, lon_a, lat_b, trim_result,
                         method, (1e-30 if method == "complex" else 1e-6) if step is None else step)


def dimensional_derivatives(aircraft: Aircraft, trim_result: TrimResult, *,
                            step: float = 1e-6) -> dict[str, float]:
    """Dimensional stability and control derivatives at a trim (body axes, SI).

    Force derivatives are per unit mass (X_u = (1/m) ∂X/∂u [1/s], ...), moment
    derivatives per unit inertia (L_p = (1/Ixx) ∂L/∂p, M_q = (1/Iyy) ∂M/∂q,
    N_r = (1/Izz) ∂N/∂r, ...); controls per unit normalized input. Thrust is
    included in X. The quasi-steady models here have no α̇ terms (Z_ẇ = M_ẇ = 0).

    >>> from robodyn.fixedwing import techpod, trim
    >>> d = dimensional_derivatives(techpod(), trim(techpod(), 13.0))
    >>> d["M_q"] < 0 and d["L_p"] < 0 and d["N_v"] > 0
    True
    """
    from robodyn.fixedwing.eom import aero_forces
    from robodyn.fixedwing.trim import _rho

    x0 = trim_result.state
    rho = _rho(aircraft, -x0[11])
    z0 = np.concatenate([x0[0:6], trim_result.inputs])
    names = ("u", "v", "w", "p", "q", "r", "dt", "da", "de", "dr")
    scale = (aircraft.mass, aircraft.mass, aircraft.mass, aircraft.Ixx, aircraft.Iyy,
             aircraft.Izz)
    out = {}
    for j, nm in enumerate(names):
        h = step * max(1.0, abs(z0[j]))
        zp, zm = z0.copy(), z0.copy()
        zp[j] += h
        zm[j] -= h
        Fp, Mp, _ = aero_forces(aircraft, zp[0:3], zp[3:6], zp[6:10], rho)
        Fm, Mm, _ = aero_forces(aircraft, zm[0:3], zm[3:6], zm[6:10], rho)
        d = np.concatenate([Fp - Fm, Mp - Mm]) / (2 * h)
        for k, ax in enumerate("XYZLMN"):
            out[f"{ax}_{nm}"] = float(d[k] / scale[k])
    return out


def longitudinal_from_derivatives(d: dict, u0: float, theta0: float = 0.0, w0: float = 0.0,
                                  g: float = 9.81) -> np.ndarray:
    """A of (u, w, q, θ) assembled from dimensional derivatives (Etkin; Nelson ch. 4).

    (1 − Z_ẇ) ẇ = Z_u u + Z_w w + (Z_q + u0) q − g sin θ0 θ;
    u̇ = X_u u + X_w w + (X_q − w0) q − g cos θ0 θ;
    q̇ = M_u u + M_w w + M_q q + M_ẇ ẇ;  θ̇ = q. Missing keys count as 0.

    >>> A = longitudinal_from_derivatives({"M_q": -2.0}, 50.0)
    >>> float(A[2, 2]), float(A[1, 2])
    (-2.0, 50.0)
    """
    k = lambda n: float(d.get(n, 0.0))  # noqa: E731
    cz = 1.0 - k("Z_wdot")
    rw = np.array([k("Z_u"), k("Z_w"), k("Z_q") + u0, -g * np.sin(theta0)]) / cz
    ru = np.array([k("X_u"), k("X_w"), k("X_q") - w0, -g * np.cos(theta0)])
    rq = np.array([k("M_u"), k("M_w"), k("M_q"), 0.0]) + k("M_wdot") * rw
    return np.array([ru, rw, rq, [0.0, 0.0, 1.0, 0.0]])


def lateral_from_derivatives(d: dict, u0: float, theta0: float = 0.0, w0: float = 0.0,
                             g: float = 9.81, Ixx: float = 1.0, Izz: float = 1.0,
                             Ixz: float = 0.0) -> np.ndarray:
    """A of (v, p, r, φ) from dimensional derivatives (Etkin; Nelson ch. 5).

    v̇ = Y_v v + (Y_p + w0) p + (Y_r − u0) r + g cos θ0 φ; the rolling and yawing
    rows are (L, N) premultiplied by [[1, −Ixz/Ixx], [−Ixz/Izz, 1]]⁻¹ (primed
    derivatives); φ̇ = p + tan θ0 r.

    >>> A = lateral_from_derivatives({"L_p": -8.0}, 50.0)
    >>> float(A[1, 1]), float(A[0, 2])
    (-8.0, -50.0)
    """
    k = lambda n: float(d.get(n, 0.0))  # noqa: E731
    rv = np.array([k("Y_v"), k("Y_p") + w0, k("Y_r") - u0, g * np.cos(theta0)])
    L = np.array([k("L_v"), k("L_p"), k("L_r"), 0.0])
    N = np.array([k("N_v"), k("N_p"), k("N_r"), 0.0])
    C = np.linalg.inv(np.array([[1.0, -Ixz / Ixx], [-Ixz / Izz, 1.0]]))
    Lp, Np = C @ np.vstack([L, N])
    return np.array([rv, Lp, Np, [0.0, 1.0, np.tan(theta0), 0.0]])
