"""Numerical inverse kinematics: the summary's algorithm and a robust, compiled default.

``method="lm"`` (default): damped Levenberg–Marquardt steps
Δq = J̃ᵀ (J̃ J̃ᵀ + μ I)⁻¹ ẽ (J̃ = W J_e0, ẽ = W (r* − r, Δφ), C(Δφ) = C* Cᵀ) with adaptive
damping μ = λ (E + μ₀), E = ½ ‖ẽ‖²; steps that do not lower E are rejected and λ grows.
Joint limits hold during the iteration: joints resting on a limit and pushed outward are
taken out of the step (active set) and the new q is clipped to the box. An attempt that
stalls restarts from a random configuration within the limits.

``method="pinv"``: the lecture's Algorithm 1, q ← q + α J⁺ Δχ with the damped
pseudo-inverse (exercise 1c: α = 0.5, λ = 0.001, ≤ 100 iterations); limits are not
enforced during the iteration (revolute angles are wrapped into their limits by
multiples of 2π at the end, where possible).

Either way ``success`` means: within the tolerances *and* within the joint limits.

>>> import numpy as np
>>> import robodyn as rd
>>> m = rd.models.irb120()
>>> T = rd.frame_pose(m, np.array([0.3, 0.4, -0.2, 0.5, 0.6, -0.4]), "ee")
>>> res = rd.inverse_kinematics(m, "ee", T)
>>> bool(res.success), bool(np.allclose(rd.frame_pose(m, res.q, "ee"), T, atol=1e-6))
(True, True)
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from robodyn._checks import as_array
from robodyn._typing import Seed
from robodyn.errors import (
    ConvergenceError,
    InputError,
    NonFiniteError,
    NotOnManifoldError,
    ShapeError,
)
from robodyn.kinematics._base import _KEY as _KIN_KEY
from robodyn.kinematics._base import cache
from robodyn.model.model import Model

__all__ = ["IKResult", "inverse_kinematics"]

_MODES = {"pose": 0, "position": 1, "orientation": 2}
_METHODS = {"lm": 0, "pinv": 1}
_KEY = "_robodyn_ik_cache"
_STALL = 10  # an attempt must halve its cost every _STALL iterations or restart
_N_INFO = 6  # = _ik_core.N_INFO (success, iterations, restarts, |Δr|, |Δφ|, within limits)


@dataclass(frozen=True)
class IKResult:
    """Result of :func:`inverse_kinematics`; arrays carry the targets' batch shape.

    ``q`` (..., nq): the solution, or the closest configuration found (lowest weighted
    error) when ``success`` is False. ``success``: converged within the tolerances and
    within the joint limits. ``iterations``: over all attempts; ``restarts``: random
    restarts used; ``position_error`` |r* − r| [m] and ``rotation_error`` |Δφ| [rad] at
    ``q``; ``within_limits``.
    """

    q: np.ndarray
    success: np.ndarray | bool
    iterations: np.ndarray | int
    restarts: np.ndarray | int
    position_error: np.ndarray | float
    rotation_error: np.ndarray | float
    within_limits: np.ndarray | bool

    def __bool__(self) -> bool:
        return bool(np.all(self.success))


class _IKCache:
    """Per-model arrays the kernel takes (built once)."""

    def __init__(self, model):
        from robodyn.model.joint import JointType

        self.lo = np.ascontiguousarray(model.lower, dtype=float)
        self.hi = np.ascontiguousarray(model.upper, dtype=float)
        vq = -np.ones(model.nv, np.int64)
        rmask = np.zeros(model.nq, np.bool_)
        wrap = np.zeros(model.nq, np.bool_)
        for i, b in enumerate(model.bodies):
            if b.joint.nq == 1:
                iq = model.idx_q[i]
                vq[model.idx_v[i]] = iq
                rmask[iq] = bool(np.isfinite(self.lo[iq]) and np.isfinite(self.hi[iq]))
                wrap[iq] = b.joint.type == JointType.REVOLUTE
        # unbounded revolute joints restart uniformly in [-π, π]
        self.rlo = np.where(wrap & ~rmask, -np.pi, self.lo)
        self.rhi = np.where(wrap & ~rmask, np.pi, self.hi)
        self.rmask = rmask | (wrap & ~rmask)
        self.vq, self.wrap = vq, wrap
        self.nq = model.nq
        self.neutral = model.neutral()
        self.entry = None  # compiled entry point of solve_one, after its first call
        self.settings: dict = {}


def _ik_cache(model) -> _IKCache:
    c = model.__dict__.get(_KEY)
    if c is None:
        c = _IKCache(model)
        model.__dict__[_KEY] = c
    return c


def _core():
    return importlib.import_module("robodyn.control.kinematic._ik_core")


_F64 = np.dtype(np.float64)
_SEED = 0x5EED_1C0FFEE  # restart seed stream when rng is None (reproducible)
_ND = np.ndarray


def _targets(target, mode: str) -> tuple[np.ndarray, tuple[int, ...]]:
    """Targets as (N, 4, 4) world_T_frame* and the batch shape (values are checked by the
    kernel: finite, homogeneous, rotation in SO(3))."""
    t = as_array(target, "target", finite=False)
    if t.ndim >= 2 and t.shape[-2:] == (4, 4):
        batch = t.shape[:-2]
        T = np.ascontiguousarray(t.reshape(-1, 4, 4))
    elif mode == "position" and t.ndim >= 1 and t.shape[-1] == 3:
        batch = t.shape[:-1]
        T = np.broadcast_to(np.eye(4), (*batch, 4, 4)).reshape(-1, 4, 4).copy()
        T[:, :3, 3] = t.reshape(-1, 3)
    elif mode == "orientation" and t.ndim >= 2 and t.shape[-2:] == (3, 3):
        batch = t.shape[:-2]
        T = np.broadcast_to(np.eye(4), (*batch, 4, 4)).reshape(-1, 4, 4).copy()
        T[:, :3, :3] = t.reshape(-1, 3, 3)
    else:
        want = {"pose": "(..., 4, 4)", "position": "(..., 3) or (..., 4, 4)",
                "orientation": "(..., 3, 3) or (..., 4, 4)"}[mode]
        raise ShapeError(f"target for mode {mode!r} must have shape {want}, got {t.shape}")
    return T, batch


def _positive(x, name: str, integer: bool = False):
    try:
        v = int(x) if integer else float(x)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {x!r}") from None
    if not (v >= 0 and np.isfinite(v)) or (integer and v != x):
        raise InputError(f"{name} must be a finite {'integer' if integer else 'number'} >= 0, "
                         f"got {x!r}")
    return v


def _settings(ic: _IKCache, mode, tol_pos, tol_rot, max_iterations, restarts, method, damping,
              step, weights) -> tuple:
    """The kernel's scalar arguments (validated; cached per keyword set)."""
    key = (mode, tol_pos, tol_rot, max_iterations, restarts, method, damping, step)
    if weights is None:
        args = ic.settings.get(key)
        if args is not None:
            return args
    if mode not in _MODES:
        raise InputError(f"mode must be one of {', '.join(_MODES)}; got {mode!r}")
    if method not in _METHODS:
        raise InputError(f"method must be one of {', '.join(_METHODS)}; got {method!r}")
    lm = method == "lm"
    max_it = _positive((50 if lm else 100) if max_iterations is None else max_iterations,
                       "max_iterations", True)
    n_restart = _positive((50 if lm else 0) if restarts is None else restarts, "restarts", True)
    mu0 = _positive(1e-3 if damping is None else damping, "damping")
    tp, tr = _positive(tol_pos, "tol_pos"), _positive(tol_rot, "tol_rot")
    step = _positive(step, "step")
    w = np.ones(6) if weights is None else as_array(weights, "weights", (6,))
    if w.shape != (6,) or (w < 0).any():
        raise InputError(f"weights must be 6 numbers >= 0, got {weights!r}")
    w = np.sqrt(w)
    if mode == "position":
        w[3:] = 0.0
    elif mode == "orientation":
        w[:3] = 0.0
    args = (ic.lo, ic.hi, ic.rlo, ic.rhi, ic.vq, ic.rmask, ic.wrap,
            np.ascontiguousarray(w, dtype=float), _MODES[mode], tp, tr, max_it, n_restart,
            _METHODS[method], step, mu0, _STALL)
    if weights is None:
        ic.settings[key] = args
    return args


