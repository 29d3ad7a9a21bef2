"""Position parameterizations χ_P and their velocity maps E_P (ṙ = E_P(χ_P) χ̇_P).

- ``"cartesian"``: χ = (x, y, z), r = χ.
- ``"cylindrical"``: χ = (ρ, θ, z), r = (ρ cos θ, ρ sin θ, z).
- ``"spherical"``: χ = (r, θ, φ) with θ the polar angle from +z and φ the azimuth
  from +x: r = (r sin θ cos φ, r sin θ sin φ, r cos θ).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from robodyn._checks import as_array
from robodyn._typing import FloatArray
from robodyn.spatial._common import choice, raise_singular

__all__ = [
    "POSITION_PARAMETERIZATIONS",
    "params_from_position",
    "position_from_params",
    "position_velocity_map",
    "position_velocity_map_inverse",
]

POSITION_PARAMETERIZATIONS = ("cartesian", "cylindrical", "spherical")
SINGULAR_TOL = 1e-9


def _param(p: str) -> str:
    return choice(p, "position parameterization", POSITION_PARAMETERIZATIONS)


def _mat(entries: list, batch: tuple[int, ...]) -> np.ndarray:
    return np.stack(np.broadcast_arrays(*entries), axis=-1).reshape((*batch, 3, 3))


def position_from_params(chi: ArrayLike, parameterization: str = "cartesian") -> FloatArray:
    """Position vector r(χ_P) of Cartesian, cylindrical or spherical parameters.

    (..., 3) -> (..., 3).

    >>> position_from_params([2.0, np.pi / 2, 1.0], "cylindrical").round(12) + 0.0
    array([0., 2., 1.])
    """
    p = _param(parameterization)
    chi = as_array(chi, "chi", (3,))
    if p == "cartesian":
        return chi.copy()
    a, b, c = chi[..., 0], chi[..., 1], chi[..., 2]
    if p == "cylindrical":
        return np.stack((a * np.cos(b), a * np.sin(b), c), axis=-1)
    st = np.sin(b)
    return np.stack((a * st * np.cos(c), a * st * np.sin(c), a * np.cos(b)), axis=-1)


def params_from_position(r: ArrayLike, parameterization: str = "cartesian") -> FloatArray:
    """Parameters χ_P of a position r; angles from atan2 in (-π, π], polar angle in [0, π].

    On the z axis the azimuth is undefined and 0 is returned (at the origin also θ = 0).

    >>> params_from_position([0.0, 0.0, 2.0], "spherical")
    array([2., 0., 0.])
    """
    p = _param(parameterization)
    r = as_array(r, "r", (3,))
    if p == "cartesian":
        return r.copy()
    x, y, z = r[..., 0], r[..., 1], r[..., 2]
    rho = np.hypot(x, y)
    az = np.arctan2(y, x)
    if p == "cylindrical":
        return np.stack((rho, az, z), axis=-1)
    return np.stack((np.hypot(rho, z), np.arctan2(rho, z), az), axis=-1)


def position_velocity_map(chi: ArrayLike, parameterization: str = "cartesian") -> FloatArray:
    """E_P(χ_P) = ∂r/∂χ_P with ṙ = E_P χ̇_P. (..., 3) -> (..., 3, 3).

    Cylindrical: [[cos θ, -ρ sin θ, 0], [sin θ, ρ cos θ, 0], [0, 0, 1]];
    spherical: [[sθ cφ, r cθ cφ, -r sθ sφ], [sθ sφ, r cθ sφ, r sθ cφ], [cθ, -r sθ, 0]].

    >>> position_velocity_map([2.0, 0.0, 1.0], "cylindrical") + 0.0
    array([[1., 0., 0.],
           [0., 2., 0.],
           [0., 0., 1.]])
    """
    p = _param(parameterization)
    chi = as_array(chi, "chi", (3,))
    batch = chi.shape[:-1]
    if p == "cartesian":
        return np.broadcast_to(np.eye(3), (*batch, 3, 3)).copy()
    a, b, c = chi[..., 0], chi[..., 1], chi[..., 2]
    cb, sb = np.cos(b), np.sin(b)
    if p == "cylindrical":
        return _mat([cb, -a * sb, 0.0, sb, a * cb, 0.0, 0.0, 0.0, 1.0], batch)
    cc, sc = np.cos(c), np.sin(c)
    return _mat(
        [sb * cc, a * cb * cc, -a * sb * sc, sb * sc, a * cb * sc, a * sb * cc, cb, -a * sb, 0.0],
        batch,
    )


def position_velocity_map_inverse(
    chi: ArrayLike, parameterization: str = "cartesian", *, tol: float = SINGULAR_TOL
) -> FloatArray:
    """E_P⁻¹(χ_P) with χ̇_P = E_P⁻¹ ṙ. (..., 3) -> (..., 3, 3).

    Raises SingularityError where it does not exist: ρ = 0 (cylindrical), r = 0 or
    sin θ = 0 (spherical, on the z axis), within ``tol``.

    >>> position_velocity_map_inverse([2.0, 0.0, 1.0], "cylindrical") + 0.0
    array([[1. , 0. , 0. ],
           [0. , 0.5, 0. ],
           [0. , 0. , 1. ]])
    """
    p = _param(parameterization)
    chi = as_array(chi, "chi", (3,))
    batch = chi.shape[:-1]
    if p == "cartesian":
        return np.broadcast_to(np.eye(3), (*batch, 3, 3)).copy()
    a, b, c = chi[..., 0], chi[..., 1], chi[..., 2]
    cb, sb = np.cos(b), np.sin(b)
    if p == "cylindrical":
        small = np.abs(a) < tol
        raise_singular(small, "E_P of cylindrical coordinates is singular at ρ = 0")
        ia = 1.0 / a
        return _mat([cb, sb, 0.0, -sb * ia, cb * ia, 0.0, 0.0, 0.0, 1.0], batch)
    small = (np.abs(a) < tol) | (np.abs(sb) < tol)
    raise_singular(
        small, "E_P of spherical coordinates is singular at r = 0 and on the z axis (sin θ = 0)"
    )
    cc, sc = np.cos(c), np.sin(c)
    ia, iab = 1.0 / a, 1.0 / (a * sb)
    return _mat(
        [sb * cc, sb * sc, cb, cb * cc * ia, cb * sc * ia, -sb * ia, -sc * iab, cc * iab, 0.0],
        batch,
    )
