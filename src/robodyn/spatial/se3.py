"""Homogeneous transforms T = [[C, r], [0, 1]] in SE(3), twists, adjoint, exp and log.

Twists are ordered V = (v, ω), translational part first, like the course's
J = [J_P; J_R]. The twist matrix is [V] = [[[ω]x, v], [0, 0]]; for a moving frame
T_IB(t), the body twist T⁻¹Ṫ = [(B_v_B, B_ω_IB)] holds the velocity of B's origin and the
angular velocity, both in B; the spatial twist Ṫ T⁻¹ = [(ṙ - ω x r, I_ω)] = Ad_T (body
twist). The course's geometric Jacobian gives (ṙ, I_ω) = blockdiag(C, C) (body twist).
Compose transforms with ``T1 @ T2`` (or :func:`transform_compose`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from robodyn._checks import as_array
from robodyn._typing import FloatArray
from robodyn.errors import NotOnManifoldError, ShapeError
from robodyn.spatial._common import ROT_TOL, SKEW_MAP, finite_result, rotmat_arg, same_batch
from robodyn.spatial.quaternion import _exp, _from_rotmat, _log, _to_rotmat
from robodyn.spatial.rotvec import so3_jacobian

__all__ = [
    "adjoint",
    "homogeneous",
    "matrix_to_twist",
    "se3_exp",
    "se3_log",
    "transform_compose",
    "transform_inverse",
    "transform_point",
    "twist_to_matrix",
]


_LAST_ROW = np.array([0.0, 0.0, 0.0, 1.0])


def _build(C: np.ndarray, r: np.ndarray) -> np.ndarray:
    try:
        batch = np.broadcast_shapes(C.shape[:-2], r.shape[:-1])
    except ValueError:
        raise ShapeError(f"the batch dimensions of C {C.shape} and r {r.shape} do not "
                         "broadcast") from None
    T = np.zeros((*batch, 4, 4))
    T[..., :3, :3] = C
    T[..., :3, 3] = r
    T[..., 3, 3] = 1.0
    return T


def homogeneous(C: ArrayLike, r: ArrayLike) -> FloatArray:
    """T_AB = [[C_AB, A_r_AB], [0, 1]], so that (A_r_AP, 1) = T_AB (B_r_BP, 1).

    ``C`` (..., 3, 3) (not checked for orthonormality), ``r`` (..., 3); batch dims broadcast.

    >>> homogeneous(np.eye(3), [1.0, 2.0, 3.0])
    array([[1., 0., 0., 1.],
           [0., 1., 0., 2.],
           [0., 0., 1., 3.],
           [0., 0., 0., 1.]])
    """
    return _build(as_array(C, "C", (3, 3)), as_array(r, "r", (3,)))


def transform_compose(T1: ArrayLike, T2: ArrayLike) -> FloatArray:
    """T_AC = T_AB T_BC (the same as ``T1 @ T2``), batch dims broadcast.

    >>> T = homogeneous(np.eye(3), [1.0, 0.0, 0.0])
    >>> transform_compose(T, T)[:3, 3]
    array([2., 0., 0.])
    """
    T1, T2 = as_array(T1, "T1", (4, 4)), as_array(T2, "T2", (4, 4))
    same_batch((T1, "T1", 2), (T2, "T2", 2))
    return finite_result(lambda: T1 @ T2, "transform_compose")


def transform_inverse(T: ArrayLike, *, check: bool = True, tol: float = ROT_TOL) -> FloatArray:
    """T_BA = T_AB⁻¹ = [[C^T, -C^T r], [0, 1]].

    ``check``: NotOnManifoldError if the rotation block is not in SO(3) within ``tol`` or
    the last row is not (0, 0, 0, 1) (the formula holds for rigid transforms only).

    >>> from robodyn.spatial import rotz
    >>> T = homogeneous(rotz(np.pi / 2), [1.0, 0.0, 0.0])
    >>> bool(np.allclose(transform_inverse(T) @ T, np.eye(4)))
    True
    """
    T = as_array(T, "T", (4, 4))
    if check:
        rotmat_arg(T[..., :3, :3], "T[..., :3, :3]", True, tol)
        if not (T[..., 3, :] == _LAST_ROW).all():
            raise NotOnManifoldError("T is not a homogeneous transform: its last row must be "
                                     "(0, 0, 0, 1)")
    Ct = np.swapaxes(T[..., :3, :3], -1, -2)
    return _build(Ct, -(Ct @ T[..., :3, 3:4])[..., 0])


def transform_point(T: ArrayLike, p: ArrayLike) -> FloatArray:
    """A_r_AP = C_AB B_r_BP + A_r_AB for points p (..., 3); batch dims broadcast.

    >>> from robodyn.spatial import rotz
    >>> T = homogeneous(rotz(np.pi / 2), [1.0, 0.0, 0.0])
    >>> transform_point(T, [1.0, 0.0, 0.0]).round(12)
    array([1., 1., 0.])
    """
    T = as_array(T, "T", (4, 4))
    p = as_array(p, "p", (3,))
    same_batch((T, "T", 2), (p, "p", 1))
    return finite_result(lambda: (T[..., :3, :3] @ p[..., None])[..., 0] + T[..., :3, 3],
                         "transform_point")


def adjoint(T: ArrayLike) -> FloatArray:
    """Adjoint Ad_T = [[C, [r]x C], [0, C]] (6 x 6) for twists ordered (v, ω).

    Maps a twist in B to the same motion in A: V_A = Ad_{T_AB} V_B, and
    [Ad_T V] = T [V] T⁻¹.

    >>> adjoint(np.eye(4)).shape
    (6, 6)
    """
    T = as_array(T, "T", (4, 4))
    C, r = T[..., :3, :3], T[..., :3, 3]
    batch = T.shape[:-2]
    out = np.zeros((*batch, 6, 6))
    out[..., :3, :3] = C
    out[..., 3:, 3:] = C
    out[..., :3, 3:] = (r @ SKEW_MAP).reshape((*batch, 3, 3)) @ C
    return out


def twist_to_matrix(V: ArrayLike) -> FloatArray:
    """[V] = [[[ω]x, v], [0, 0]] in se(3) for V = (v, ω). (..., 6) -> (..., 4, 4).

    >>> twist_to_matrix([1.0, 2.0, 3.0, 0.0, 0.0, 1.0])
    array([[ 0., -1.,  0.,  1.],
           [ 1.,  0.,  0.,  2.],
           [ 0.,  0.,  0.,  3.],
           [ 0.,  0.,  0.,  0.]])
    """
    V = as_array(V, "V", (6,))
    batch = V.shape[:-1]
    out = np.zeros((*batch, 4, 4))
    out[..., :3, :3] = (V[..., 3:] @ SKEW_MAP).reshape((*batch, 3, 3))
    out[..., :3, 3] = V[..., :3]
    return out


def matrix_to_twist(X: ArrayLike) -> FloatArray:
    """V = (v, ω) of a twist matrix [V] (the skew part of its rotation block is used).

    >>> matrix_to_twist(twist_to_matrix([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]))
    array([1., 2., 3., 4., 5., 6.])
    """
    X = as_array(X, "X", (4, 4))
    S = X[..., :3, :3].reshape((*X.shape[:-2], 9))
    return np.concatenate((X[..., :3, 3], 0.5 * (S @ SKEW_MAP.T)), axis=-1)


def se3_exp(V: ArrayLike) -> FloatArray:
    """T = exp([V]) = [[exp([ω]x), J_l(ω) v], [0, 1]] for V = (v, ω).

    J_l(ω) = I + (1 - cos θ)/θ² [ω]x + (θ - sin θ)/θ³ [ω]x², θ = |ω|. (..., 6) -> (..., 4, 4).

    >>> se3_exp([1.0, 0.0, 0.0, 0.0, 0.0, 0.0])[:3, 3]
    array([1., 0., 0.])
    """
    V = as_array(V, "V", (6,))
    w = V[..., 3:]
    r = (so3_jacobian(w) @ V[..., :3, None])[..., 0]
    return _build(_to_rotmat(_exp(w)), r)


def se3_log(T: ArrayLike, *, check: bool = True, tol: float = ROT_TOL) -> FloatArray:
    """Twist V = (v, ω) with exp([V]) = T, |ω| in [0, π]: ω = log(C), v = J_l(ω)⁻¹ r.

    ``check``: NotOnManifoldError if the rotation block is not in SO(3). (..., 4, 4) -> (..., 6).

    >>> V = [0.1, 0.2, 0.3, 0.4, -0.5, 0.6]
    >>> se3_log(se3_exp(V)).round(12)
    array([ 0.1,  0.2,  0.3,  0.4, -0.5,  0.6])
    """
    T = as_array(T, "T", (4, 4))
    w = _log(_from_rotmat(rotmat_arg(T[..., :3, :3], "T[..., :3, :3]", check, tol)))
    v = (so3_jacobian(w, inverse=True) @ T[..., :3, 3:4])[..., 0]
    return np.concatenate((v, w), axis=-1)
