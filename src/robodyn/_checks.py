"""Input validation at the Python boundary (never inside compiled kernels)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from robodyn.errors import InputError, NonFiniteError, NotOnManifoldError, ShapeError

__all__ = ["as_array", "as_batch", "check_base_quaternions", "quaternion_starts", "to_float"]

QUAT_HUGE = 1e150  # = spatial._common.QUAT_HUGE: beyond it |ξ|² overflows


def _fmt(tail: Sequence[int | None]) -> str:
    inner = ", ".join("n" if t is None else str(t) for t in tail)
    return f"(..., {inner})" if tail else "(...)"


def to_float(x, name: str) -> np.ndarray:
    """``x`` as a float64 array: numbers and booleans convert; complex values raise
    :class:`InputError` (never silently cut to their real part), text and other objects
    :class:`ShapeError`, both naming ``name``."""
    if type(x) is np.ndarray and x.dtype == np.float64:
        return x
    try:
        a = np.asarray(x)
        kind = a.dtype.kind
        if kind == "c":
            raise InputError(f"{name} must be real, got complex values ({a.dtype})")
        if kind not in "fiub":  # text, bytes, objects (which may still hold numbers)
            if kind in "USV":
                raise TypeError(f"{a.dtype} data")
            return np.asarray(a.astype(np.float64))
        return a.astype(np.float64, copy=False)
    except (TypeError, ValueError, OverflowError) as exc:
        if isinstance(exc, InputError):
            raise
        raise ShapeError(f"{name} must be a numeric array, got {type(x).__name__}") from exc


def as_array(x, name: str, tail: Sequence[int | None] = (), *, finite: bool = True) -> np.ndarray:
    """Return ``x`` as a float64 array whose trailing dimensions are ``tail``.

    ``None`` in ``tail`` accepts any length. Raises :class:`ShapeError` or
    :class:`NonFiniteError` naming ``name``.
    """
    a = to_float(x, name)
    k = len(tail)
    if a.ndim < k or any(t is not None and s != t for s, t in zip(a.shape[a.ndim - k :], tail)):
        raise ShapeError(f"{name} must have shape {_fmt(tail)}, got {a.shape}")
    if finite and not np.isfinite(a).all():
        raise NonFiniteError(f"{name} contains NaN or infinity")
    return a


def as_batch(x, name: str, tail: Sequence[int | None]) -> tuple[np.ndarray, tuple[int, ...]]:
    """Validate like :func:`as_array`, then flatten leading dims: returns (a2, batch_shape)."""
    a = as_array(x, name, tail)
    k = len(tail)
    batch = a.shape[: a.ndim - k]
    n = int(np.prod(batch, dtype=np.int64))  # explicit: reshape(-1, 0) is ambiguous
    return np.ascontiguousarray(a.reshape((n, *a.shape[a.ndim - k :]))), batch


def quaternion_starts(model) -> tuple[int, ...]:
    """Indices in q of the floating-base (free-joint) quaternions ξ = q[k : k + 4]."""
    return tuple(int(model.idx_q[i]) + 3 for i, b in enumerate(model.bodies)
                 if b.joint.nq == 7)


def check_base_quaternions(starts: tuple[int, ...], q: np.ndarray) -> None:
    """NotOnManifoldError when a floating-base quaternion of the float64 ``q`` (..., nq) has
    an entry of magnitude ≥ 1e150: the compiled kernels normalize ξ by |ξ|², which would
    overflow and make every result NaN. (NaN, ∞ and ξ = 0 the kernels report themselves.)"""
    for k in starts:
        if q.ndim == 1:
            w, x, y, z = q[k : k + 4].tolist()
            ok = not (abs(w) >= QUAT_HUGE or abs(x) >= QUAT_HUGE or abs(y) >= QUAT_HUGE
                      or abs(z) >= QUAT_HUGE)  # NaN passes: the kernels report it
        else:
            ok = not (np.abs(q[..., k : k + 4]) >= QUAT_HUGE).any()
        if not ok:
            raise NotOnManifoldError(f"q: the floating-base quaternion q[{k}:{k + 4}] has an "
                                     f"entry of magnitude ≥ {QUAT_HUGE:g}; normalize it")
