"""Shared plumbing of the kinematics wrappers: per-model cache, frame specs, lazy kernels.

The compiled kernels live in :mod:`robodyn.kinematics._core`; importing it imports
numba, so it is loaded on the first kinematics call, not at ``import robodyn``.
After a kernel's first (dispatcher) call its compiled entry point is called
directly, which skips numba's per-call type dispatch. The fast path is taken
only when every argument has exactly the type the entry point was compiled
for (C-contiguous float64 arrays of the right shape); everything else goes
through :func:`batch_q`, which validates and converts.
"""

from __future__ import annotations

import importlib
import os

import numpy as np

from robodyn._checks import as_array, as_batch, check_base_quaternions, quaternion_starts
from robodyn.errors import InputError, NonFiniteError, NotOnManifoldError, ShapeError
from robodyn.model.model import Model

F64 = np.dtype(np.float64)
ND = np.ndarray
_KEY = "_robodyn_kinematics_cache"

REFERENCES = {"world_aligned": 0, "local": 1, "world": 2}


def ref_code(reference: str) -> int:
    try:
        return REFERENCES[reference]
    except (KeyError, TypeError):
        raise InputError(f"reference must be one of {sorted(REFERENCES)}, "
                         f"got {reference!r}") from None


class ModelCache:
    """Data derived once per Model for the kernels (the Model itself is immutable)."""

    __slots__ = (
        "com_jshape",
        "fkplan",
        "fkshape",
        "floats",
        "fs",
        "ints",
        "jshape",
        "model",
        "nb",
        "nq",
        "nv",
        "plans",
        "qshape",
        "quat",
        "vshape",
        "ws",
    )

    def __init__(self, model: Model):
        core = model.core
        self.model = model
        self.ints = core.ints
        self.floats = core.floats
        self.nb = model.nbodies
        self.nq = model.nq
        self.nv = model.nv
        self.qshape = (model.nq,)
        self.vshape = (model.nv,)
        self.fkshape = (model.nbodies, 4, 4)
        self.jshape = (6, model.nv)
        self.com_jshape = (3, model.nv)
        self.fs: dict = {}
        self.plans: dict = {}
        self.fkplan = model_plan(model)
        self.quat = quaternion_starts(model)  # floating-base ξ in q, checked before kernels
        # scratch for single calls (body poses + a frame pose); kernels hold the GIL
        self.ws = np.empty((model.nbodies + 1, 4, 4))

    def spec(self, frame) -> np.ndarray:
        """The spec (body, C (9), r (3), n, chain (n)) of ``frame`` (a name or an index)."""
        try:
            s = self.fs.get(frame)
        except TypeError:
            s = None
        if s is None:
            model = self.model
            if not isinstance(frame, str | int | np.integer):
                raise InputError(f"frame must be a frame name or index, got {frame!r}")
            i = model.frame_index(frame)
            f = model.frames[i]
            chain = []
            k = f.body
            while k >= 0:
                chain.append(k)
                k = model.bodies[k].parent
            s = np.empty(14 + len(chain))
            s[0] = f.body
            s[1:10] = f.placement[:3, :3].reshape(9)
            s[10:13] = f.placement[:3, 3]
            s[13] = len(chain)
            s[14:] = chain[::-1]
            self.fs[frame] = s
        return s

    def plan(self, frame) -> np.ndarray:
        """The plan (see ``_core``) of ``frame``'s chain (a name or an index), cached."""
        try:
            p = self.plans.get(frame)
        except TypeError:
            p = None
        if p is None:
            s = self.spec(frame)  # validates frame
            model = self.model
            chain = [int(k) for k in s[14:]]
            f = model.frames[model.frame_index(frame)]
            p = _plan([_record(model, k) for k in chain] + [_fixed_record(f.placement)])
            self.plans[frame] = p
        return p

    def point_plan(self, frame, point) -> np.ndarray:
        """Plan of the body point ``point`` (in the frame's coordinates), frame orientation."""
        p = self.plan(frame).copy()
        pt = as_array(point, "point", (3,))
        if pt.shape != (3,):
            raise InputError(f"point must have shape (3,), got {pt.shape}")
        o = _PLAN_H + _PLAN_R * (int(p[0]) - 1)  # the frame placement record
        p[o + 16:o + 19] += p[o + 7:o + 16].reshape(3, 3) @ pt
        p[o + 6] = 1.0
        return p

    def point_spec(self, frame, point) -> np.ndarray:
        """Spec of the point ``point`` (given in the frame's coordinates), frame orientation."""
        s = self.spec(frame).copy()
        p = as_array(point, "point", (3,))
        if p.shape != (3,):
            raise InputError(f"point must have shape (3,), got {p.shape}")
        s[10:13] += s[1:10].reshape(3, 3) @ p
        return s


