"""The joint-space inertia matrix M(q) by the composite-rigid-body algorithm, and M⁻¹.

    M(q) = Σ_i J_Siᵀ m_i J_Si + J_Riᵀ Θ_i J_Ri + diag(armature)

(the projected Newton-Euler form of the lecture), computed recursively:
composite inertias I^c_i from the leaves to the root, then M_ij = S_iᵀ X I^c_j S_j
along each branch. For a floating base the columns are those of
u = (I_v_B, B_ω_IB, q̇_j).
"""

from __future__ import annotations

import numpy as np

from robodyn._typing import ArrayLike, FloatArray
from robodyn.dynamics import _crba as K
from robodyn.dynamics import _crba_block as KB
from robodyn.dynamics._entry import A1, F8, I64, O2, P1, lazy
from robodyn.dynamics._entry import arr as _arr
from robodyn.dynamics._entry import cache as _cache
from robodyn.dynamics._entry import flatten as _flatten
from robodyn.dynamics._entry import parallel as _parallel
from robodyn.dynamics._entry import raise_status as _raise
from robodyn.dynamics._entry import run_batch as _run_batch
from robodyn.model.model import Model

__all__ = ["inverse_mass_matrix", "mass_matrix"]

_ND = np.ndarray
_KEY = "_robodyn_dynamics_cache"
_empty = np.empty
_crba1 = lazy(globals(), "_crba1", K.crba1, P1, A1, O2)
_minv1 = lazy(globals(), "_minv1", K.minv1, P1, A1, O2)
_BATCH = (P1, A1, I64, P1, I64, I64)
_crba_many = lazy(globals(), "_crba_many", K.crba_many, *_BATCH)
_crba_many_par = lazy(globals(), "_crba_many_par", K.crba_many_par, *_BATCH)
_minv_many = lazy(globals(), "_minv_many", K.minv_many, *_BATCH)
_minv_many_par = lazy(globals(), "_minv_many_par", K.minv_many_par, *_BATCH)
_crba_block = lazy(globals(), "_crba_block", KB.crba_block, P1, P1, I64, P1, I64)
_minv_block = lazy(globals(), "_minv_block", KB.minv_block, *_BATCH[:-1])
_NAMES = ("q", "v", "a", "f_ext")


def _batched(model: Model, q, many, many_par) -> np.ndarray:
    c = _cache(model)
    nv = c.nv
    bshape, B, ((Q, sq),) = _flatten([(_arr(q, "q", c.qs, c.quat), "q", c.qs)])
    M = np.empty((*bshape, nv, nv))
    st = KB.PER_STATE
    if not _parallel(B, True):  # the SOA block kernels
        block = _crba_block if many is _crba_many else _minv_block
        st = block(c.P, Q, sq, M.reshape(B * nv * nv), B)
    if st == KB.PER_STATE:
        st = _run_batch(many, many_par, B, c.P, Q, sq, M.reshape(B * nv * nv))
    if st:
        _raise(st, _NAMES)
    return M


def mass_matrix(model: Model, q: ArrayLike) -> FloatArray:
    """M(q) (..., nv, nv), symmetric positive definite, armature on the diagonal (CRBA).

    >>> import robodyn as rd
    >>> b = rd.ModelBuilder("2r")
    >>> for name, parent, x in (("l1", None, 0.0), ("l2", "l1", 1.0)):
    ...     b.add_body(name, parent, "revolute", axis="z", xyz=(x, 0, 0),
    ...                inertia=rd.Inertia.from_diag(1.0, com=(1.0, 0, 0)))
    >>> rd.mass_matrix(b.build(), [0.0, 0.0])     # point masses at 1 m and 2 m
    array([[5., 2.],
           [2., 1.]])
    """
    try:
        c = model.__dict__[_KEY]
    except (KeyError, AttributeError):
        c = _cache(model)
    if type(q) is _ND and q.dtype is F8 and q.shape == c.qs:
        M = _empty(c.ms)
        st = _crba1(c.P, q, M)
        if st:
            _raise(st, _NAMES)
        return M
    return _batched(model, q, _crba_many, _crba_many_par)


def inverse_mass_matrix(model: Model, q: ArrayLike) -> FloatArray:
    """M(q)⁻¹ (..., nv, nv) from the branch-sparse factorization M = Lᵀ L.

    Raises :class:`~robodyn.errors.InputError` when M is singular (a massless
    subtree without armature).

    >>> import numpy as np, robodyn as rd
    >>> b = rd.ModelBuilder("2r")
    >>> for name, parent, x in (("l1", None, 0.0), ("l2", "l1", 1.0)):
    ...     b.add_body(name, parent, "revolute", axis="z", xyz=(x, 0, 0),
    ...                inertia=rd.Inertia.from_diag(1.0, com=(1.0, 0, 0)))
    >>> rd.inverse_mass_matrix(b.build(), [0.0, 0.0])
    array([[ 1., -2.],
           [-2.,  5.]])
    """
    try:
        c = model.__dict__[_KEY]
    except (KeyError, AttributeError):
        c = _cache(model)
    if type(q) is _ND and q.dtype is F8 and q.shape == c.qs:
        M = _empty(c.ms)
        st = _minv1(c.P, q, M)
        if st:
            _raise(st, _NAMES)
        return M
    return _batched(model, q, _minv_many, _minv_many_par)