_STATUS = {1: (NonFiniteError, "q0 contains NaN or infinity"),
           2: (NonFiniteError, "target contains NaN or infinity"),
           3: (NotOnManifoldError, "target: the last row of a homogeneous transform must be "
                                   "(0, 0, 0, 1)"),
           4: (NotOnManifoldError, "target: the rotation part is not a rotation matrix "
                                   "(|CᵀC − I| > 1e-6 or det C <= 0)")}


def _check_empty_batch(T: np.ndarray, q0: np.ndarray) -> None:
    """The kernel's checks (statuses 1–4) for arguments of an empty batch."""
    from robodyn.spatial._common import rotmat_arg

    if not np.isfinite(q0).all():
        _raise(1)
    if not np.isfinite(T).all():
        _raise(2)
    if T.size and not (T[:, 3, :] == (0.0, 0.0, 0.0, 1.0)).all():
        _raise(3)
    try:
        rotmat_arg(T[:, :3, :3], "target")
    except NotOnManifoldError:
        _raise(4)


def _raise(st: int):
    cls, msg = _STATUS[int(st)]
    raise cls(msg)


def inverse_kinematics(model: Model, frame: str | int, target: ArrayLike,
                       q0: ArrayLike | None = None,
                       *, mode: str = "pose", tol_pos: float = 1e-6, tol_rot: float = 1e-6,
                       max_iterations: int | None = None, restarts: int | None = None,
                       rng: Seed | None = None, method: str = "lm", damping: float | None = None,
                       step: float = 0.5, weights: ArrayLike | None = None,
                       raise_on_failure: bool = False) -> IKResult:
    """q with frame pose ≈ ``target`` (world_T_frame*), within the joint limits.

    ``target``: (..., 4, 4) poses, or for ``mode="position"`` (..., 3) positions, for
    ``mode="orientation"`` (..., 3, 3) rotations; a batch is solved in one compiled,
    parallel call. ``q0`` (nq,) or (..., nq) broadcast against the targets (default: the
    neutral configuration). ``mode``: "pose" (6 rows), "position" (J_P rows) or
    "orientation" (J_R rows). Converged when |r* − r| ≤ ``tol_pos`` [m] and |Δφ| ≤
    ``tol_rot`` [rad] (the ones the mode controls).

    ``method``: "lm" (robust default: adaptive LM, limits respected during the iteration,
    random restarts) or "pinv" (the summary's algorithm with the damped pseudo-inverse,
    ``step`` α). ``max_iterations`` per attempt (default 50 for "lm", 100 for "pinv");
    ``restarts``: random restarts within the limits (default 50 for "lm", 0 for "pinv");
    ``rng``: seed or ``np.random.Generator`` for the restarts (None: a fixed seed, so
    results are reproducible). ``damping``: μ₀ of the LM damping (default 1e-3) or λ of
    the damped pseudo-inverse (default 1e-3). ``weights`` (6,): row weights W of (Δr, Δφ)
    (default 1; the mode zeroes the uncontrolled rows).

    Returns an :class:`IKResult`; with ``raise_on_failure=True`` a failure raises
    :class:`~robodyn.errors.ConvergenceError` (its ``result`` attribute holds the
    closest configuration).

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.panda()
    >>> Q = m.random_configuration(np.random.default_rng(1), size=8)
    >>> res = rd.inverse_kinematics(m, "ee", rd.frame_pose(m, Q, "ee"))
    >>> res.q.shape, bool(res.success.all())
    ((8, 7), True)
    >>> far = rd.inverse_kinematics(m, "ee", [2.0, 0.0, 0.5], mode="position", restarts=2)
    >>> bool(far.success), bool(far.position_error > 0.9)   # out of reach: the closest pose
    (False, True)
    """
    c = model.__dict__.get(_KIN_KEY) if isinstance(model, Model) else None
    if c is None:
        c = cache(model)
    fs = c.spec(frame)
    ic = model.__dict__.get(_KEY)
    if ic is None:
        ic = _ik_cache(model)
    args = _settings(ic, mode, tol_pos, tol_rot, max_iterations, restarts, method, damping,
                     step, weights)
    nq = c.nq
    if (type(target) is _ND and target.dtype is _F64 and target.shape == (4, 4)
            and target.flags.c_contiguous and rng is None
            and (q0 is None or (type(q0) is _ND and q0.dtype is _F64 and q0.shape == (nq,)
                                and q0.flags.c_contiguous))):
        # fast path: one target, defaults for the seed; everything else is checked compiled
        q_out = np.empty(nq)
        info = np.empty(_N_INFO)
        call = (c.ints, c.floats, fs, target, ic.neutral if q0 is None else q0, *args,
                np.uint64(_SEED), q_out, info)
        entry = ic.entry
        if entry is None:
            k = _core()
            st = k.solve_one(*call)
            ic.entry = _entry(k.solve_one, call)
        else:
            st = entry(*call)
        if st:
            _raise(st)
        res = IKResult(q_out, bool(info[0]), int(info[1]), int(info[2]), float(info[3]),
                       float(info[4]), bool(info[5]))
    else:
        res = _solve_general(c, ic, fs, target, q0, args, rng, mode, nq)
    if raise_on_failure and not bool(np.all(res.success)):
        nfail = int(np.size(res.success) - np.count_nonzero(res.success))
        err = ConvergenceError(
            f"inverse kinematics of frame {frame!r} failed for {nfail} of "
            f"{np.size(res.success)} target(s) (mode {mode!r}, method {method!r}); worst "
            f"position error {np.max(res.position_error):.3g} m, rotation error "
            f"{np.max(res.rotation_error):.3g} rad, within limits: "
            f"{bool(np.all(res.within_limits))}")
        err.result = res
        raise err
    return res


