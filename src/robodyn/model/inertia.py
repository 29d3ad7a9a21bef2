"""Rigid-body inertia: mass, centre of mass and the inertia tensor about it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robodyn._checks import as_array
from robodyn._typing import ArrayLike, FloatArray
from robodyn.errors import InputError, ModelError

__all__ = ["MAX_VALUE", "Inertia"]

MAX_VALUE = 1e30
"""Largest mass [kg], CoM coordinate [m] or inertia entry [kg m²] accepted: beyond it the
sums and products of the dynamics could overflow."""


def _eigvalsh(I: np.ndarray) -> np.ndarray:
    """Ascending eigenvalues of a symmetric 3x3 matrix, scaled so that LAPACK never sees
    entries near overflow."""
    s = float(np.abs(I).max())
    if s == 0.0:
        return np.zeros(3)
    try:
        return np.linalg.eigvalsh(I / s) * s
    except np.linalg.LinAlgError as exc:  # pragma: no cover - finite symmetric input
        raise ModelError(f"the inertia tensor's eigenvalues cannot be computed: {exc}") from None


@dataclass(frozen=True, eq=False)
class Inertia:
    """Mass ``m`` [kg], CoM ``com`` = B_r_BS [m] and ``B_Θ_S`` about the CoM [kg m²].

    All in the body frame B.

    >>> Inertia.cuboid(2.0, (0.2, 0.1, 0.1)).inertia.diagonal()
    array([0.00333333, 0.00833333, 0.00833333])
    """

    mass: float
    com: np.ndarray
    inertia: np.ndarray

    def __post_init__(self):
        try:
            m = float(self.mass)
        except (TypeError, ValueError):
            raise ModelError(f"mass must be a real number, got {self.mass!r}") from None
        if not np.isfinite(m) or m < 0.0 or m > MAX_VALUE:
            raise ModelError(f"mass must be finite, non-negative and at most {MAX_VALUE:g}, "
                             f"got {self.mass!r}")
        try:
            com = as_array(self.com, "com", (3,)).reshape(3).copy()
            I = as_array(self.inertia, "inertia", (3, 3)).reshape(3, 3).copy()
        except InputError as exc:
            raise ModelError(str(exc)) from None
        big = max(float(np.abs(com).max()), float(np.abs(I).max()))
        if big > MAX_VALUE:
            raise ModelError(f"com and inertia entries must be at most {MAX_VALUE:g} in "
                             f"magnitude, got {big:g}")
        scale = max(1.0, float(np.abs(I).max()))
        if np.abs(I - I.T).max() > 1e-9 * scale:
            raise ModelError(f"inertia tensor must be symmetric, got {I.tolist()}")
        I = 0.5 * I + 0.5 * I.T
        if _eigvalsh(I)[0] < -1e-9 * scale:
            raise ModelError(f"inertia tensor must be positive semi-definite, got {I.tolist()}")
        com.flags.writeable = False
        I.flags.writeable = False
        object.__setattr__(self, "mass", m)
        object.__setattr__(self, "com", com)
        object.__setattr__(self, "inertia", I)

    @classmethod
    def zero(cls) -> Inertia:
        return cls(0.0, np.zeros(3), np.zeros((3, 3)))

    @classmethod
    def from_diag(cls, mass: float, com: ArrayLike = (0.0, 0.0, 0.0),
                  diag: ArrayLike = (0.0, 0.0, 0.0)) -> Inertia:
        return cls(mass, np.asarray(com, float), np.diag(np.asarray(diag, float)))

    @classmethod
    def cuboid(cls, mass: float, size: ArrayLike, com: ArrayLike = (0.0, 0.0, 0.0)) -> Inertia:
        """Solid box of edge lengths ``size`` = (a, b, c): Θ = m/12 diag(b²+c², a²+c², a²+b²)."""
        a, b, c = (float(s) for s in size)
        return cls.from_diag(mass, com, (mass / 12 * (b * b + c * c), mass / 12 * (a * a + c * c),
                                         mass / 12 * (a * a + b * b)))

    @classmethod
    def cylinder(cls, mass: float, radius: float, length: float, axis: str = "z",
                 com: ArrayLike = (0.0, 0.0, 0.0)) -> Inertia:
        """Solid cylinder: m r²/2 about its axis, m (3r² + l²)/12 across it."""
        if axis not in ("x", "y", "z"):
            raise InputError(f"axis must be one of 'x', 'y', 'z', got {axis!r}")
        d = [mass * (3 * radius**2 + length**2) / 12] * 3
        d["xyz".index(axis)] = mass * radius**2 / 2
        return cls.from_diag(mass, com, d)

    @classmethod
    def sphere(cls, mass: float, radius: float, com: ArrayLike = (0.0, 0.0, 0.0)) -> Inertia:
        """Solid sphere: Θ = 2/5 m r² I."""
        return cls.from_diag(mass, com, [0.4 * mass * radius**2] * 3)

    def about_origin(self) -> FloatArray:
        """Θ about the body origin (Steiner): Θ_S + m ([r]ₓᵀ [r]ₓ)."""
        r = self.com
        return self.inertia + self.mass * (np.dot(r, r) * np.eye(3) - np.outer(r, r))

    def transformed(self, C: np.ndarray, r: np.ndarray) -> Inertia:
        """The same inertia expressed in a frame A with A_r_AB = r and C_AB = C."""
        return Inertia(self.mass, C @ self.com + r, C @ self.inertia @ C.T)

    def __add__(self, other: Inertia) -> Inertia:
        """Inertia of two rigidly joined bodies (same frame)."""
        m = self.mass + other.mass
        if m == 0.0:
            return Inertia.zero()
        c = (self.mass * self.com + other.mass * other.com) / m
        I = np.zeros((3, 3))
        for part in (self, other):
            d = part.com - c
            I += part.inertia + part.mass * (np.dot(d, d) * np.eye(3) - np.outer(d, d))
        return Inertia(m, c, I)

    def is_physical(self, tol: float = 1e-12) -> bool:
        """True when the principal moments satisfy the triangle inequality
        (within ``tol``, or 1e-9 of the largest moment if that is larger)."""
        e = _eigvalsh(self.inertia)
        tol = max(tol, 1e-9 * float(e[2]))
        return bool(e.min() >= -tol and e[0] + e[1] >= e[2] - tol)

    def principal_moments(self) -> FloatArray:
        """The principal moments of inertia about the CoM, ascending (3,)."""
        return _eigvalsh(self.inertia)

    def __repr__(self) -> str:
        return (f"Inertia(mass={self.mass:.6g}, com={np.round(self.com, 6).tolist()}, "
                f"diag={np.round(np.diag(self.inertia), 6).tolist()})")
