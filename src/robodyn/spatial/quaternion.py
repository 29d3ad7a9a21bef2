"""Unit quaternions, Hamilton convention, scalar first: ξ = (ξ0, ξ1, ξ2, ξ3) = (w, x, y, z).

ξ_AB ⊗ ξ_BC ↔ C_AB C_BC, and C(ξ) = (2ξ0² - 1) I + 2ξ0 [ξ̌]x + 2 ξ̌ ξ̌^T (the course's
formula). Functions that need a rotation reject a zero quaternion
(NotOnManifoldError); the pure algebra (product, conjugate, L and R matrices) takes any
quaternion.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from robodyn._checks import as_array
from robodyn._typing import FloatArray
from robodyn.spatial._common import (
    ROT_TOL,
    ROTVEC_MAX,
    check_angle,
    finite_result,
    quat_arg,
    rotmat_arg,
    same_batch,
)

__all__ = [
    "quat_conjugate",
    "quat_exp",
    "quat_identity",
    "quat_inverse",
    "quat_left_matrix",
    "quat_log",
    "quat_multiply",
    "quat_normalize",
    "quat_right_matrix",
    "quat_rotate",
    "quat_to_rotmat",
    "rotmat_to_quat",
    "slerp",
]


# Kernels written once for Python floats (the fast path of a single rotation: no numpy
# call per arithmetic operation) and for numpy arrays of components (batches: no BLAS
# call, whose threading makes tiny matrix products erratic under load).


def _k_mul(a0, a1, a2, a3, b0, b1, b2, b3):
    return (
        a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3,
        a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
        a0 * b2 + a2 * b0 + a3 * b1 - a1 * b3,
        a0 * b3 + a3 * b0 + a1 * b2 - a2 * b1,
    )


_E4 = np.eye(4)
# (a ⊗ b)_k = sum_mn a_m b_n PROD[m, n, k]
_PROD = np.array([[_k_mul(*_E4[m], *_E4[n]) for n in range(4)] for m in range(4)])
# L(a)_kn = sum_m a_m PROD[m, n, k];  R(b)_km = sum_n b_n PROD[m, n, k]
_LEFT = np.einsum("mnk->mkn", _PROD).reshape(4, 16)
_RIGHT = np.einsum("mnk->nkm", _PROD).reshape(4, 16)
_CONJ = np.array([1.0, -1.0, -1.0, -1.0])


def _k_rotmat(w, x, y, z, s):
    """Entries of C(ξ), row major; s = 2/|ξ|²."""
    xx, yy, zz = s * x * x, s * y * y, s * z * z
    xy, xz, yz = s * x * y, s * x * z, s * y * z
    wx, wy, wz = s * w * x, s * w * y, s * w * z
    return (
        1.0 - yy - zz, xy - wz, xz + wy,
        xy + wz, 1.0 - xx - zz, yz - wx,
        xz - wy, yz + wx, 1.0 - xx - yy,
    )  # fmt: skip


def _k_shepperd(c00, c01, c02, c10, c11, c12, c20, c21, c22):
    """Diagonal and off-diagonal entries of M = 4 ξ ξ^T (linear in C)."""
    d = (1.0 + c00 + c11 + c22, 1.0 + c00 - c11 - c22, 1.0 - c00 + c11 - c22, 1.0 - c00 - c11 + c22)
    # M01, M02, M03, M12, M13, M23
    off = (c21 - c12, c02 - c20, c10 - c01, c01 + c10, c02 + c20, c12 + c21)
    return d, off


# M[i][j] as 0 (diagonal) or 1 + its index in ``off``; _GATHER[k] picks column k of M
# from the 10-vector (d0, d1, d2, d3, off0, ..., off5)
_MIDX = ((0, 1, 2, 3), (1, 0, 4, 5), (2, 4, 0, 6), (3, 5, 6, 0))
_GATHER = np.array([[i if m == 0 else 3 + m for i, m in enumerate(row)] for row in _MIDX])


def _mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    if a.ndim == 1 and b.ndim == 1:
        return np.array(_k_mul(*a.tolist(), *b.tolist()))
    return np.stack(_k_mul(*np.moveaxis(a, -1, 0), *np.moveaxis(b, -1, 0)), axis=-1)


def _to_rotmat(q: np.ndarray, n2=None) -> np.ndarray:
    """C(ξ/|ξ|) of validated quaternions; n2 = |ξ|² if known (None: ξ is unit)."""
    if q.ndim == 1:
        w, x, y, z = q.tolist()
        s = 2.0 if n2 is None else 2.0 / float(n2)
        return np.array(_k_rotmat(w, x, y, z, s)).reshape(3, 3)
    s = 2.0 if n2 is None else 2.0 / n2
    C = np.stack(_k_rotmat(*np.moveaxis(q, -1, 0), s), axis=-1)
    return C.reshape((*q.shape[:-1], 3, 3))


def _from_rotmat(C: np.ndarray) -> np.ndarray:
    """Shepperd: the column of M = 4 ξ ξ^T with the largest diagonal entry, ξ0 >= 0."""
    if C.ndim == 2:
        d, off = _k_shepperd(*C.ravel().tolist())
        k = d.index(max(d))
        col = [d[k] if m == 0 else off[m - 1] for m in _MIDX[k]]
        f = 0.5 / math.sqrt(d[k])
        if col[0] < 0.0:
            f = -f
        return np.array([f * v for v in col])
    batch = C.shape[:-2]
    d, off = _k_shepperd(*np.moveaxis(C.reshape((*batch, 9)), -1, 0))
    D = np.stack(d, axis=-1)
    O = np.stack(off, axis=-1)
    M = np.concatenate((D, O), axis=-1)  # (..., 10): d0..d3, off0..off5
    k = np.argmax(D, axis=-1)
    col = np.take_along_axis(M, _GATHER[k], axis=-1)
    dk = np.take_along_axis(D, k[..., None], axis=-1)
    f = 0.5 / np.sqrt(dk)
    return col * np.where(col[..., :1] < 0.0, -f, f)


def _exp(phi: np.ndarray) -> np.ndarray:
    """exp of the pure quaternion ½φ: (cos ½θ, sin(½θ)/θ φ), θ = |φ|."""
    if phi.ndim == 1:
        x, y, z = phi.tolist()
        th = math.sqrt(x * x + y * y + z * z)
        if not th <= ROTVEC_MAX:
            check_angle(th)
        k = 0.5 if th == 0.0 else math.sin(0.5 * th) / th
        return np.array((math.cos(0.5 * th), k * x, k * y, k * z))
    th = np.sqrt(np.einsum("...i,...i->...", phi, phi))
    check_angle(th)
    zero = th == 0.0
    k = np.where(zero, 0.5, np.sin(0.5 * th) / np.where(zero, 1.0, th))
    return np.concatenate((np.cos(0.5 * th)[..., None], k[..., None] * phi), axis=-1)


def _log(q: np.ndarray) -> np.ndarray:
    """Rotation vector φ = θ n of a nonzero quaternion, θ = 2 atan2(|ξ̌|, |ξ0|) in [0, π]."""
    if q.ndim == 1:
        w, x, y, z = q.tolist()
        s = math.sqrt(x * x + y * y + z * z)
        k = 0.0 if s == 0.0 else 2.0 * math.atan2(s, abs(w)) / s
        if w < 0.0:
            k = -k
        return np.array((k * x, k * y, k * z))
    v = q[..., 1:]
    s = np.sqrt(np.einsum("...i,...i->...", v, v))
    w = q[..., 0]
    zero = s == 0.0
    k = np.where(zero, 0.0, 2.0 * np.arctan2(s, np.abs(w)) / np.where(zero, 1.0, s))
    k = np.where(w < 0.0, -k, k)
    return k[..., None] * v


def quat_identity(shape: int | tuple[int, ...] = ()) -> FloatArray:
    """Identity quaternion (1, 0, 0, 0), broadcast to ``shape + (4,)``.

    >>> quat_identity()
    array([1., 0., 0., 0.])
    >>> quat_identity(2).shape
    (2, 4)
    """
    shape = (shape,) if isinstance(shape, int) else tuple(shape)
    out = np.zeros((*shape, 4))
    out[..., 0] = 1.0
    return out


def quat_multiply(p: ArrayLike, q: ArrayLike) -> FloatArray:
    """Hamilton product p ⊗ q = (p0 q0 - p̌·q̌, p0 q̌ + q0 p̌ + p̌ x q̌); ξ_AB ⊗ ξ_BC = ξ_AC.

    (..., 4), (..., 4) -> (..., 4), batch dimensions broadcast.

    >>> quat_multiply([0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0])  # i j = k
    array([0., 0., 0., 1.])
    """
    p, q = as_array(p, "p", (4,)), as_array(q, "q", (4,))
    same_batch((p, "p", 1), (q, "q", 1))
    return finite_result(lambda: _mul(p, q), "quat_multiply")


def quat_conjugate(q: ArrayLike) -> FloatArray:
    """Conjugate ξ* = (ξ0, -ξ̌); for a unit quaternion ξ_BA = ξ_AB*.

    >>> quat_conjugate([1.0, 2.0, 3.0, 4.0])
    array([ 1., -2., -3., -4.])
    """
    return as_array(q, "q", (4,)) * _CONJ


def quat_inverse(q: ArrayLike) -> FloatArray:
    """Inverse ξ⁻¹ = ξ* / |ξ|², so ξ ⊗ ξ⁻¹ = (1, 0, 0, 0). Zero -> NotOnManifoldError.

    >>> quat_inverse([0.0, 0.0, 0.0, 2.0])
    array([ 0. ,  0. ,  0. , -0.5])
    """
    q, n2 = quat_arg(q, "q")
    return q * _CONJ / n2[..., None]


def quat_normalize(q: ArrayLike) -> FloatArray:
    """Unit quaternion ξ / |ξ|. Zero -> NotOnManifoldError.

    >>> quat_normalize([0.0, 0.0, 0.0, 2.0])
    array([0., 0., 0., 1.])
    """
    q, n2 = quat_arg(q, "q")
    return q / np.sqrt(n2)[..., None]


def quat_left_matrix(q: ArrayLike) -> FloatArray:
    """Left multiplication matrix L(ξ) with ξ ⊗ η = L(ξ) η.

    L(ξ) = [[ξ0, -ξ̌^T], [ξ̌, ξ0 I + [ξ̌]x]]; (..., 4) -> (..., 4, 4).

    >>> quat_left_matrix([1.0, 0.0, 0.0, 0.0])
    array([[1., 0., 0., 0.],
           [0., 1., 0., 0.],
           [0., 0., 1., 0.],
           [0., 0., 0., 1.]])
    """
    q = as_array(q, "q", (4,))
    return (q @ _LEFT).reshape((*q.shape[:-1], 4, 4))


def quat_right_matrix(q: ArrayLike) -> FloatArray:
    """Right multiplication matrix R(η) with ξ ⊗ η = R(η) ξ.

    R(η) = [[η0, -η̌^T], [η̌, η0 I - [η̌]x]]; (..., 4) -> (..., 4, 4).

    >>> xi, eta = np.array([0.5, 0.5, 0.5, 0.5]), np.array([0.0, 1.0, 0.0, 0.0])
    >>> bool(np.allclose(quat_right_matrix(eta) @ xi, quat_multiply(xi, eta)))
    True
    """
    q = as_array(q, "q", (4,))
    return (q @ _RIGHT).reshape((*q.shape[:-1], 4, 4))


def quat_to_rotmat(q: ArrayLike) -> FloatArray:
    """Rotation matrix C(ξ) = (2ξ0² - 1) I + 2ξ0 [ξ̌]x + 2 ξ̌ ξ̌^T.

    A non-unit ξ is normalized (its C(ξ/|ξ|) is returned); zero -> NotOnManifoldError.
    (..., 4) -> (..., 3, 3).

    >>> from robodyn.spatial import rotz
    >>> q = [np.cos(0.15), 0.0, 0.0, np.sin(0.15)]  # 0.3 rad about z
    >>> bool(np.allclose(quat_to_rotmat(q), rotz(0.3)))
    True
    """
    q, n2 = quat_arg(q, "q")
    return _to_rotmat(q, n2)


def rotmat_to_quat(C: ArrayLike, *, check: bool = True, tol: float = ROT_TOL) -> FloatArray:
    """Unit quaternion of a rotation matrix (Shepperd's method), with ξ0 >= 0.

    From 4 ξ ξ^T = M(C) (its diagonal is 1 + tr C, 1 + C00 - C11 - C22, ...) the column
    with the largest diagonal entry is used, which stays accurate near 180°.
    ``check``: NotOnManifoldError if C is not in SO(3) within ``tol``.
    (..., 3, 3) -> (..., 4).

    >>> from robodyn.spatial import rotx
    >>> rotmat_to_quat(rotx(np.pi)).round(12) + 0.0
    array([0., 1., 0., 0.])
    """
    return _from_rotmat(rotmat_arg(C, "C", check, tol))


def quat_rotate(q: ArrayLike, v: ArrayLike) -> FloatArray:
    """Rotate v by ξ: C(ξ) v, i.e. the vector part of ξ ⊗ (0, v) ⊗ ξ*. Batch dims broadcast.

    >>> q = [np.cos(np.pi / 4), 0.0, 0.0, np.sin(np.pi / 4)]  # 90° about z
    >>> quat_rotate(q, [1.0, 0.0, 0.0]).round(12) + 0.0
    array([0., 1., 0.])
    """
    q, n2 = quat_arg(q, "q")
    v = as_array(v, "v", (3,))
    same_batch((q, "q", 1), (v, "v", 1))
    return (_to_rotmat(q, n2) @ v[..., None])[..., 0]


def quat_exp(phi: ArrayLike) -> FloatArray:
    """Exponential map from a rotation vector: ξ = exp((0, ½φ)) = (cos ½θ, sin ½θ φ/θ).

    θ = |φ|; stable at θ -> 0. Same as :func:`rotvec_to_quat`. (..., 3) -> (..., 4).

    >>> quat_exp([0.0, 0.0, np.pi]).round(12) + 0.0
    array([0., 0., 0., 1.])
    """
    return _exp(as_array(phi, "phi", (3,)))


def quat_log(q: ArrayLike) -> FloatArray:
    """Logarithm to a rotation vector: φ = θ n with ξ = ±(cos ½θ, sin ½θ n), θ in [0, π].

    The sign of ξ is chosen so that ξ0 >= 0 (the shorter of the two equal rotations);
    ξ need not be unit. Same as :func:`quat_to_rotvec`. (..., 4) -> (..., 3).

    >>> quat_log([np.cos(0.25), np.sin(0.25), 0.0, 0.0])
    array([0.5, 0. , 0. ])
    """
    q, _ = quat_arg(q, "q")
    return _log(q)


def slerp(q0: ArrayLike, q1: ArrayLike, t: ArrayLike) -> FloatArray:
    """Spherical linear interpolation along the shorter arc: ξ0 ⊗ exp(t log(ξ0* ⊗ ξ1)).

    ``q0``, ``q1`` (..., 4) (normalized here), ``t`` (...) broadcasting against their
    batch shape; t = 0 gives ξ0, t = 1 the rotation of ξ1 (possibly as -ξ1).

    >>> q1 = [np.cos(0.5), 0.0, 0.0, np.sin(0.5)]  # 1 rad about z
    >>> quat_log(slerp(quat_identity(), q1, 0.25)).round(12) + 0.0
    array([0.  , 0.  , 0.25])
    """
    a, na = quat_arg(q0, "q0")
    b, nb = quat_arg(q1, "q1")
    t = as_array(t, "t")
    same_batch((a, "q0", 1), (b, "q1", 1), (t, "t", 0))
    a = a / np.sqrt(na)[..., None]
    b = b / np.sqrt(nb)[..., None]
    phi = _log(_mul(a * _CONJ, b))
    return _mul(a, _exp(t[..., None] * phi))