def _solve_general(c, ic, fs, target, q0, args, rng, mode, nq) -> IKResult:
    k = _core()
    T, batch = _targets(target, mode)
    q0a = ic.neutral if q0 is None else as_array(q0, "q0", (nq,), finite=False)
    try:
        shape = np.broadcast_shapes(batch, q0a.shape[:-1])
    except ValueError:
        raise ShapeError(f"the batch dimensions of target {batch} and q0 {q0a.shape[:-1]} do "
                         "not broadcast") from None
    n = int(np.prod(shape))
    if n == 0:  # nothing reaches the kernel, which checks the values: check them here
        _check_empty_batch(T, q0a)
    if shape != batch:
        T = np.ascontiguousarray(np.broadcast_to(T.reshape(*batch, 4, 4),
                                                 (*shape, 4, 4)).reshape(-1, 4, 4))
    if rng is None:
        seeds = np.uint64(_SEED) + np.arange(max(n, 1), dtype=np.uint64)
    else:
        gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        seeds = gen.integers(1, 2**62, size=max(n, 1), dtype=np.int64).astype(np.uint64)
    Q0 = np.ascontiguousarray(np.broadcast_to(q0a, (*shape, nq)).reshape(-1, nq), dtype=float)
    q_out = np.empty((n, nq))
    info = np.empty((n, _N_INFO))
    if not shape:
        st = k.solve_one(c.ints, c.floats, fs, T[0], Q0[0], *args, seeds[0], q_out[0], info[0])
        if st:
            _raise(st)
        return IKResult(q_out[0], bool(info[0, 0]), int(info[0, 1]), int(info[0, 2]),
                        float(info[0, 3]), float(info[0, 4]), bool(info[0, 5]))
    if n:
        st = k.solve_batch(c.ints, c.floats, fs, T, Q0, *args, seeds[:n], q_out, info)
        if st:
            _raise(st)
    return IKResult(q_out.reshape(*shape, nq), info[:, 0].reshape(shape) > 0.5,
                    info[:, 1].reshape(shape).astype(np.int64),
                    info[:, 2].reshape(shape).astype(np.int64), info[:, 3].reshape(shape),
                    info[:, 4].reshape(shape), info[:, 5].reshape(shape) > 0.5)


def _entry(disp, args):
    try:
        import numba

        return disp.overloads[tuple(numba.typeof(a) for a in args)].entry_point
    except Exception:  # pragma: no cover - numba internals changed: keep the dispatcher
        return None
