"""Euler angles: all 12 sequences, intrinsic (rotating-axes) composition.

A sequence ``"s0s1s2"`` (lowercase) means C = C_{s0}(a0) C_{s1}(a1) C_{s2}(a2): rotate
about s0, then about the *new* s1, then about the newest s2. ``"zyx"`` is the
course's yaw-pitch-roll, ``"zyz"`` its proper Euler angles. SciPy writes the same
intrinsic sequences in upper case (``"ZYX"``).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from robodyn._checks import as_array
from robodyn._typing import FloatArray
from robodyn.errors import InputError
from robodyn.spatial._common import ROT_TOL, rotmat_arg
from robodyn.spatial.rotations import ELEMENTARY

__all__ = ["EULER_SEQUENCES", "GIMBAL_TOL", "euler_to_rotmat", "rotmat_to_euler"]

TAIT_BRYAN = ("zyx", "xyz", "yzx", "zxy", "xzy", "yxz")
PROPER = ("zyz", "zxz", "xyx", "xzx", "yxy", "yzy")
EULER_SEQUENCES: tuple[str, ...] = TAIT_BRYAN + PROPER
GIMBAL_TOL = 1e-12  # |cos a1| (Tait-Bryan) or |sin a1| (proper) below this is gimbal lock
_AXIS = {"x": 0, "y": 1, "z": 2}


def seq_arg(seq: str, name: str = "seq") -> str:
    """Validate an Euler sequence name (InputError listing the valid ones)."""
    if isinstance(seq, str) and seq in EULER_SEQUENCES:
        return seq
    hint = ""
    if isinstance(seq, str) and seq.lower() in EULER_SEQUENCES:
        hint = (
            f" (robodyn writes sequences in lower case and composes them intrinsically; "
            f"SciPy's intrinsic {seq!r} is robodyn's {seq.lower()!r}, SciPy's extrinsic "
            f"{seq.lower()!r} is robodyn's {seq.lower()[::-1]!r} with the angles reversed)"
        )
    raise InputError(
        f"unknown Euler sequence {seq!r}{hint}; choose one of: {', '.join(EULER_SEQUENCES)}"
    )


class _Seq:
    """Precomputed tables of one sequence."""

    def __init__(self, seq: str):
        i, j, k = (_AXIS[c] for c in seq)
        self.axes = (i, j, k)
        self.proper = i == k
        B = [ELEMENTARY[a] for a in (i, j, k)]
        e = np.eye(3)
        # world: columns e_i, C_i(a0) e_j, C_i(a0) C_j(a1) e_k; bilinear in (A, B)
        W = np.zeros((3, 3, 3, 3))
        W[2, 2, :, 0] = e[i]
        W[:, 2, :, 1] = B[0] @ e[j]
        W[:, :, :, 2] = np.einsum("mab,nbc,c->mna", B[0], B[1], e[k])
        self.world = W.reshape(9, 9)
        # body: columns (C_j(a1) C_k(a2))^T e_i, C_k(a2)^T e_j, e_k; bilinear in (B, C)
        Bd = np.zeros((3, 3, 3, 3))
        Bd[:, :, :, 0] = np.einsum("nbc,pca,b->npa", B[1], B[2], e[i])
        Bd[2, :, :, 1] = np.einsum("pba,b->pa", B[2], e[j])
        Bd[2, 2, :, 2] = e[k]
        self.body = Bd.reshape(9, 9)
        # canonical form: C_seq = P C_can(s a) P^T with P = [e_i e_j e_k'], s = det P,
        # canonical xyz (Tait-Bryan) or xyx (proper)
        third = k if not self.proper else 3 - i - j
        self.perm = (i, j, third)
        self.sign = float(np.linalg.det(e[:, list(self.perm)]))
        # C_seq[p_m, p_n] = C_can[m, n]: entry r of C_seq (row major) is canonical entry scatter[r]
        inv = [self.perm.index(r) for r in range(3)]
        self.scatter = tuple(3 * inv[r] + inv[q] for r in range(3) for q in range(3))


_SEQS = {s: _Seq(s) for s in EULER_SEQUENCES}


def _trig(angles: np.ndarray) -> np.ndarray:
    """(..., n) angles -> (..., n, 3) rows (cos, sin, 1)."""
    return np.stack((np.cos(angles), np.sin(angles), np.ones_like(angles)), axis=-1)


def _k_canonical(proper: bool, ca, sa, cb, sb, cc, sc):
    """Entries (row major) of C_x(a) C_y(b) C_z(c), or of C_x(a) C_y(b) C_x(c) if proper."""
    if proper:
        return (
            cb, sb * sc, sb * cc,
            sa * sb, ca * cc - sa * cb * sc, -ca * sc - sa * cb * cc,
            -ca * sb, sa * cc + ca * cb * sc, -sa * sc + ca * cb * cc,
        )  # fmt: skip
    return (
        cb * cc, -cb * sc, sb,
        ca * sc + sa * sb * cc, ca * cc - sa * sb * sc, -sa * cb,
        sa * sc - ca * sb * cc, sa * cc + ca * sb * sc, ca * cb,
    )  # fmt: skip


def euler_to_rotmat(angles: ArrayLike, seq: str) -> FloatArray:
    """Rotation matrix of Euler angles, intrinsic: C = C_{s0}(a0) C_{s1}(a1) C_{s2}(a2).

    ``angles`` (..., 3) in rad, ``seq`` one of :data:`EULER_SEQUENCES` -> (..., 3, 3).
    For ``"zyx"``: C = C_z(yaw) C_y(pitch) C_x(roll).

    >>> from robodyn.spatial import rotz
    >>> C = euler_to_rotmat([0.3, 0.0, 0.0], "zyx")
    >>> bool(np.allclose(C, rotz(0.3)))
    True
    """
    t = _SEQS[seq_arg(seq)]
    a = as_array(angles, "angles", (3,))
    if a.ndim == 1:
        s0, s1, s2 = (t.sign * v for v in a.tolist())
        cs = (math.cos(s0), math.sin(s0), math.cos(s1), math.sin(s1), math.cos(s2), math.sin(s2))
        e = _k_canonical(t.proper, *cs)
        return np.array([e[i] for i in t.scatter]).reshape(3, 3)
    sa = a if t.sign > 0 else -a
    c, s = np.cos(sa), np.sin(sa)
    e = _k_canonical(t.proper, c[..., 0], s[..., 0], c[..., 1], s[..., 1], c[..., 2], s[..., 2])
    return np.stack([e[i] for i in t.scatter], axis=-1).reshape((*a.shape[:-1], 3, 3))


def rate_map(angles: np.ndarray, seq: str, body: bool) -> FloatArray:
    """E_R of Euler angles (validated arrays): ω = E_R(a) ȧ in the world or body frame."""
    t = _SEQS[seq]
    u = _trig(angles[..., 1:] if body else angles[..., :2])
    o = u[..., 0, :, None] * u[..., 1, None, :]
    H = t.body if body else t.world
    return (o.reshape((*angles.shape[:-1], 9)) @ H).reshape((*angles.shape[:-1], 3, 3))


def rotmat_to_euler(
    C: ArrayLike, seq: str, *, check: bool = True, tol: float = ROT_TOL
) -> FloatArray:
    """Euler angles of a rotation matrix, the inverse of :func:`euler_to_rotmat`.

    Ranges: a0, a2 in [-π, π]; a1 in [-π/2, π/2] for Tait-Bryan sequences
    (``"zyx"``, ...), a1 in [0, π] for proper ones (``"zyz"``, ...).

    Gimbal lock (|cos a1| < GIMBAL_TOL for Tait-Bryan, |sin a1| < GIMBAL_TOL for proper
    sequences): only a0 ± a2 is defined; the third angle a2 is set to 0 and a0 carries
    the rotation, so ``euler_to_rotmat(rotmat_to_euler(C, seq), seq)`` equals C there
    too. Everywhere the last angle is solved from C_{s0}(a0)^T C, so the round trip is
    accurate also close to the singularity.

    ``check``: raise NotOnManifoldError if C is not in SO(3) within ``tol``.

    >>> a = rotmat_to_euler(euler_to_rotmat([0.3, -0.2, 0.1], "zyx"), "zyx")
    >>> a.round(12)
    array([ 0.3, -0.2,  0.1])
    >>> rotmat_to_euler(euler_to_rotmat([0.3, np.pi / 2, 0.1], "zyx"), "zyx").round(6)
    array([0.2     , 1.570796, 0.      ])
    """
    t = _SEQS[seq_arg(seq)]
    C = rotmat_arg(C, "C", check, tol)
    p = t.perm

    def c(m: int, n: int) -> np.ndarray:
        return C[..., p[m], p[n]]

    s = t.sign
    if t.proper:  # canonical C = C_x(a) C_y(b) C_x(c)
        h = np.hypot(c(0, 1), c(0, 2))
        b = np.arctan2(s * h, c(0, 0))  # s = -1 picks the branch with b <= 0 so s b >= 0
        a_reg = np.arctan2(s * c(1, 0), -s * c(2, 0))
    else:  # canonical C = C_x(a) C_y(b) C_z(c)
        h = np.hypot(c(1, 2), c(2, 2))
        b = np.arctan2(c(0, 2), h)
        a_reg = np.arctan2(-c(1, 2), c(2, 2))
    lock = h < GIMBAL_TOL
    a = np.where(lock, np.arctan2(c(2, 1), c(1, 1)), a_reg)
    ca, sa = np.cos(a), np.sin(a)
    r1 = [ca * c(1, n) + sa * c(2, n) for n in range(3)]  # row 1 of C_x(a)^T C_can
    cc = np.arctan2(-r1[2], r1[1]) if t.proper else np.arctan2(r1[0], r1[1])
    cc = np.where(lock, 0.0, cc)
    return np.stack((s * a, s * b, s * cc), axis=-1) + 0.0
