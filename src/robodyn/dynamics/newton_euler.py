"""Inverse dynamics by the recursive Newton-Euler algorithm, and its by-products.

    τ = M(q) q̈ + b(q, q̇) + g(q) − Σ_i J_iᵀ F_ext,i        (+ D q̇ with ``passive=True``)

``M``, ``b`` (Coriolis and centrifugal) and ``g`` (gravity) are the rigid-body
terms, joint armature included in M, as in the lecture, Pinocchio, RBDL and
MuJoCo's ``mj_rne``; ``D q̇`` is the joint viscous damping (``model.damping``), a
passive force τ_passive = −D q̇ that the actuators must overcome, added only with
``passive=True`` (the simulator always includes it); F_ext,i = (f, n) is an external
wrench on body i, expressed in world coordinates and acting at body i's origin,
and J_i = [J_P; J_R] the body origin's world-aligned geometric Jacobian.
"""

from __future__ import annotations

import numpy as np

from robodyn._typing import ArrayLike, FloatArray
from robodyn.dynamics import _blocks as KB
from robodyn.dynamics import _rnea as K
from robodyn.dynamics._entry import A1, EMPTY, F8, I64, P1, lazy
from robodyn.dynamics._entry import arr as _arr
from robodyn.dynamics._entry import cache as _cache
from robodyn.dynamics._entry import flatten as _flatten
from robodyn.dynamics._entry import overflow_check as _ovf
from robodyn.dynamics._entry import parallel as _parallel
from robodyn.dynamics._entry import raise_status as _raise
from robodyn.dynamics._entry import run_batch as _run_batch
from robodyn.dynamics._spatial import (
    USE_A,
    USE_DAMPING,
    USE_FEXT,
    USE_GRAVITY,
    USE_V,
    WORLD_OUT,
)
from robodyn.errors import InputError
from robodyn.model.model import Model

__all__ = [
    "coriolis_centrifugal",
    "gravity_forces",
    "joint_reaction_wrenches",
    "nonlinear_effects",
    "passive_forces",
    "rnea",
]

_ND = np.ndarray
_KEY = "_robodyn_dynamics_cache"
_empty = np.empty
_rnea1 = lazy(globals(), "_rnea1", K.rnea1, P1, A1, A1, A1, P1, I64)
_gravity1 = lazy(globals(), "_gravity1", K.gravity1, P1, A1, P1)
_BATCH = (P1, A1, I64, A1, I64, A1, I64, A1, I64, P1, P1, I64, I64, I64, I64)
_rnea_many = lazy(globals(), "_rnea_many", K.rnea_many, *_BATCH)
_rnea_many_par = lazy(globals(), "_rnea_many_par", K.rnea_many_par, *_BATCH)
_gravity_many = lazy(globals(), "_gravity_many", K.gravity_many, P1, A1, I64, P1, I64, I64)
_gravity_many_par = lazy(globals(), "_gravity_many_par", K.gravity_many_par, P1, A1, I64, P1,
                         I64, I64)
_rnea_block = lazy(globals(), "_rnea_block", KB.rnea_block, P1, P1, I64, P1, I64, P1, I64, P1,
                   I64, I64)
_gravity_block = lazy(globals(), "_gravity_block", KB.gravity_block, P1, P1, I64, P1, I64)
_NAMES = ("q", "v", "a", "f_ext")
_RNEA, _RNEA_ND = USE_V | USE_A | USE_GRAVITY | USE_DAMPING, USE_V | USE_A | USE_GRAVITY
_NLE = USE_V | USE_GRAVITY


def _general(model: Model, q, v, a, f_ext, mode: int, wrench: bool = False):
    """Validate, broadcast the batch dims and run the batch kernel (B = 1 for one state)."""
    c = _cache(model)
    nv, nb = c.nv, c.nb
    items = [(_arr(q, "q", c.qs, c.quat), "q", c.qs)]
    if mode & USE_V:
        items.append((_arr(v, "v", c.vs), "v", c.vs))
    if mode & USE_A:
        items.append((_arr(a, "a", c.vs), "a", c.vs))
    if f_ext is not None:
        items.append((_arr(f_ext, "f_ext", c.fs), "f_ext", c.fs))
        mode |= USE_FEXT
    bshape, B, flat = _flatten(items)
    (Q, sq), rest = flat[0], flat[1:]
    V, sv = rest.pop(0) if mode & USE_V else (EMPTY, 0)
    A, sa = rest.pop(0) if mode & USE_A else (EMPTY, 0)
    FE, sf = rest.pop(0) if f_ext is not None else (EMPTY, 0)
    tau = np.empty((*bshape, nv))
    if not wrench and f_ext is None and mode & USE_V and not _parallel(B, True):
        st = _rnea_block(c.P, Q, sq, V, sv, A, sa, tau.reshape(B * nv), mode, B)
        if st:
            _raise(st, _NAMES)
        return _ovf(tau)
    W = np.empty((*bshape, nb, 6)) if wrench else None
    st = _run_batch(_rnea_many, _rnea_many_par, B, c.P, Q, sq, V, sv, A, sa, FE, sf,
                    tau.reshape(B * nv), W.reshape(B * nb * 6) if wrench else EMPTY,
                    6 * nb if wrench else 0, mode)
    if st:
        _raise(st, _NAMES)
    return W if wrench else _ovf(tau)


