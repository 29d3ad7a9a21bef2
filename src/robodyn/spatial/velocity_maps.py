"""Angular-velocity maps E_R (ω = E_R(χ_R) χ̇_R), their inverses, and analytic ↔ geometric
Jacobians (J_0 = E(χ) J_A with E = blockdiag(E_P, E_R)).

Rotation parameterizations: every Euler sequence (:data:`EULER_SEQUENCES`, χ = the 3
angles), ``"quat"`` (χ = ξ, 4 entries), ``"rotvec"`` (χ = φ) and ``"angle_axis"``
(χ = (θ, n), 4 entries, n a unit vector). ``frame="world"`` gives the angular velocity
in the world (fixed) frame, I_ω = E_R χ̇, with [I_ω]x = Ċ C^T; ``frame="body"`` gives
B_ω = C^T I_ω, with [B_ω]x = C^T Ċ.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from robodyn._checks import as_array
from robodyn._typing import FloatArray
from robodyn.errors import ShapeError
from robodyn.spatial._common import (
    _I3_FLAT,
    ROT_TOL,
    SKEW_MAP,
    choice,
    frame_arg,
    inv3,
    quat_arg,
    raise_singular,
    rotmat_arg,
)
from robodyn.spatial.euler import EULER_SEQUENCES, rate_map
from robodyn.spatial.position import position_velocity_map, position_velocity_map_inverse
from robodyn.spatial.rotvec import so3_jacobian

__all__ = [
    "ROTATION_PARAMETERIZATIONS",
    "analytic_to_geometric",
    "angular_velocity_from_rotmat_rate",
    "angular_velocity_map",
    "angular_velocity_map_inverse",
    "geometric_to_analytic",
]

ROTATION_PARAMETERIZATIONS: tuple[str, ...] = (*EULER_SEQUENCES, "quat", "rotvec", "angle_axis")
_SIZE = {**dict.fromkeys(EULER_SEQUENCES, 3), "quat": 4, "rotvec": 3, "angle_axis": 4}
SINGULAR_TOL = 1e-9

# H(ξ) = [-ξ̌, [ξ̌]x + ξ0 I] (world) and H̄(ξ) = [-ξ̌, ξ0 I - [ξ̌]x] (body), linear in ξ
_H = np.zeros((2, 4, 3, 4))
for _k in range(3):
    _H[:, _k + 1, _k, 0] = -1.0
    _H[:, 0, _k, _k + 1] = 1.0
    _S = SKEW_MAP[_k].reshape(3, 3)
    _H[0, _k + 1, :, 1:] += _S
    _H[1, _k + 1, :, 1:] -= _S
_H_FLAT = _H.reshape(2, 4, 12)


def _param(parameterization: str) -> str:
    return choice(parameterization, "rotation parameterization", ROTATION_PARAMETERIZATIONS)


def _chi(chi, p: str, name: str = "chi") -> np.ndarray:
    return as_array(chi, name, (_SIZE[p],))


def _angle_axis(chi: np.ndarray, body: bool, inverse: bool, tol: float) -> np.ndarray:
    th, n = chi[..., 0], chi[..., 1:]
    batch = th.shape
    K = n @ SKEW_MAP  # [n]x, flat
    if not inverse:  # [n, sin θ I ± (1 - cos θ)[n]x]
        sign = -1.0 if body else 1.0
        B = np.multiply.outer(np.sin(th), _I3_FLAT) + (sign * (1.0 - np.cos(th)))[..., None] * K
        return np.concatenate((n[..., None], B.reshape((*batch, 3, 3))), axis=-1)
    # [n^T; ½ cot(θ/2)(I - n n^T) ∓ ½[n]x]
    s = np.sin(0.5 * th)
    raise_singular(np.abs(s) < tol, "E_R of angle-axis is singular at θ = 0 (mod 2π)")
    k = 0.5 * np.cos(0.5 * th) / s
    P = _I3_FLAT - (n[..., :, None] * n[..., None, :]).reshape((*batch, 9))
    B = k[..., None] * P + (0.5 if body else -0.5) * K
    return np.concatenate((n[..., None, :], B.reshape((*batch, 3, 3))), axis=-2)


def _map(chi: np.ndarray, p: str, body: bool, inverse: bool, tol: float) -> np.ndarray:
    batch = chi.shape[:-1]
    if p == "quat":
        chi, n2 = quat_arg(chi, "chi")
        H = (chi @ _H_FLAT[int(body)]).reshape((*batch, 3, 4))
        if inverse:  # E⁻¹ = ½ H^T (exact right inverse: H H^T = |ξ|² I)
            return 0.5 * np.swapaxes(H, -1, -2)
        return H * (2.0 / n2)[..., None, None]  # 2H(ξ)/|ξ|², = 2H(ξ) for unit ξ
    if p == "rotvec":
        return so3_jacobian(chi, body=body, inverse=inverse)
    if p == "angle_axis":
        return _angle_axis(chi, body, inverse, tol)
    E = rate_map(chi, p, body)
    if not inverse:
        return E
    Ei, det = inv3(E)
    raise_singular(
        np.abs(det) < tol,
        f"Euler angles {p!r} are at gimbal lock (E_R singular, |det E_R| < {tol:g})",
    )
    return Ei


def angular_velocity_map(chi: ArrayLike, parameterization: str, frame: str = "world") -> FloatArray:
    """E_R(χ_R) with ω = E_R χ̇_R (world frame, or body frame with ``frame="body"``).

    - Euler (e.g. ``"zyx"``, C = C_z(a0) C_y(a1) C_x(a2)): world columns e_z,
      C_z(a0) e_y, C_z(a0) C_y(a1) e_x; 3 x 3.
    - ``"quat"``: E_R = 2 H(ξ), H = [-ξ̌, [ξ̌]x + ξ0 I]; body: 2 [-ξ̌, ξ0 I - [ξ̌]x];
      3 x 4 (a non-unit ξ gives 2H(ξ)/|ξ|², the map of C(ξ/|ξ|)).
    - ``"rotvec"``: E_R = I + (1 - cos θ)/θ² [φ]x + (θ - sin θ)/θ³ [φ]x²; body: φ -> -φ.
    - ``"angle_axis"``: χ = (θ, n), E_R = [n, sin θ I + (1 - cos θ)[n]x] (body: minus),
      3 x 4, valid for rates that keep |n| = 1 (n^T ṅ = 0).

    >>> angular_velocity_map([1.0, 0.0, 0.0, 0.0], "quat")
    array([[-0.,  2.,  0.,  0.],
           [-0.,  0.,  2.,  0.],
           [-0.,  0.,  0.,  2.]])
    """
    p = _param(parameterization)
    return _map(_chi(chi, p), p, frame_arg(frame), False, SINGULAR_TOL)


def angular_velocity_map_inverse(
    chi: ArrayLike, parameterization: str, frame: str = "world", *, tol: float = SINGULAR_TOL
) -> FloatArray:
    """E_R⁻¹(χ_R) with χ̇_R = E_R⁻¹ ω, so E_R E_R⁻¹ = I.

    ``"quat"``: ½ H(ξ)^T (4 x 3, gives the ξ̇ tangent to |ξ| = const); Euler angles: the
    3 x 3 inverse, SingularityError at gimbal lock (|det E_R| < ``tol``); ``"rotvec"``:
    I - ½[φ]x + (1 - ½θ cot ½θ)/θ² [φ]x² (singular only at θ = 2π); ``"angle_axis"``:
    [n^T; ½ cot ½θ (I - n n^T) - ½[n]x] (4 x 3, singular at θ = 0).

    >>> chi = [0.1, 0.2, 0.3]
    >>> (angular_velocity_map_inverse(chi, "zyx") @ angular_velocity_map(chi, "zyx")).round(12) + 0
    array([[1., 0., 0.],
           [0., 1., 0.],
           [0., 0., 1.]])
    """
    p = _param(parameterization)
    return _map(_chi(chi, p), p, frame_arg(frame), True, tol)


def angular_velocity_from_rotmat_rate(
    C: ArrayLike,
    Cdot: ArrayLike,
    frame: str = "world",
    *,
    check: bool = True,
    tol: float = ROT_TOL,
) -> FloatArray:
    """ω from a rotation matrix and its rate: [I_ω]x = Ċ C^T (world), [B_ω]x = C^T Ċ (body).

    The skew-symmetric part is taken, so a slightly inexact Ċ gives the nearest ω.

    >>> C, Cdot = np.eye(3), np.array([[0.0, -2.0, 0.0], [2.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    >>> angular_velocity_from_rotmat_rate(C, Cdot)
    array([0., 0., 2.])
    """
    body = frame_arg(frame)
    C = rotmat_arg(C, "C", check, tol)
    Cd = as_array(Cdot, "Cdot", (3, 3))
    S = np.swapaxes(C, -1, -2) @ Cd if body else Cd @ np.swapaxes(C, -1, -2)
    return 0.5 * (S.reshape((*S.shape[:-2], 9)) @ SKEW_MAP.T)


def _split(J, chi, parameterization: str, position: str, name: str, rows_analytic: bool):
    p = _param(parameterization)
    m = 3 + _SIZE[p]
    chi = as_array(chi, "chi", (m,))
    J = as_array(J, name, (m if rows_analytic else 6, None))
    return J, chi, p


def analytic_to_geometric(
    J_A: ArrayLike, chi: ArrayLike, parameterization: str, position: str = "cartesian"
) -> FloatArray:
    """Geometric Jacobian J_0 = E(χ) J_A with E = blockdiag(E_P(χ_P), E_R(χ_R)).

    ``J_A`` (..., 3 + n_R, n) maps q̇ to χ̇ = (χ̇_P, χ̇_R) (n_R = 3 or 4); ``chi`` (..., 3 + n_R)
    = (χ_P, χ_R); returns (..., 6, n) = [J_P; J_R], world frame.

    >>> J = analytic_to_geometric(np.eye(6), [0, 0, 0, 0.0, 0.0, 0.0], "zyx")
    >>> J[3:, 3:]
    array([[0., 0., 1.],
           [0., 1., 0.],
           [1., 0., 0.]])
    """
    J, chi, p = _split(J_A, chi, parameterization, position, "J_A", True)
    EP = position_velocity_map(chi[..., :3], position)
    ER = _map(chi[..., 3:], p, False, False, SINGULAR_TOL)
    return np.concatenate((EP @ J[..., :3, :], ER @ J[..., 3:, :]), axis=-2)


def geometric_to_analytic(
    J_0: ArrayLike,
    chi: ArrayLike,
    parameterization: str,
    position: str = "cartesian",
    *,
    tol: float = SINGULAR_TOL,
) -> FloatArray:
    """Analytic Jacobian J_A = E⁻¹(χ) J_0, E⁻¹ = blockdiag(E_P⁻¹, E_R⁻¹); the inverse of
    :func:`analytic_to_geometric`. ``J_0`` (..., 6, n) -> (..., 3 + n_R, n).

    Raises SingularityError where E is singular (gimbal lock, ρ = 0, ...).

    >>> J_A = geometric_to_analytic(np.eye(6), [0, 0, 0, 1.0, 0.0, 0.0, 0.0], "quat")
    >>> J_A.shape
    (7, 6)
    """
    J, chi, p = _split(J_0, chi, parameterization, position, "J_0", False)
    if J.shape[-2] != 6:
        raise ShapeError(f"J_0 must have shape (..., 6, n), got {J.shape}")
    EP = position_velocity_map_inverse(chi[..., :3], position, tol=tol)
    ER = _map(chi[..., 3:], p, False, True, tol)
    return np.concatenate((EP @ J[..., :3, :], ER @ J[..., 3:, :]), axis=-2)
