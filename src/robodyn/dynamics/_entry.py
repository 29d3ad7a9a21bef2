"""Per-model cache, lazy type-fixed entry points into the kernels, and boundary checks.

Numba's dispatcher resolves argument types on every call (~0.1 µs per array).
Each kernel here is compiled once for one fixed signature and then called
through the compiled overload's ``entry_point``, which skips that resolution.
The entry point does not check types: the wrappers guarantee float64 arrays of
the right dimensions, so only validated arrays may reach it. :func:`lazy`
rebinds a module global to the entry point on the first call, so that the
wrappers' fast paths cost one global lookup.

Single calls pass (P, q, …, out, mode): P is the model's packed vector
(``_spatial.plan``), cached on the Model with its shapes; its scratch part is
the workspace. Batches pass flat C-contiguous arrays and a stride per input
(0 for an input shared by every state), then (B, number of chunks).
"""

from __future__ import annotations

import math
import os

import numba
import numpy as np
from numba import types

from robodyn._checks import check_base_quaternions, quaternion_starts, to_float
from robodyn.dynamics._spatial import plan
from robodyn.errors import InputError, NonFiniteError, NotOnManifoldError, ShapeError
from robodyn.model.model import Model

P1 = types.Array(types.float64, 1, "C")  # the plan, outputs, flat batch arrays
A1 = types.Array(types.float64, 1, "A")  # inputs: any layout (one compiled state function)
O2 = types.Array(types.float64, 2, "C")
I64 = types.int64

F8 = np.dtype(np.float64)
ND = np.ndarray
EMPTY = np.zeros(0)
PARALLEL_MIN = 256
"""Batches of at least this many states may run on all threads (see :func:`run_batch`)."""
PARALLEL = "auto"
"""``"auto"``: large batches go parallel only while a core is idle (load average below
cores − 1); ``"always"`` / ``"never"`` force the choice (tests, benchmarks)."""
CHUNK = 64
"""States per chunk of a parallel batch (at least two chunks per thread)."""
_KEY = "_robodyn_dynamics_cache"


class Cache:
    """Data derived once per Model for the dynamics kernels (the Model itself is immutable)."""

    __slots__ = ("P", "fs", "ms", "nb", "nq", "nv", "qs", "quat", "vs")

    def __init__(self, model: Model):
        self.P = plan(model)
        self.nb, self.nq, self.nv = model.nbodies, model.nq, model.nv
        self.qs, self.vs = (self.nq,), (self.nv,)
        self.ms, self.fs = (self.nv, self.nv), (self.nb, 6)
        self.quat = quaternion_starts(model)  # floating-base ξ in q, checked before kernels


def cache(model) -> Cache:
    """The model's dynamics cache (built on first use)."""
    try:
        return model.__dict__[_KEY]
    except (KeyError, AttributeError, TypeError):
        pass
    if not isinstance(model, Model):
        raise InputError(f"model must be a robodyn Model, got {type(model).__name__}")
    c = Cache(model)
    model.__dict__[_KEY] = c
    return c


def lazy(namespace: dict, name: str, disp, *argtypes):
    """A stub for ``namespace[name]`` that compiles ``disp`` for ``argtypes`` (or loads it
    from numba's cache) on its first call and rebinds the name to the entry point."""
    sig = tuple(argtypes)

    def first_call(*args):
        disp.compile(sig)
        ep = disp.overloads[sig].entry_point
        namespace[name] = ep
        return ep(*args)

    first_call.__name__ = name
    return first_call


def raise_status(status: int, names: tuple[str, ...]) -> None:
    """Turn a kernel status code into the error naming the argument (names: q, v, a, f_ext)."""
    if status in (1, 2, 3, 4):
        raise NonFiniteError(f"{names[status - 1]} contains NaN or infinity")
    if status == 5:
        raise NotOnManifoldError("q: a floating-base quaternion has zero norm, or entries so "
                                 "large (≥ 1e150) that its norm overflows")
    if status == 7:
        raise NonFiniteError("the result overflowed: the inputs (v, a, tau) are too large "
                             "for float64 arithmetic")
    if status == 6:
        raise InputError("the mass matrix is not positive definite at this configuration "
                         "(massless subtree without armature?)")
    raise InputError(f"dynamics kernel failed with status {status}")