def rnea(model: Model, q: ArrayLike, v: ArrayLike, a: ArrayLike, f_ext: ArrayLike | None = None, *,
         passive: bool = False,
         damping: bool | None = None) -> FloatArray:
    """Inverse dynamics: τ = M(q) a + b(q, v) + g(q) − Σ_i J_iᵀ F_ext,i (rigid body).

    q (..., nq), v and a (..., nv) (u and u̇ for a floating base: world-frame
    linear, body-frame angular); ``f_ext`` optional (..., nb, 6) wrenches (f, n)
    on each body, world coordinates, at the body origin. ``passive=True`` adds
    the viscous joint damping D v, D = diag(model.damping), that the actuators
    must also overcome (``damping=`` is the former name of ``passive=``).
    Returns τ (..., nv).

    >>> import numpy as np, robodyn as rd
    >>> b = rd.ModelBuilder("pendulum")
    >>> b.add_body("link", joint="revolute", axis="y",
    ...            inertia=rd.Inertia.from_diag(2.0, com=(0, 0, -0.5)))
    >>> m = b.build()
    >>> rd.rnea(m, [np.pi / 2], [0.0], [0.0])   # m g l holding it horizontal
    array([9.81])
    """
    try:
        c = model.__dict__[_KEY]
    except (KeyError, AttributeError):
        c = _cache(model)
    mode = _RNEA if (passive if damping is None else damping) else _RNEA_ND
    if (f_ext is None and type(q) is _ND is type(v) is type(a)
            and q.dtype is F8 is v.dtype is a.dtype and q.shape == c.qs
            and v.shape == a.shape == c.vs):
        tau = _empty(c.nv)
        st = _rnea1(c.P, q, v, a, tau, mode)
        if st:
            _raise(st, _NAMES)
        return tau
    return _general(model, q, v, a, f_ext, mode)


def gravity_forces(model: Model, q: ArrayLike) -> FloatArray:
    """Generalized gravity g(q) = RNEA(q, 0, 0), shape (..., nv).

    >>> import robodyn as rd
    >>> b = rd.ModelBuilder("slider")
    >>> b.add_body("cart", joint="prismatic", axis="z", inertia=rd.Inertia.from_diag(3.0))
    >>> rd.gravity_forces(b.build(), [0.2])    # m g against gravity along +z
    array([29.43])
    """
    try:
        c = model.__dict__[_KEY]
    except (KeyError, AttributeError):
        c = _cache(model)
    if type(q) is _ND and q.dtype is F8 and q.shape == c.qs:
        tau = _empty(c.nv)
        st = _gravity1(c.P, q, tau)
        if st:
            _raise(st, _NAMES)
        return tau
    qa = _arr(q, "q", c.qs, c.quat)
    bshape, B, ((Q, sq),) = _flatten([(qa, "q", c.qs)])
    tau = np.empty((*bshape, c.nv))
    if _parallel(B, True):
        st = _run_batch(_gravity_many, _gravity_many_par, B, c.P, Q, sq, tau.reshape(B * c.nv))
    else:
        st = _gravity_block(c.P, Q, sq, tau.reshape(B * c.nv), B)
    if st:
        _raise(st, _NAMES)
    return tau


