"""Skew-symmetric (cross-product) matrices: [v]x w = v x w."""

from __future__ import annotations

from numpy.typing import ArrayLike

from robodyn._checks import as_array
from robodyn._typing import FloatArray
from robodyn.spatial._common import SKEW_MAP

__all__ = ["skew", "unskew"]


def skew(v: ArrayLike) -> FloatArray:
    """Skew-symmetric matrix [v]x of v, so that [v]x w = v x w.

    [v]x = [[0, -v_z, v_y], [v_z, 0, -v_x], [-v_y, v_x, 0]]; (..., 3) -> (..., 3, 3).

    >>> skew([1.0, 2.0, 3.0])
    array([[ 0., -3.,  2.],
           [ 3.,  0., -1.],
           [-2.,  1.,  0.]])
    """
    v = as_array(v, "v", (3,))
    return (v @ SKEW_MAP).reshape((*v.shape[:-1], 3, 3))


def unskew(S: ArrayLike) -> FloatArray:
    """Vector v of a skew-symmetric matrix, v = ([S]_{21}, [S]_{02}, [S]_{10}); inverse of skew.

    Uses the skew-symmetric part ½(S - S^T), so a slightly asymmetric S gives the
    nearest vector. (..., 3, 3) -> (..., 3).

    >>> unskew(skew([1.0, 2.0, 3.0]))
    array([1., 2., 3.])
    """
    S = as_array(S, "S", (3, 3))
    return 0.5 * (S.reshape((*S.shape[:-2], 9)) @ SKEW_MAP.T)