_PLAN_H, _PLAN_R = 4, 22  # = _core.PLAN_H, PLAN_R (checked by the tests)
_K_FIXED, _K_RX, _K_RY, _K_RZ, _K_REV, _K_PRI, _K_FREE = range(7)


def _fixed_record(placement: np.ndarray) -> np.ndarray:
    r = np.zeros(_PLAN_R)
    r[2] = r[3] = 0.0
    r[4] = r[5] = -1.0
    C = np.asarray(placement, dtype=float)[:3, :3]
    r[6] = 0.0 if np.array_equal(C, np.eye(3)) else 1.0
    r[7:16] = C.reshape(9)
    r[16:19] = np.asarray(placement, dtype=float)[:3, 3]
    return r


def _record(model: Model, i: int) -> np.ndarray:
    """The plan record of body i: its joint's kind, coordinates and placement."""
    core = model.core
    typ, parent, iq, iv = (int(x) for x in core.ints[i])
    f = core.floats[i]
    r = np.zeros(_PLAN_R)
    x, y, z = (float(a) for a in f[12:15])
    if typ == 1:  # revolute
        if y == 0.0 and z == 0.0:
            kind, r[1] = _K_RX, x
        elif x == 0.0 and z == 0.0:
            kind, r[1] = _K_RY, y
        elif x == 0.0 and y == 0.0:
            kind, r[1] = _K_RZ, z
        else:
            kind, r[1] = _K_REV, 1.0
    else:
        kind = {0: _K_FIXED, 2: _K_PRI, 3: _K_FREE}[typ]
    r[0], r[2], r[3], r[4], r[5] = kind, iq, iv, parent, i
    C = f[0:9]
    r[6] = 0.0 if np.array_equal(C, np.eye(3).reshape(9)) else 1.0
    r[7:16] = C
    r[16:19] = f[9:12]
    r[19:22] = f[12:15]
    return r


def _plan(records) -> np.ndarray:
    p = np.zeros(_PLAN_H + _PLAN_R * len(records))
    p[0] = len(records)
    for k, r in enumerate(records):
        p[_PLAN_H + _PLAN_R * k:_PLAN_H + _PLAN_R * (k + 1)] = r
    p.flags.writeable = True
    return p


def model_plan(model: Model) -> np.ndarray:
    """The plan of every body in body order (forward kinematics)."""
    p = _plan([_record(model, i) for i in range(model.nbodies)])
    p[1] = model.nv
    return p


def cache(model: Model) -> ModelCache:
    try:
        c = model.__dict__.get(_KEY)
    except AttributeError:
        c = None
    if c is None:
        if not isinstance(model, Model):
            raise InputError(f"model must be a robodyn Model, got {type(model).__name__}")
        c = ModelCache(model)
        model.__dict__[_KEY] = c
    return c


def raise_status(st: int, v_name: str = "v"):
    if st == 1:
        raise NonFiniteError("q contains NaN or infinity")
    if st == 2:
        raise NonFiniteError(f"{v_name} contains NaN or infinity")
    if st == 3:
        raise NotOnManifoldError("q: the floating-base quaternion is zero, or its entries are so "
                                 "large (≥ 1e150) that its norm overflows")
    raise RuntimeError(f"kinematics kernel returned status {st}")  # pragma: no cover


def batch_q(c: ModelCache, q) -> tuple[np.ndarray, tuple[int, ...]]:
    """Validated q as a C-contiguous, writable (B, nq) array and its batch shape (writable so
    that every batch shares one compiled signature)."""
    a, batch = as_batch(q, "q", c.qshape)
    if c.quat:
        check_base_quaternions(c.quat, a)
    return (a if a.flags.writeable else a.copy()), batch


def batch_qv(c: ModelCache, q, v, v_name: str = "v"):
    """q (B, nq) and v (B, nv) broadcast against each other, and the batch shape."""
    qa = as_array(q, "q", c.qshape)
    va = as_array(v, v_name, c.vshape)
    if c.quat:
        check_base_quaternions(c.quat, qa)
    shape = np.broadcast_shapes(qa.shape[:-1], va.shape[:-1])
    qb = np.ascontiguousarray(np.broadcast_to(qa, (*shape, c.nq)).reshape(-1, c.nq))
    vb = np.ascontiguousarray(np.broadcast_to(va, (*shape, c.nv)).reshape(-1, c.nv))
    return qb, vb, shape


