"""Forward dynamics by the articulated-body algorithm.

    q̈ = M(q)⁻¹ (τ − b(q, q̇) − g(q) + Σ_i J_iᵀ F_ext,i)      (− D q̇ with ``passive=True``)

computed in O(n) without forming M: articulated inertias from the leaves to the
root, accelerations from the root to the leaves. It inverts :func:`rnea` exactly
(same ``passive`` and external-wrench conventions).
"""

from __future__ import annotations

import numpy as np

from robodyn._typing import ArrayLike, FloatArray
from robodyn.dynamics import _aba as K
from robodyn.dynamics import _aba_block as KB
from robodyn.dynamics._entry import A1, EMPTY, F8, I64, P1, lazy
from robodyn.dynamics._entry import arr as _arr
from robodyn.dynamics._entry import cache as _cache
from robodyn.dynamics._entry import flatten as _flatten
from robodyn.dynamics._entry import overflow_check as _ovf
from robodyn.dynamics._entry import parallel as _parallel
from robodyn.dynamics._entry import raise_status as _raise
from robodyn.dynamics._entry import run_batch as _run_batch
from robodyn.dynamics._spatial import USE_A, USE_DAMPING, USE_FEXT, USE_GRAVITY, USE_V
from robodyn.model.model import Model

__all__ = ["aba"]

_ND = np.ndarray
_KEY = "_robodyn_dynamics_cache"
_empty = np.empty
_aba1 = lazy(globals(), "_aba1", K.aba1, P1, A1, A1, A1, P1, I64)
_BATCH = (P1, A1, I64, A1, I64, A1, I64, A1, I64, P1, I64, I64, I64)
_aba_many = lazy(globals(), "_aba_many", K.aba_many, *_BATCH)
_aba_many_par = lazy(globals(), "_aba_many_par", K.aba_many_par, *_BATCH)
_aba_block = lazy(globals(), "_aba_block", KB.aba_block, *_BATCH[:-1])
_NAMES = ("q", "v", "tau", "f_ext")
_BASE = USE_V | USE_A | USE_GRAVITY  # USE_V / USE_A: check v and tau for finiteness
_DAMPED = _BASE | USE_DAMPING


def aba(model: Model, q: ArrayLike, v: ArrayLike, tau: ArrayLike, f_ext: ArrayLike | None = None,
        *, passive: bool = False,
        damping: bool | None = None) -> FloatArray:
    """Forward dynamics: the accelerations a (..., nv) with M a + b + g = τ + Σ J_iᵀ F_ext,i.

    q (..., nq), v and tau (..., nv); ``f_ext`` optional (..., nb, 6) wrenches
    (f, n) on each body in world coordinates at the body origin; ``passive=True``
    also applies the joint viscous damping, M a + b + g + D v = τ + Σ J_iᵀ F_ext,i
    (``damping=`` is the former name of ``passive=``).

    >>> import robodyn as rd
    >>> b = rd.ModelBuilder("slider")
    >>> b.add_body("cart", joint="prismatic", axis="x", inertia=rd.Inertia.from_diag(2.0))
    >>> rd.aba(b.build(), [0.0], [0.0], [3.0])       # a = F / m
    array([1.5])
    """
    try:
        c = model.__dict__[_KEY]
    except (KeyError, AttributeError):
        c = _cache(model)
    mode = _DAMPED if (passive if damping is None else damping) else _BASE
    if (f_ext is None and type(q) is _ND is type(v) is type(tau)
            and q.dtype is F8 is v.dtype is tau.dtype and q.shape == c.qs
            and v.shape == tau.shape == c.vs):
        out = _empty(c.nv)
        st = _aba1(c.P, q, v, tau, out, mode)
        if st:
            _raise(st, _NAMES)
        return out
    items = [(_arr(q, "q", c.qs, c.quat), "q", c.qs), (_arr(v, "v", c.vs), "v", c.vs),
             (_arr(tau, "tau", c.vs), "tau", c.vs)]
    if f_ext is not None:
        items.append((_arr(f_ext, "f_ext", c.fs), "f_ext", c.fs))
        mode |= USE_FEXT
    bshape, B, flat = _flatten(items)
    (Q, sq), (V, sv), (T, st_) = flat[:3]
    FE, sf = flat[3] if f_ext is not None else (EMPTY, 0)
    out = np.empty((*bshape, c.nv))
    st = KB.PER_STATE
    if f_ext is None and not _parallel(B, True):  # the SOA block kernel
        st = _aba_block(c.P, Q, sq, V, sv, T, st_, FE, sf, out.reshape(B * c.nv), mode, B)
    if st == KB.PER_STATE:
        st = _run_batch(_aba_many, _aba_many_par, B, c.P, Q, sq, V, sv, T, st_, FE, sf,
                        out.reshape(B * c.nv), mode)
    if st:
        _raise(st, _NAMES)
    return _ovf(out)
