"""Configurations on the model's manifold: neutral, random, integrate, difference.

For a floating base the quaternion part is integrated on the group:
ξ(t + dt) = ξ ⊗ exp(B_ω dt) and the position with the world-frame velocity,
r(t + dt) = r + I_v dt.
"""

from __future__ import annotations

import math

import numpy as np

from robodyn import spatial
from robodyn._checks import as_array
from robodyn._typing import ArrayLike, FloatArray, Seed, Shape
from robodyn.errors import InputError, NonFiniteError, ShapeError
from robodyn.model.joint import JointType
from robodyn.model.model import Model

__all__ = ["difference", "integrate", "neutral", "random_configuration"]

_HUGE = 1e10


def _free_slices(model: Model):
    for i, b in enumerate(model.bodies):
        if b.joint.type == JointType.FREE:
            yield model.idx_q[i], model.idx_v[i]


def _scalar_mask(model: Model) -> tuple[np.ndarray, np.ndarray]:
    """Index arrays (q indices, v indices) of the one-coordinate joints."""
    qi, vi = [], []
    for i, b in enumerate(model.bodies):
        if b.joint.nq == 1:
            qi.append(model.idx_q[i])
            vi.append(model.idx_v[i])
    return np.array(qi, dtype=np.int64), np.array(vi, dtype=np.int64)


def neutral(model: Model) -> FloatArray:
    """q with every joint at 0 (clipped into its limits) and identity base orientation."""
    q = np.clip(np.zeros(model.nq), model.lower, model.upper)
    for iq, _ in _free_slices(model):
        q[iq : iq + 7] = (0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)
    return q


def random_configuration(model: Model, rng: Seed | None = None,
                         size: Shape | None = None) -> FloatArray:
    """Random q, shape ``(*size, nq)``: uniform within finite limits, [-π, π] for
    unbounded revolute joints, [-1, 1] m for unbounded prismatic ones and base
    positions, and a uniformly random base orientation."""
    rng = np.random.default_rng(rng)
    shape = () if size is None else ((size,) if np.isscalar(size) else tuple(size))
    lo = model.lower.copy()
    hi = model.upper.copy()
    # files often write "no limit" as a huge finite number (e.g. ±DBL_MAX): treat as unbounded
    lo[lo < -_HUGE] = -np.inf
    hi[hi > _HUGE] = np.inf
    for i, b in enumerate(model.bodies):
        if b.joint.nq == 1:
            k = model.idx_q[i]
            bound = np.pi if b.joint.type == JointType.REVOLUTE else 1.0
            lo[k] = max(lo[k], -bound) if np.isinf(lo[k]) else lo[k]
            hi[k] = min(hi[k], bound) if np.isinf(hi[k]) else hi[k]
    lo[~np.isfinite(lo)] = -1.0
    hi[~np.isfinite(hi)] = 1.0
    q = rng.uniform(lo, hi, size=(*shape, model.nq))
    for iq, _ in _free_slices(model):
        xi = rng.normal(size=(*shape, 4))
        xi /= np.linalg.norm(xi, axis=-1, keepdims=True)
        xi *= np.where(xi[..., :1] < 0, -1.0, 1.0)
        q[..., iq + 3 : iq + 7] = xi
    return q


def _batch(a: np.ndarray, na: str, b: np.ndarray, nb: str) -> tuple[int, ...]:
    """The broadcast batch shape of two arguments, or ShapeError naming both."""
    try:
        return np.broadcast_shapes(a.shape[:-1], b.shape[:-1])
    except ValueError:
        raise ShapeError(f"the batch dimensions of {na} {a.shape} and {nb} {b.shape} do not "
                         "broadcast") from None


def integrate(model: Model, q: ArrayLike, v: ArrayLike, dt: float = 1.0) -> FloatArray:
    """q ⊕ v·dt on the configuration manifold, batched over leading dims."""
    q = as_array(q, "q", (model.nq,))
    v = as_array(v, "v", (model.nv,))
    try:
        dt = float(dt)
    except (TypeError, ValueError):
        raise InputError(f"dt must be a real number, got {dt!r}") from None
    if not math.isfinite(dt):
        raise NonFiniteError(f"dt must be finite, got {dt!r}")
    shape = _batch(q, "q", v, "v")
    with np.errstate(over="ignore"):
        if not np.isfinite(v * dt).all():
            raise NonFiniteError(f"v * dt overflows (max |v| = {np.abs(v).max():.3g}, "
                                 f"dt = {dt:g})")
    out = np.array(np.broadcast_to(q, (*shape, model.nq)))
    v = np.broadcast_to(v, (*shape, model.nv))
    qi, vi = _scalar_mask(model)
    out[..., qi] += v[..., vi] * dt
    for iq, iv in _free_slices(model):
        out[..., iq : iq + 3] += v[..., iv : iv + 3] * dt
        dxi = spatial.rotvec_to_quat(v[..., iv + 3 : iv + 6] * dt)
        xi = spatial.quat_multiply(spatial.quat_normalize(out[..., iq + 3 : iq + 7]), dxi)
        xi /= np.linalg.norm(xi, axis=-1, keepdims=True)
        out[..., iq + 3 : iq + 7] = xi
    return out


def difference(model: Model, q0: ArrayLike, q1: ArrayLike) -> FloatArray:
    """v with integrate(q0, v, 1) = q1: joint differences, base Δr and log(ξ0⁻¹ ⊗ ξ1)."""
    q0 = as_array(q0, "q0", (model.nq,))
    q1 = as_array(q1, "q1", (model.nq,))
    shape = _batch(q0, "q0", q1, "q1")
    out = np.zeros((*shape, model.nv))
    qi, vi = _scalar_mask(model)
    out[..., vi] = q1[..., qi] - q0[..., qi]
    for iq, iv in _free_slices(model):
        out[..., iv : iv + 3] = q1[..., iq : iq + 3] - q0[..., iq : iq + 3]
        rel = spatial.quat_multiply(
            spatial.quat_conjugate(spatial.quat_normalize(q0[..., iq + 3 : iq + 7])),
            spatial.quat_normalize(q1[..., iq + 3 : iq + 7]))
        out[..., iv + 3 : iv + 6] = spatial.quat_to_rotvec(rel)
    return out