def check_out(out, shape) -> np.ndarray:
    """``out`` if it is a writable C-contiguous float64 array of ``shape``, else ShapeError."""
    if not (type(out) is ND and out.dtype is F64 and out.shape == shape
            and _c_writable(out.flags)):
        raise ShapeError(f"out must be a writable C-contiguous float64 array of shape {shape}, "
                         f"got {getattr(out, 'shape', type(out).__name__)}")
    return out


def _c_writable(flags) -> bool:
    return flags.c_contiguous and flags.writeable


def copy_out(res: np.ndarray, out) -> np.ndarray:
    """Copy a computed ``res`` into ``out`` (same shape) and return it, or return ``res``."""
    if out is None:
        return res
    if not (isinstance(out, ND) and out.shape == res.shape and out.dtype == F64
            and out.flags.writeable):
        got = (f"a {'' if out.flags.writeable else 'read-only '}{out.dtype} array of shape "
               f"{out.shape}" if isinstance(out, ND) else type(out).__name__)
        raise ShapeError(f"out must be a writable float64 array of shape {res.shape}, "
                         f"got {got}")
    out[...] = res
    return out


def is_q(q, shape) -> bool:
    """True if q can go straight to a compiled entry point."""
    return type(q) is ND and q.dtype is F64 and q.shape == shape and q.flags.c_contiguous


class _Kernels:
    """Attribute access gives a kernel's callable: first its numba dispatcher (which
    compiles or loads from the cache), then, once called, its compiled entry point."""

    def __getattr__(self, name: str):
        core = importlib.import_module("robodyn.kinematics._core")
        disp = getattr(core, name)

        def first_call(*args):
            ep = _entry_point(name, disp, args)
            setattr(self, name, ep if ep is not None else disp)
            return (ep if ep is not None else disp)(*args)

        setattr(self, name, first_call)
        return first_call


_ANY_Q = {"fk_plan", "pose_plan", "jac_plan"}
"""Kernels whose single-call q (argument 1) is compiled for any strides (layout "A"), so
that the wrappers need not check ``q.flags.c_contiguous``."""


def _entry_point(name, disp, args):
    try:
        import numba

        sig = [numba.typeof(a) for a in args]
        if name in _ANY_Q:
            sig[1] = sig[1].copy(layout="A", readonly=False)
        disp.compile(tuple(sig))  # or load it from numba's cache
        return disp.overloads[tuple(sig)].entry_point
    except Exception:  # pragma: no cover - numba internals changed: use the dispatcher
        return None


K = _Kernels()
"""Single-call kernels (fast entry points; arguments must match exactly)."""


def entry(namespace: dict, var: str, name: str):
    """A stand-in for kernel ``name`` kept in ``namespace[var]`` (a module's globals): its
    first call loads the compiled entry point and puts it in ``namespace[var]``, so that
    the single-call wrappers call it with one global lookup."""

    def first(*args):
        res = getattr(K, name)(*args)
        namespace[var] = getattr(K, name)
        return res

    return first


class _Dispatchers:
    """The numba dispatchers themselves (safe for any argument types; used for batches)."""

    def __init__(self, module: str = "robodyn.kinematics._core"):
        self.__dict__["_module"] = module

    def __getattr__(self, name: str):
        disp = getattr(importlib.import_module(self._module), name)
        setattr(self, name, disp)
        return disp


D = _Dispatchers()
S = _Dispatchers("robodyn.kinematics._soa")
"""The structure-of-arrays batch kernels (``_soa``)."""


def _par_min() -> int:
    v = os.environ.get("ROBODYN_KINEMATICS_PARALLEL_MIN", "")
    try:
        return max(int(v), 1) if v.strip() else 1 << 62
    except ValueError:
        return 1 << 62


PAR_MIN = _par_min()
"""Batches of forward kinematics, frame poses and frame Jacobians with at least this many
configurations run the parallel (prange) kernels; below it the serial compiled loop runs.
Serial by default: on a shared 2-core machine the parallel region only paid on a quiet
machine and was several times slower than the serial loop when the other core was busy
(see ``docs/benchmarks.md``). Set ``ROBODYN_KINEMATICS_PARALLEL_MIN`` to opt in."""


_SERIAL = {"pose_plan": "pose_plan_batch", "jac_plan": "jac_plan_batch",
           "fk_plan": "fk_plan_batch"}
"""Serial batch kernels (structure of arrays, in ``_soa``) of the single-call kernels."""


def run_batch(name: str, *args):
    """Run the batch kernel ``name`` (args[1] is the (B, nq) q): serial or parallel."""
    if args[1].shape[0] >= PAR_MIN:
        return getattr(D, name + "_par")(*args)
    soa = _SERIAL.get(name)
    return getattr(S, soa)(*args) if soa else getattr(D, name)(*args)
