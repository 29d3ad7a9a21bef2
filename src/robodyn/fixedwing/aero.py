"""Aerodynamic models: the course's coefficient build-up and a plug-in interface.

An **aerodynamic model** is any callable

    model(alpha, beta, p_hat, q_hat, r_hat, delta_a, delta_e, delta_r) -> (CD, CY, CL, Cl, Cm, Cn)

taking the angle of attack α and sideslip β [rad], the non-dimensional rates
p̂ = b p / (2 V_ref), q̂ = c q / (2 V_ref), r̂ = b r / (2 V_ref) and the surface
deflections [rad]. Drag D = q̄ S C_D and lift L = q̄ S C_L act along −x and −z
of the stability axes (body axes rotated by α about y), side force along y;
the moments are q̄ S (b C_l, c C_m, b C_n), in stability axes when the model's
``axes`` attribute is ``"stability"`` (then the rates are stability-axis rates
too) and in body axes otherwise. A model may also offer ``kernel_params()``
(the flat parameter vector of :class:`CoefficientModel`) so the compiled
simulator can run it.

:class:`CoefficientModel` is the general data-driven build-up: every
coefficient is a polynomial (or a table) in α plus linear terms in β, p̂, q̂,
r̂, δa, δe, δr, with a stall blend and an induced-drag polar as options.
:class:`BeardMcLainAero` is a separate plug-in: the nonlinear model of Beard &
McLain, *Small Unmanned Aircraft* (2012), ch. 4.

>>> m = CoefficientModel.from_dict({"CL": {"alpha": [0.2, 5.0]}, "Cm": {"alpha": [0.0, -1.0]}})
>>> [round(float(c), 3) for c in m(0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)]
[0.0, 0.0, 0.7, 0.0, -0.1, 0.0]
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

from robodyn._typing import ArrayLike
from robodyn.errors import InputError

__all__ = [
    "COEFFICIENTS",
    "VARIABLES",
    "AeroModel",
    "BeardMcLainAero",
    "CoefficientModel",
    "DragPolar",
    "StallBlend",
    "stall_angle",
]

COEFFICIENTS = ("CD", "CY", "CL", "Cl", "Cm", "Cn")
VARIABLES = ("beta", "p_hat", "q_hat", "r_hat", "delta_a", "delta_e", "delta_r")
AXES = ("stability", "body")


@runtime_checkable
class AeroModel(Protocol):
    """Callable giving (CD, CY, CL, Cl, Cm, Cn) from α, β, p̂, q̂, r̂, δa, δe, δr."""

    def __call__(self, alpha, beta, p_hat, q_hat, r_hat, delta_a, delta_e, delta_r): ...


@dataclass(frozen=True)
class StallBlend:
    """Sigmoid blend of the linear lift with a flat plate past the stall (Beard & McLain 4.9).

    σ(α) = (1 + e^{−M(α−α0)} + e^{M(α+α0)}) / ((1 + e^{−M(α−α0)})(1 + e^{M(α+α0)})),
    C_L(α) = (1 − σ) C_L,poly(α) + σ · 2 sign(α) sin²α cos α.
    ``rate`` M [1/rad], ``alpha0`` α0 [rad].
    """

    rate: float = 50.0
    alpha0: float = 0.4712


@dataclass(frozen=True)
class DragPolar:
    """C_D(α) = C_D,p + C_L,poly(α)² / (π e AR): parasitic plus induced drag.

    ``parasitic`` C_D,p [-], ``oswald`` e [-], ``aspect_ratio`` AR = b²/S [-].
    """

    parasitic: float
    oswald: float
    aspect_ratio: float


def _sigma(alpha, M, a0):
    e1 = np.exp(-M * (alpha - a0))
    e2 = np.exp(M * (alpha + a0))
    return (1.0 + e1 + e2) / ((1.0 + e1) * (1.0 + e2))


@dataclass(frozen=True, eq=False)
class CoefficientModel:
    """C_i = P_i(α) + Σ_k C_i,k x_k with x = (β, p̂, q̂, r̂, δa, δe, δr), i ∈ (CD, CY, CL, Cl, Cm, Cn).

    ``alpha_poly`` (6, K): ascending polynomial coefficients in α [rad⁻ᵏ];
    ``derivatives`` (6, 7): ∂C_i/∂x_k [1/rad or -]; ``axes``: "stability" or
    "body" (moments and rates); ``stall`` and ``drag_polar`` replace the α-parts
    of C_L and C_D; ``alpha_table`` = (α grid [rad], values (6, n)) replaces the
    α-polynomials of the rows it gives (linear interpolation, held at the ends;
    rows of NaN keep the polynomial).
    """

    alpha_poly: np.ndarray
    derivatives: np.ndarray
    axes: str = "body"
    stall: StallBlend | None = None
    drag_polar: DragPolar | None = None
    alpha_table: tuple[np.ndarray, np.ndarray] | None = field(default=None)

    def __post_init__(self):
        poly = np.atleast_2d(np.asarray(self.alpha_poly, dtype=float))
        der = np.asarray(self.derivatives, dtype=float)
        if poly.shape[0] != 6 or der.shape != (6, 7):
            raise InputError(
                f"alpha_poly must have shape (6, K) and derivatives (6, 7), "
                f"got {poly.shape} and {der.shape}"
            )
        if self.axes not in AXES:
            raise InputError(f"axes must be one of {AXES}, got {self.axes!r}")
        object.__setattr__(self, "alpha_poly", poly)
        object.__setattr__(self, "derivatives", der)
        if self.alpha_table is not None:
            grid = np.asarray(self.alpha_table[0], dtype=float)
            vals = np.asarray(self.alpha_table[1], dtype=float)
            if grid.ndim != 1 or vals.shape != (6, grid.size) or np.any(np.diff(grid) <= 0):
                raise InputError("alpha_table must be (increasing grid (n,), values (6, n))")
            object.__setattr__(self, "alpha_table", (grid, vals))

    @classmethod
    def from_dict(cls, data: Mapping, **options: Any) -> CoefficientModel:
        """Build from ``{"CL": {"alpha": [c0, c1, ...], "q_hat": ..., ...}, ...}``.

        Keys are the names in ``COEFFICIENTS``; inside, ``alpha`` gives the
        ascending polynomial and the names in ``VARIABLES`` the derivatives.

        >>> m = CoefficientModel.from_dict({"Cm": {"alpha": [0.04, -3.0], "delta_e": 6.1}})
        >>> float(m.derivatives[4, 5])
        6.1
        """
        unknown = set(data) - set(COEFFICIENTS)
        if unknown:
            raise InputError(f"unknown coefficient {sorted(unknown)}; choose from {COEFFICIENTS}")
        K = max([len(d.get("alpha", [])) for d in data.values()] + [1])
        poly = np.zeros((6, K))
        der = np.zeros((6, 7))
        for i, name in enumerate(COEFFICIENTS):
            entry = dict(data.get(name, {}))
            a = list(entry.pop("alpha", []))
            poly[i, : len(a)] = a
            for key, val in entry.items():
                if key not in VARIABLES:
                    raise InputError(f"{name}: unknown variable {key!r}; choose from {VARIABLES}")
                der[i, VARIABLES.index(key)] = float(val)
        return cls(poly, der, **options)

    def to_dict(self) -> dict:
        """The inverse of :meth:`from_dict` (polynomials and derivatives only).

        >>> CoefficientModel.from_dict({"CL": {"alpha": [0.1]}}).to_dict()["CL"]
        {'alpha': [0.1]}
        """
        out = {}
        for i, name in enumerate(COEFFICIENTS):
            entry: dict = {}
            a = np.trim_zeros(self.alpha_poly[i], "b")
            if a.size:
                entry["alpha"] = [float(v) for v in a]
            for k, var in enumerate(VARIABLES):
                if self.derivatives[i, k] != 0.0:
                    entry[var] = float(self.derivatives[i, k])
            if entry:
                out[name] = entry
        return out

    def _poly(self, i, alpha):
        c = self.alpha_poly[i]
        acc = 0.0 * alpha + c[-1]
        for k in range(len(c) - 2, -1, -1):
            acc = acc * alpha + c[k]
        return acc

    def alpha_part(self, alpha: ArrayLike) -> list[Any]:
        """The six α-only parts P_i(α) (stall blend, drag polar and tables applied).

        >>> m = CoefficientModel.from_dict({"CL": {"alpha": [0.0, 2.0]}})
        >>> float(m.alpha_part(0.1)[2])
        0.2
        """
        parts = [self._poly(i, alpha) for i in range(6)]
        cl_lin = parts[2]
        if self.stall is not None:
            s = _sigma(alpha, self.stall.rate, self.stall.alpha0)
            plate = 2.0 * np.sign(np.real(alpha)) * np.sin(alpha) ** 2 * np.cos(alpha)
            parts[2] = (1.0 - s) * cl_lin + s * plate
        if self.drag_polar is not None:
            dp = self.drag_polar
            parts[0] = dp.parasitic + cl_lin**2 / (np.pi * dp.oswald * dp.aspect_ratio)
        if self.alpha_table is not None:
            grid, vals = self.alpha_table
            for i in range(6):
                if not np.isnan(vals[i]).any():
                    parts[i] = np.interp(np.real(alpha), grid, vals[i])
        return parts

    def __call__(self, alpha, beta, p_hat, q_hat, r_hat, delta_a, delta_e, delta_r):
        parts = self.alpha_part(alpha)
        x = (beta, p_hat, q_hat, r_hat, delta_a, delta_e, delta_r)
        D = self.derivatives
        return tuple(parts[i] + sum(D[i, k] * x[k] for k in range(7) if D[i, k]) for i in range(6))

    def kernel_params(self) -> np.ndarray:
        """Flat float64 parameters for the compiled kernel (layout in ``_kernels``).

        >>> CoefficientModel.from_dict({"CL": {"alpha": [0.1]}}).kernel_params()[:2]
        array([1., 0.])
        """
        K = self.alpha_poly.shape[1]
        head = np.zeros(10)
        head[0] = K
        head[1] = 1.0 if self.axes == "stability" else 0.0
        if self.stall is not None:
            head[2:5] = (1.0, self.stall.rate, self.stall.alpha0)
        if self.drag_polar is not None:
            dp = self.drag_polar
            head[5:8] = (1.0, dp.parasitic, 1.0 / (np.pi * dp.oswald * dp.aspect_ratio))
        parts = [head, self.alpha_poly.ravel(), self.derivatives.ravel()]
        if self.alpha_table is not None:
            grid, vals = self.alpha_table
            head[8] = grid.size
            parts += [grid, np.nan_to_num(vals, nan=np.nan).ravel()]
        return np.ascontiguousarray(np.concatenate(parts))


@dataclass(frozen=True)
class BeardMcLainAero:
    """The nonlinear aerodynamic model of Beard & McLain (2012), eqs. 4.6–4.19, as a plug-in.

    Longitudinal: C_L(α) = (1 − σ)(C_L0 + C_Lα α) + σ 2 sign α sin²α cos α,
    C_D(α) = C_Dp + (C_L0 + C_Lα α)²/(π e AR), plus q̂ and δe terms;
    C_m = C_m0 + C_mα α + C_mq q̂ + C_mδe δe. Lateral: linear in β, p̂, r̂, δa,
    δr, in body axes; the rates are normalized by the airspeed itself.
    Defaults are the book's Aerosonde (parameter names as in its supplement).
    """

    CL0: float = 0.28
    CLalpha: float = 3.45
    CLq: float = 0.0
    CLde: float = -0.36
    CDp: float = 0.0437
    CDq: float = 0.0
    CDde: float = 0.0
    Cm0: float = -0.02338
    Cmalpha: float = -0.38
    Cmq: float = -3.6
    Cmde: float = -0.5
    CY0: float = 0.0
    CYbeta: float = -0.98
    CYp: float = 0.0
    CYr: float = 0.0
    CYda: float = 0.0
    CYdr: float = -0.17
    Cl0: float = 0.0
    Clbeta: float = -0.12
    Clp: float = -0.26
    Clr: float = 0.14
    Clda: float = 0.08
    Cldr: float = 0.105
    Cn0: float = 0.0
    Cnbeta: float = 0.25
    Cnp: float = 0.022
    Cnr: float = -0.35
    Cnda: float = 0.06
    Cndr: float = -0.032
    M: float = 50.0
    alpha0: float = 0.4712
    oswald: float = 0.9
    aspect_ratio: float = 2.8956**2 / 0.55
    axes: str = "body"

    def __call__(self, alpha, beta, p_hat, q_hat, r_hat, delta_a, delta_e, delta_r):
        s = _sigma(alpha, self.M, self.alpha0)
        cl_lin = self.CL0 + self.CLalpha * alpha
        plate = 2.0 * np.sign(np.real(alpha)) * np.sin(alpha) ** 2 * np.cos(alpha)
        CL = (1.0 - s) * cl_lin + s * plate + self.CLq * q_hat + self.CLde * delta_e
        CD = (self.CDp + cl_lin**2 / (np.pi * self.oswald * self.aspect_ratio)
              + self.CDq * q_hat + self.CDde * delta_e)
        Cm = self.Cm0 + self.Cmalpha * alpha + self.Cmq * q_hat + self.Cmde * delta_e
        CY = (self.CY0 + self.CYbeta * beta + self.CYp * p_hat + self.CYr * r_hat
              + self.CYda * delta_a + self.CYdr * delta_r)
        Cl = (self.Cl0 + self.Clbeta * beta + self.Clp * p_hat + self.Clr * r_hat
              + self.Clda * delta_a + self.Cldr * delta_r)
        Cn = (self.Cn0 + self.Cnbeta * beta + self.Cnp * p_hat + self.Cnr * r_hat
              + self.Cnda * delta_a + self.Cndr * delta_r)
        return CD, CY, CL, Cl, Cm, Cn

    def as_coefficient_model(self) -> CoefficientModel:
        """The same model as a :class:`CoefficientModel` with stall blend and drag polar.

        >>> m = BeardMcLainAero()
        >>> a = m(0.1, 0.02, 0.01, 0.02, 0.03, 0.1, -0.1, 0.05)
        >>> b = m.as_coefficient_model()(0.1, 0.02, 0.01, 0.02, 0.03, 0.1, -0.1, 0.05)
        >>> bool(np.allclose(a, b))
        True
        """
        d = {
            "CD": {"alpha": [0.0], "q_hat": self.CDq, "delta_e": self.CDde},
            "CY": {"alpha": [self.CY0], "beta": self.CYbeta, "p_hat": self.CYp,
                   "r_hat": self.CYr, "delta_a": self.CYda, "delta_r": self.CYdr},
            "CL": {"alpha": [self.CL0, self.CLalpha], "q_hat": self.CLq, "delta_e": self.CLde},
            "Cl": {"alpha": [self.Cl0], "beta": self.Clbeta, "p_hat": self.Clp,
                   "r_hat": self.Clr, "delta_a": self.Clda, "delta_r": self.Cldr},
            "Cm": {"alpha": [self.Cm0, self.Cmalpha], "q_hat": self.Cmq, "delta_e": self.Cmde},
            "Cn": {"alpha": [self.Cn0], "beta": self.Cnbeta, "p_hat": self.Cnp,
                   "r_hat": self.Cnr, "delta_a": self.Cnda, "delta_r": self.Cndr},
        }
        return CoefficientModel.from_dict(
            d, axes=self.axes, stall=StallBlend(self.M, self.alpha0),
            drag_polar=DragPolar(self.CDp, self.oswald, self.aspect_ratio),
        )

    def kernel_params(self) -> np.ndarray:
        """Parameters of the equivalent :class:`CoefficientModel` for the compiled kernel.

        >>> BeardMcLainAero().kernel_params().dtype
        dtype('float64')
        """
        return self.as_coefficient_model().kernel_params()


def stall_angle(model: AeroModel, alpha_max: float = np.radians(45.0), n: int = 4001) -> float:
    """First local maximum of C_L(α) for α in (0, alpha_max] [rad] (controls and rates zero).

    Returns ``alpha_max`` when C_L keeps rising (no stall within the range).

    >>> m = CoefficientModel.from_dict({"CL": {"alpha": [0.0, 6.0, 0.0, -20.0]}})
    >>> round(stall_angle(m), 4)   # dC_L/dα = 6 - 60 α² = 0
    0.3162
    """
    a = np.linspace(0.0, alpha_max, n)
    cl = np.array([float(np.real(model(ai, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)[2])) for ai in a])
    drop = np.nonzero(np.diff(cl) < 0.0)[0]
    if drop.size == 0:
        return float(alpha_max)
    i = int(drop[0])
    # refine the maximum on the bracket [a[i-1], a[i+1]] by a parabola through three points
    if 0 < i < n - 1:
        y0, y1, y2 = cl[i - 1], cl[i], cl[i + 1]
        den = y0 - 2.0 * y1 + y2
        off = 0.5 * (y0 - y2) / den if den != 0.0 else 0.0
        return float(a[i] + off * (a[1] - a[0]))
    return float(a[i])