def arr(x, name: str, tail: tuple[int, ...], quat: tuple[int, ...] = ()) -> np.ndarray:
    """x as a float64 array with trailing dims ``tail`` (finiteness is checked in the kernel);
    ``quat``: the floating-base quaternions of a q, checked for overflow."""
    if not (type(x) is ND and x.dtype is F8):
        x = to_float(x, name)
    k = len(tail)
    if x.ndim < k or x.shape[x.ndim - k :] != tail:
        want = ", ".join(map(str, tail))
        raise ShapeError(f"{name} must have shape (..., {want}), got {x.shape}")
    if quat:
        check_base_quaternions(quat, x)
    return x


def overflow_check(out: np.ndarray) -> np.ndarray:
    """``out``, or NonFiniteError when finite inputs overflowed inside a kernel (velocities or
    accelerations near 1e150 and beyond): a NaN or ∞ result is never returned silently."""
    s = sum(out.tolist()) if out.ndim == 1 else float(out.sum())
    if s - s != 0.0:  # NaN once any entry is NaN or ±∞
        raise NonFiniteError("the result overflowed: the inputs (v, a, tau) are too large "
                             "for float64 arithmetic")
    return out


def flatten(items: list[tuple[np.ndarray, str, tuple[int, ...]]]):
    """Broadcast the leading dims of validated arrays.

    Returns (batch_shape, B, [(flat, stride), …]): each array as a flat C-contiguous
    float64 vector, state k's row at ``k * stride``; stride 0 for an array without batch
    dims of its own (it is not copied B times).
    """
    shapes = [a.shape[: a.ndim - len(t)] for a, _, t in items]
    try:
        bshape = np.broadcast_shapes(*shapes)
    except ValueError:
        desc = ", ".join(f"{n} {a.shape}" for a, n, _ in items)
        raise ShapeError(f"leading (batch) dimensions do not broadcast: {desc}") from None
    B = math.prod(bshape)
    if B == 0:  # no state reaches the kernel, which checks finiteness: check here
        for a, name, _ in items:
            if not np.isfinite(a).all():
                raise NonFiniteError(f"{name} contains NaN or infinity")
    out = []
    for (a, _, t), s in zip(items, shapes):
        n = math.prod(t)
        if math.prod(s) == 1:
            out.append((np.ascontiguousarray(a).reshape(n), 0))
        elif s == bshape:
            out.append((np.ascontiguousarray(a).reshape(B * n), n))
        else:
            out.append((np.ascontiguousarray(np.broadcast_to(a, (*bshape, *t))).reshape(B * n),
                        n))
    return bshape, B, out


def _idle_core() -> bool:
    try:
        return os.getloadavg()[0] < (os.cpu_count() or 1) - 1
    except (AttributeError, OSError):  # pragma: no cover - no load average (Windows)
        return True


BLOCK_THREADS = 4
"""``"auto"`` runs a batch that has a serial block kernel (RNEA, b, g, CRBA, ABA, M⁻¹) in
parallel only with at least this many threads: the block kernels are 1.6–3.5× the
per-state kernels that the parallel path runs, so on two threads serial is faster."""


def parallel(B: int, block: bool = False) -> bool:
    """Whether a batch of B states runs on all threads (else serially). ``block``: the
    operation has a serial block kernel (see :data:`BLOCK_THREADS`)."""
    n = numba.get_num_threads()
    if PARALLEL == "auto" and block and n < BLOCK_THREADS:
        return False
    return ((PARALLEL == "always" or (PARALLEL == "auto" and _idle_core()))
            and B >= PARALLEL_MIN and n > 1)


def run_batch(many, many_par, B: int, *args) -> int:
    """Run B states: serially, or in chunks of ``CHUNK`` states on every thread when B is
    large and a core is free (chunks handed out dynamically).

    On a busy machine a parallel region waits for a worker thread that has lost its core:
    with OpenMP's default (spinning) wait policy and other jobs on both cores of the
    benchmark machine, every parallel batch took ≈ 16 ms whatever its size (1.6 µs per
    Panda state against 0.27 µs serially), hence the load check.
    """
    if parallel(B):
        nc = max(2, B // CHUNK)
        old = numba.set_parallel_chunksize(1)
        try:
            return many_par(*args, B, nc)
        finally:
            numba.set_parallel_chunksize(old)
    return many(*args, B, 1)
