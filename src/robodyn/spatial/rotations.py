"""Elementary rotations C_x, C_y, C_z and the SO(3) membership test."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from robodyn._checks import as_array
from robodyn._typing import FloatArray
from robodyn.spatial._common import ROT_TOL, rotation_deviation

__all__ = ["is_rotation_matrix", "rotx", "roty", "rotz"]


def _elementary_basis(axis: int) -> np.ndarray:
    """(3, 3, 3): C_axis(a) = cos(a) B[0] + sin(a) B[1] + B[2]."""
    B = np.zeros((3, 3, 3))
    i, j = (axis + 1) % 3, (axis + 2) % 3
    B[0, i, i] = B[0, j, j] = 1.0
    B[1, j, i], B[1, i, j] = 1.0, -1.0
    B[2, axis, axis] = 1.0
    return B


ELEMENTARY = tuple(_elementary_basis(k) for k in range(3))  # index 0, 1, 2 = x, y, z
_FLAT = tuple(B.reshape(3, 9) for B in ELEMENTARY)


def _rot(a: ArrayLike, axis: int) -> np.ndarray:
    a = as_array(a, "a")
    B = _FLAT[axis]
    out = np.multiply.outer(np.cos(a), B[0])
    out += np.multiply.outer(np.sin(a), B[1])
    out += B[2]
    return out.reshape((*a.shape, 3, 3))


def rotx(a: ArrayLike) -> FloatArray:
    """Elementary rotation about x: C_x(a) = [[1, 0, 0], [0, cos a, -sin a], [0, sin a, cos a]].

    ``a`` scalar or array of angles (rad), shape (...) -> (..., 3, 3).

    >>> rotx(np.pi / 2).round(12) + 0.0
    array([[ 1.,  0.,  0.],
           [ 0.,  0., -1.],
           [ 0.,  1.,  0.]])
    """
    return _rot(a, 0)


def roty(a: ArrayLike) -> FloatArray:
    """Elementary rotation about y: C_y(a) = [[cos a, 0, sin a], [0, 1, 0], [-sin a, 0, cos a]].

    >>> roty([0.0, np.pi]).shape
    (2, 3, 3)
    """
    return _rot(a, 1)


def rotz(a: ArrayLike) -> FloatArray:
    """Elementary rotation about z: C_z(a) = [[cos a, -sin a, 0], [sin a, cos a, 0], [0, 0, 1]].

    >>> (rotz(np.pi / 2) @ [1.0, 0.0, 0.0]).round(12) + 0.0
    array([0., 1., 0.])
    """
    return _rot(a, 2)


def is_rotation_matrix(C: ArrayLike, tol: float = ROT_TOL) -> np.ndarray:
    """True where C is in SO(3): max |C^T C - I| <= tol and det C > 0. (..., 3, 3) -> (...).

    >>> bool(is_rotation_matrix(rotz(0.3))), bool(is_rotation_matrix(-np.eye(3)))
    (True, False)
    """
    C = as_array(C, "C", (3, 3))
    dev, det = rotation_deviation(C)
    return (dev <= tol) & (det > 0.0)