def coriolis_centrifugal(model: Model, q: ArrayLike, v: ArrayLike) -> FloatArray:
    """Coriolis and centrifugal forces b(q, v) = RNEA(q, v, 0) − g(q), shape (..., nv).

    Pure rigid-body term: no gravity, no damping.

    >>> import numpy as np, robodyn as rd
    >>> b = rd.ModelBuilder("2r")
    >>> for name, parent, x in (("l1", None, 0.0), ("l2", "l1", 1.0)):
    ...     b.add_body(name, parent, "revolute", axis="z", xyz=(x, 0, 0),
    ...                inertia=rd.Inertia.from_diag(1.0, com=(1.0, 0, 0)))
    >>> rd.coriolis_centrifugal(b.build(), [0.0, np.pi / 2], [1.0, 0.0])  # m2 l1 lc2 sin(q2) q̇1²
    array([0., 1.])
    """
    try:
        c = model.__dict__[_KEY]
    except (KeyError, AttributeError):
        c = _cache(model)
    if (type(q) is _ND is type(v) and q.dtype is F8 is v.dtype and q.shape == c.qs
            and v.shape == c.vs):
        tau = _empty(c.nv)
        st = _rnea1(c.P, q, v, v, tau, USE_V)
        if st:
            _raise(st, _NAMES)
        return tau
    return _general(model, q, v, None, None, USE_V)


def nonlinear_effects(model: Model, q: ArrayLike, v: ArrayLike) -> FloatArray:
    """b(q, v) + g(q) = RNEA(q, v, 0) without damping, shape (..., nv).

    >>> import robodyn as rd
    >>> b = rd.ModelBuilder("slider")
    >>> b.add_body("cart", joint="prismatic", axis="z", inertia=rd.Inertia.from_diag(3.0))
    >>> rd.nonlinear_effects(b.build(), [0.0], [5.0])
    array([29.43])
    """
    try:
        c = model.__dict__[_KEY]
    except (KeyError, AttributeError):
        c = _cache(model)
    if (type(q) is _ND is type(v) and q.dtype is F8 is v.dtype and q.shape == c.qs
            and v.shape == c.vs):
        tau = _empty(c.nv)
        st = _rnea1(c.P, q, v, v, tau, _NLE)
        if st:
            _raise(st, _NAMES)
        return tau
    return _general(model, q, v, None, None, _NLE)


def passive_forces(model: Model, v: ArrayLike) -> FloatArray:
    """Viscous joint damping as a generalized force, τ_passive = −D v, shape (..., nv).

    With it the equations of motion read M a + b + g = τ + τ_passive; ``rnea``
    and ``aba`` include it only when called with ``passive=True``.

    >>> import robodyn as rd
    >>> b = rd.ModelBuilder("damped")
    >>> b.add_body("link", joint="revolute", damping=0.5, inertia=rd.Inertia.sphere(1.0, 0.1))
    >>> rd.passive_forces(b.build(), [2.0])
    array([-1.])
    """
    v = _arr(v, "v", (model.nv,))
    if not np.isfinite(v).all():
        from robodyn.errors import NonFiniteError

        raise NonFiniteError("v contains NaN or infinity")
    return -np.asarray(model.damping) * v


def joint_reaction_wrenches(model: Model, q: ArrayLike, v: ArrayLike, a: ArrayLike,
                            f_ext: ArrayLike | None = None, *,
                            frame: str = "world") -> FloatArray:
    """The wrench each joint transmits from the parent to its child body, (..., nb, 6).

    Row i is F_i = (f, n), the total force and moment that body i's parent (or
    the world) exerts on body i through joint i, about body i's origin:
    F_i = I_i a_i + v_i ×* I_i v_i − F_gravity,i − F_ext,i + Σ_children F_c, the
    Newton-Euler balance of the subtree. Its projection S_iᵀ F_i is the joint's
    rigid-body torque (armature and damping act in the drive, not here); the rest
    is the constraint wrench. ``frame="world"``: components in world coordinates;
    ``"body"``: in body i's frame. The point is body i's origin either way.

    >>> import numpy as np, robodyn as rd
    >>> b = rd.ModelBuilder("pendulum")
    >>> b.add_body("link", joint="revolute", axis="y",
    ...            inertia=rd.Inertia.from_diag(2.0, com=(0, 0, -0.5)))
    >>> W = rd.joint_reaction_wrenches(b.build(), [0.0], [0.0], [0.0])
    >>> W.round(3)                      # the pivot carries the weight, no moment
    array([[ 0.  ,  0.  , 19.62,  0.  ,  0.  ,  0.  ]])
    """
    if frame not in ("world", "body"):
        raise InputError(f"frame must be 'world' or 'body', got {frame!r}")
    mode = USE_V | USE_A | USE_GRAVITY | (WORLD_OUT if frame == "world" else 0)
    return _general(model, q, v, a, f_ext, mode, wrench=True)
