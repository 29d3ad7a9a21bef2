"""Input validation at the Python boundary (never inside compiled kernels)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from robodyn.errors import InputError, NonFiniteError, ShapeError

__all__ = ["as_array", "as_batch", "to_float"]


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
