"""Angle-axis (θ, n) and rotation vector φ = θ n; the rotation error of the course.

C(θ, n) = I + sin θ [n]x + (1 - cos θ) [n]x² (Rodrigues) = exp([φ]x). Conversions go
through the unit quaternion, which keeps them accurate at θ -> 0 and θ -> π.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from robodyn._checks import as_array
from robodyn._typing import FloatArray
from robodyn.errors import NotOnManifoldError
from robodyn.spatial._common import (
    _I3_FLAT,
    ROT_TOL,
    SKEW_MAP,
    check_angle,
    quat_arg,
    raise_singular,
    rotmat_arg,
    same_batch,
)
from robodyn.spatial.quaternion import _exp, _from_rotmat, _log, _to_rotmat

__all__ = [
    "angle_axis_to_rotmat",
    "quat_to_rotvec",
    "rotation_error",
    "rotmat_to_angle_axis",
    "rotmat_to_rotvec",
    "rotvec_to_quat",
    "rotvec_to_rotmat",
]

_SERIES = 0.05  # below this angle the Jacobian coefficients use their Taylor series


def rotvec_to_rotmat(phi: ArrayLike) -> FloatArray:
    """Rotation matrix of a rotation vector: C = exp([φ]x) = I + sin θ [n]x + (1 - cos θ)[n]x².

    θ = |φ|, n = φ/θ; stable at θ -> 0. (..., 3) -> (..., 3, 3).

    >>> from robodyn.spatial import rotz
    >>> bool(np.allclose(rotvec_to_rotmat([0.0, 0.0, 0.3]), rotz(0.3)))
    True
    """
    return _to_rotmat(_exp(as_array(phi, "phi", (3,))))


def rotmat_to_rotvec(C: ArrayLike, *, check: bool = True, tol: float = ROT_TOL) -> FloatArray:
    """Rotation vector φ = θ n of C, θ in [0, π] (the log map of SO(3)).

    Computed as 2 atan2(|ξ̌|, ξ0) ξ̌/|ξ̌| from the Shepperd quaternion, so it is accurate
    at θ -> 0 and near θ = π, where the axis comes from the symmetric part of C; at
    exactly θ = π, φ and -φ are the same rotation and either may be returned.
    ``check``: NotOnManifoldError if C is not in SO(3) within ``tol``. (..., 3, 3) -> (..., 3).

    >>> from robodyn.spatial import rotz
    >>> rotmat_to_rotvec(rotz(0.3)).round(12) + 0.0
    array([0. , 0. , 0.3])
    """
    return _log(_from_rotmat(rotmat_arg(C, "C", check, tol)))


def angle_axis_to_rotmat(angle: ArrayLike, axis: ArrayLike) -> FloatArray:
    """Rotation matrix of an angle θ about an axis n: C = I + sin θ [n]x + (1 - cos θ)[n]x².

    ``angle`` (...), ``axis`` (..., 3), normalized here (zero -> NotOnManifoldError);
    batch dimensions broadcast. -> (..., 3, 3).

    >>> from robodyn.spatial import rotz
    >>> bool(np.allclose(angle_axis_to_rotmat(0.3, [0.0, 0.0, 2.0]), rotz(0.3)))
    True
    """
    angle = as_array(angle, "angle")
    n = as_array(axis, "axis", (3,))
    same_batch((angle, "angle", 0), (n, "axis", 1))
    nn = np.sqrt(np.einsum("...i,...i->...", n, n))
    if not (nn > 1e-12).all():
        raise NotOnManifoldError("axis must be a nonzero vector")
    return _to_rotmat(_exp((angle / nn)[..., None] * n))


def rotmat_to_angle_axis(
    C: ArrayLike, *, check: bool = True, tol: float = ROT_TOL
) -> tuple[np.ndarray, np.ndarray]:
    """Angle θ in [0, π] and unit axis n of C, so that C = C(θ, n).

    At θ = 0 the axis is undefined and (1, 0, 0) is returned. (..., 3, 3) -> ((...), (..., 3)).

    >>> from robodyn.spatial import rotx
    >>> theta, n = rotmat_to_angle_axis(rotx(-0.5))
    >>> round(float(theta), 12), n.round(12) + 0.0
    (0.5, array([-1.,  0.,  0.]))
    """
    q = _from_rotmat(rotmat_arg(C, "C", check, tol))
    v = q[..., 1:]
    s = np.sqrt(np.einsum("...i,...i->...", v, v))
    zero = s == 0.0
    theta = 2.0 * np.arctan2(s, q[..., 0])
    n = np.where(zero[..., None], np.array([1.0, 0.0, 0.0]), v / np.where(zero, 1.0, s)[..., None])
    return theta, n


def rotvec_to_quat(phi: ArrayLike) -> FloatArray:
    """Unit quaternion of a rotation vector: ξ = (cos ½θ, sin ½θ n) (same as quat_exp).

    >>> rotvec_to_quat([np.pi, 0.0, 0.0]).round(12) + 0.0
    array([0., 1., 0., 0.])
    """
    return _exp(as_array(phi, "phi", (3,)))


def quat_to_rotvec(q: ArrayLike) -> FloatArray:
    """Rotation vector φ = θ n of a quaternion, θ in [0, π] (same as quat_log).

    >>> quat_to_rotvec([0.0, 0.0, 1.0, 0.0]).round(12)
    array([0.      , 3.141593, 0.      ])
    """
    q, _ = quat_arg(q, "q")
    return _log(q)


def rotation_error(
    C_desired: ArrayLike, C: ArrayLike, *, check: bool = True, tol: float = ROT_TOL
) -> FloatArray:
    """Rotation error Δφ: the rotation vector of C(Δφ) = C* C^T (world frame).

    As in the course, Δφ is not φ* - φ; with C = C_IE and C* = C_IE* it is the
    world-frame rotation that takes the current orientation to the desired one, used as
    ω* + k Δφ in trajectory control. (..., 3, 3) twice -> (..., 3).

    >>> from robodyn.spatial import rotz
    >>> rotation_error(rotz(0.5), rotz(0.2)).round(12) + 0.0
    array([0. , 0. , 0.3])
    """
    Cd = rotmat_arg(C_desired, "C_desired", check, tol)
    C = rotmat_arg(C, "C", check, tol)
    same_batch((Cd, "C_desired", 2), (C, "C", 2))
    return _log(_from_rotmat(Cd @ np.swapaxes(C, -1, -2)))


# --- SO(3) Jacobians of the exponential map (the rotation vector's E_R) -----------------


def _coefficients(phi: np.ndarray, inverse: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """θ² and the coefficients (a, b) of J_l = I + a Φ + b Φ², or (-½, c) of J_l⁻¹."""
    th2 = np.einsum("...i,...i->...", phi, phi)
    th = np.sqrt(th2)
    check_angle(th)
    small = th < _SERIES
    ths = np.where(small, 1.0, th)
    if not inverse:
        h = 0.5 * th
        sh = np.where(small, 1.0, np.sin(h) / np.where(small, 1.0, h))
        a = np.where(small, 0.5 - th2 / 24.0 + th2**2 / 720.0, 0.5 * sh * sh)
        b_series = 1.0 / 6.0 - th2 / 120.0 + th2**2 / 5040.0 - th2**3 / 362880.0
        b = np.where(small, b_series, (ths - np.sin(ths)) / ths**3)
        return th2, a, b
    h = 0.5 * ths
    s = np.sin(h)
    raise_singular(
        ~small & (np.abs(s) < 1e-9),
        "the rotation vector's E_R is singular at |φ| = 2πk, k >= 1",
    )
    s = np.where(np.abs(s) < 1e-9, 1.0, s)
    c_series = 1.0 / 12.0 + th2 / 720.0 + th2**2 / 30240.0 + th2**3 / 1209600.0
    c = np.where(small, c_series, (1.0 - h * np.cos(h) / s) / ths**2)
    return th2, np.full_like(th, -0.5), c


def so3_jacobian(phi: np.ndarray, *, body: bool = False, inverse: bool = False) -> FloatArray:
    """J_l(φ) = I + aΦ + bΦ² (world, ω = J_l φ̇), J_r(φ) = J_l(-φ) (body), or their inverses.

    a = (1 - cos θ)/θ², b = (θ - sin θ)/θ³; J_l⁻¹ = I - ½Φ + cΦ², c = (1 - ½θ cot ½θ)/θ².
    ``phi`` must already be validated, (..., 3) -> (..., 3, 3).
    """
    th2, a, b = _coefficients(phi, inverse)
    if body:
        a = -a
    batch = phi.shape[:-1]
    # Φ² = φ φ^T - θ² I
    J = np.multiply.outer(1.0 - b * th2, _I3_FLAT)
    J += a[..., None] * (phi @ SKEW_MAP)
    J += b[..., None] * (phi[..., :, None] * phi[..., None, :]).reshape((*batch, 9))
    return J.reshape((*batch, 3, 3))
