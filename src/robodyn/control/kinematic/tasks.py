"""Tasks as composable objects: each knows its error, Jacobian and drift, and turns them
into solver-agnostic rows.

A task i is the lecture's {J_i, w_i*}. At the velocity level it asks for
J q̇ = w_ref + K e (rows ``A = J``, ``b = w_ref + K e``); at the acceleration level for
J q̈ + J̇ q̇ = ẇ* with ẇ* = ẇ_ref + K_p e + K_d (w_ref − J q̇) (rows ``A = J``,
``b = ẇ* − J̇ q̇``). Limits add inequality rows ``G x ≤ h``. Solvers (the null-space
cascades of :mod:`robodyn.control.kinematic.priority`, or a QP later) only ever see
:class:`TaskRows` and :class:`Inequality` objects.

>>> import numpy as np
>>> import robodyn as rd
>>> m = rd.models.irb120()
>>> task = rd.PositionTask("ee", target=[0.4, 0.1, 0.5], gain=5.0)
>>> rows = task.velocity(m, np.zeros(6))
>>> rows.A.shape, rows.b.shape
((3, 6), (3,))
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from robodyn import spatial
from robodyn._checks import as_array
from robodyn._typing import FloatArray
from robodyn.errors import InputError, ShapeError

if TYPE_CHECKING:
    from robodyn.model.model import Model

__all__ = [
    "ComTask",
    "CustomTask",
    "FramePoseTask",
    "Inequality",
    "JointLimitTask",
    "OrientationTask",
    "PositionTask",
    "PostureTask",
    "Task",
    "TaskRows",
]


@dataclass(frozen=True)
class TaskRows:
    """Equality rows A x ≈ b (m, n) and (m,), with per-row weights (m,) for stacking.

    x is q̇ (velocity level) or q̈ (acceleration level).
    """

    A: np.ndarray
    b: np.ndarray
    weight: np.ndarray

    @property
    def dim(self) -> int:
        return self.A.shape[0]


@dataclass(frozen=True)
class Inequality:
    """Inequality rows G x ≤ h (m, n) and (m,)."""

    G: np.ndarray
    h: np.ndarray


def _gain(x, name: str) -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim > 1 or not np.isfinite(a).all() or (a < 0).any():
        raise InputError(f"{name} must be a number or a 1-D array of numbers >= 0, got {x!r}")
    return a


class Task:
    """Base class: subclasses define :meth:`error`, :meth:`jacobian` and :meth:`bias`.

    ``gain`` K (velocity level, 1/s), ``kp``, ``kd`` (acceleration level, 1/s², 1/s),
    ``weight`` (equal-priority stacking) are scalars or per-row arrays. ``w_ref`` and
    ``a_ref`` are feed-forward velocity and acceleration (default 0).
    """

    dim: int = 0

    def __init__(self, *, gain: ArrayLike = 1.0, kp: ArrayLike = 100.0, kd: ArrayLike = 20.0,
                 weight: ArrayLike = 1.0, name: str | None = None) -> None:
        self.gain = _gain(gain, "gain")
        self.kp = _gain(kp, "kp")
        self.kd = _gain(kd, "kd")
        self.weight = _gain(weight, "weight")
        self.name = name or type(self).__name__
        self.w_ref: np.ndarray | None = None
        self.a_ref: np.ndarray | None = None

    # -- what a task defines ------------------------------------------------------------
    def error(self, model: Model, q: ArrayLike) -> FloatArray:
        """e (m,): desired minus current, in the task's coordinates."""
        raise NotImplementedError

    def jacobian(self, model: Model, q: ArrayLike) -> FloatArray:
        """J (m, nv) with ẇ = J q̇ for the task's coordinates."""
        raise NotImplementedError

    def bias(self, model: Model, q: ArrayLike, v: ArrayLike) -> FloatArray:
        """J̇ q̇ (m,): the task acceleration at q̈ = 0."""
        raise NotImplementedError

    def inequalities(self, model: Model, q: ArrayLike, v: ArrayLike | None = None,
                     dt: float | None = None,
                     level: str = "velocity") -> Inequality | None:
        """Inequality rows for limits (None for a plain equality task)."""
        return None

    # -- rows for solvers ---------------------------------------------------------------
    def _weights(self, m: int) -> np.ndarray:
        return np.broadcast_to(self.weight, (m,)).astype(float)

    def velocity(self, model: Model, q: ArrayLike) -> TaskRows:
        """Rows of J q̇ = w_ref + K e."""
        J = self.jacobian(model, q)
        b = self.gain * self.error(model, q)
        if self.w_ref is not None:
            b = b + self.w_ref
        return TaskRows(J, b, self._weights(J.shape[0]))

    def acceleration(self, model: Model, q: ArrayLike, v: ArrayLike) -> TaskRows:
        """Rows of J q̈ = ẇ_ref + K_p e + K_d (w_ref − J q̇) − J̇ q̇."""
        J = self.jacobian(model, q)
        v = np.asarray(v, dtype=float)
        wref = 0.0 if self.w_ref is None else self.w_ref
        b = self.kp * self.error(model, q) + self.kd * (wref - J @ v) - self.bias(model, q, v)
        if self.a_ref is not None:
            b = b + self.a_ref
        return TaskRows(J, b, self._weights(J.shape[0]))

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name!r}>"


def _pose_arg(T, name="target") -> np.ndarray:
    T = as_array(T, name, (4, 4))
    if T.shape != (4, 4):
        raise ShapeError(f"{name} must have shape (4, 4), got {T.shape}")
    if not spatial.is_rotation_matrix(T[:3, :3], tol=1e-6):
        raise InputError(f"{name}: the rotation part is not a rotation matrix")
    return T


class FramePoseTask(Task):
    """Pose of a frame: e = (r* − r, Δφ) with C(Δφ) = C* Cᵀ (the course's rotation error),
    J = J_e0 (world-aligned, 6 × nv), J̇ q̇ = (r̈, ω̇) at q̈ = 0.

    ``set_target(T, twist=None, acceleration=None)`` sets T* (4, 4) and the feed-forward
    twist (v*, ω*) and its derivative.

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.irb120()
    >>> t = rd.FramePoseTask("ee", rd.frame_pose(m, np.zeros(6), "ee"))
    >>> float(np.abs(t.error(m, np.zeros(6))).max())
    0.0
    """

    dim = 6

    def __init__(self, frame: str | int, target: ArrayLike | None = None, **kw: Any) -> None:
        super().__init__(**kw)
        self.frame = frame
        self.target = np.eye(4) if target is None else _pose_arg(target)

    def set_target(self, T: ArrayLike, twist: ArrayLike | None = None,
                   acceleration: ArrayLike | None = None) -> None:
        self.target = _pose_arg(T)
        self.w_ref = None if twist is None else as_array(twist, "twist", (6,))
        self.a_ref = None if acceleration is None else as_array(acceleration, "acceleration",
                                                                 (6,))

    def error(self, model: Model, q: ArrayLike) -> FloatArray:
        from robodyn.kinematics import frame_pose

        T = frame_pose(model, q, self.frame)
        e = np.empty(6)
        e[:3] = self.target[:3, 3] - T[:3, 3]
        e[3:] = spatial.rotation_error(self.target[:3, :3], T[:3, :3], check=False)
        return e

    def jacobian(self, model: Model, q: ArrayLike) -> FloatArray:
        from robodyn.kinematics import frame_jacobian

        return frame_jacobian(model, q, self.frame)

    def bias(self, model: Model, q: ArrayLike, v: ArrayLike) -> FloatArray:
        from robodyn.kinematics import frame_acceleration_bias

        return frame_acceleration_bias(model, q, v, self.frame)


class PositionTask(Task):
    """Position of a frame (or of a ``point`` fixed on it, in frame coordinates):
    e = r* − r, J = J_P (3 × nv).

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.irb120()
    >>> rd.PositionTask("ee", [0.374, 0.0, 0.6]).error(m, np.zeros(6)).round(12) + 0.0
    array([ 0.  ,  0.  , -0.03])
    """

    dim = 3

    def __init__(self, frame: str | int, target: ArrayLike | None = None,
                 point: ArrayLike | None = None, **kw: Any) -> None:
        super().__init__(**kw)
        self.frame = frame
        self.point = None if point is None else as_array(point, "point", (3,))
        self.target = np.zeros(3) if target is None else as_array(target, "target", (3,))

    def set_target(self, r: ArrayLike, velocity: ArrayLike | None = None,
                   acceleration: ArrayLike | None = None) -> None:
        self.target = as_array(r, "target", (3,))
        self.w_ref = None if velocity is None else as_array(velocity, "velocity", (3,))
        self.a_ref = None if acceleration is None else as_array(acceleration, "acceleration",
                                                                 (3,))

    def _pos(self, model, q):
        from robodyn.kinematics import frame_pose

        T = frame_pose(model, q, self.frame)
        return T[:3, 3] if self.point is None else T[:3, 3] + T[:3, :3] @ self.point

    def error(self, model: Model, q: ArrayLike) -> FloatArray:
        return self.target - self._pos(model, q)

    def jacobian(self, model: Model, q: ArrayLike) -> FloatArray:
        from robodyn.kinematics import frame_jacobian

        return frame_jacobian(model, q, self.frame, point=self.point)[:3]

    def bias(self, model: Model, q: ArrayLike, v: ArrayLike) -> FloatArray:
        from robodyn.kinematics import frame_acceleration_bias

        return frame_acceleration_bias(model, q, v, self.frame, point=self.point)[:3]


class OrientationTask(Task):
    """Orientation of a frame.

    Geometric (``parameterization=None``, default): e = Δφ with C(Δφ) = C* Cᵀ and
    J = J_R (3 × nv). Analytic (``parameterization="zyx"`` or another Euler sequence):
    e = χ_R* − χ_R (angle differences wrapped to (−π, π]) and J = E_R⁻¹ J_R (the rotation
    rows of ``rd.analytic_jacobian``); ``w_ref`` is then χ̇_R*. The analytic form is for
    velocity-level control only.

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.irb120()
    >>> t = rd.OrientationTask("ee", rd.spatial.rotz(0.1))
    >>> t.error(m, np.zeros(6)).round(12) + 0.0
    array([0. , 0. , 0.1])
    """

    dim = 3

    def __init__(self, frame: str | int, target: ArrayLike | None = None,
                 parameterization: str | None = None, **kw: Any) -> None:
        super().__init__(**kw)
        if parameterization is not None and parameterization not in spatial.EULER_SEQUENCES:
            raise InputError(f"parameterization must be None (geometric) or an Euler sequence "
                             f"({', '.join(spatial.EULER_SEQUENCES)}), got {parameterization!r}")
        self.frame = frame
        self.parameterization = parameterization
        self.target = np.eye(3) if target is None else self._rot(target)

    @staticmethod
    def _rot(C):
        C = as_array(C, "target", (3, 3))
        if C.shape != (3, 3) or not spatial.is_rotation_matrix(C, tol=1e-6):
            raise InputError("target must be a (3, 3) rotation matrix")
        return C

    def set_target(self, C: ArrayLike, angular_velocity: ArrayLike | None = None,
                   angular_acceleration: ArrayLike | None = None) -> None:
        self.target = self._rot(C)
        self.w_ref = None if angular_velocity is None else as_array(angular_velocity,
                                                                    "angular_velocity", (3,))
        self.a_ref = None if angular_acceleration is None else as_array(
            angular_acceleration, "angular_acceleration", (3,))

    def error(self, model: Model, q: ArrayLike) -> FloatArray:
        from robodyn.kinematics import frame_pose

        C = frame_pose(model, q, self.frame)[:3, :3]
        if self.parameterization is None:
            return spatial.rotation_error(self.target, C, check=False)
        p = self.parameterization
        d = spatial.rotmat_to_euler(self.target, p) - spatial.rotmat_to_euler(C, p)
        return (d + np.pi) % (2 * np.pi) - np.pi

    def jacobian(self, model: Model, q: ArrayLike) -> FloatArray:
        from robodyn.kinematics import analytic_jacobian, frame_jacobian

        if self.parameterization is None:
            return frame_jacobian(model, q, self.frame)[3:]
        return analytic_jacobian(model, q, self.frame, self.parameterization)[3:]

    def bias(self, model: Model, q: ArrayLike, v: ArrayLike) -> FloatArray:
        from robodyn.kinematics import frame_acceleration_bias

        if self.parameterization is not None:
            raise InputError("the analytic orientation task is velocity-level only; "
                             "use parameterization=None for acceleration-level control")
        return frame_acceleration_bias(model, q, v, self.frame)[3:]


class ComTask(Task):
    """Centre of mass: e = r_S* − r_S, J = J_S (3 × nv), J̇_S q̇ = Σ m_i a_Si / M.

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.irb120()
    >>> rd.ComTask(rd.center_of_mass(m, np.zeros(6))).jacobian(m, np.zeros(6)).shape
    (3, 6)
    """

    dim = 3

    def __init__(self, target: ArrayLike | None = None, **kw: Any) -> None:
        super().__init__(**kw)
        self.target = np.zeros(3) if target is None else as_array(target, "target", (3,))

    def set_target(self, r: ArrayLike, velocity: ArrayLike | None = None,
                   acceleration: ArrayLike | None = None) -> None:
        self.target = as_array(r, "target", (3,))
        self.w_ref = None if velocity is None else as_array(velocity, "velocity", (3,))
        self.a_ref = None if acceleration is None else as_array(acceleration, "acceleration",
                                                                 (3,))

    def error(self, model: Model, q: ArrayLike) -> FloatArray:
        from robodyn.kinematics import center_of_mass

        return self.target - center_of_mass(model, q)

    def jacobian(self, model: Model, q: ArrayLike) -> FloatArray:
        from robodyn.kinematics import com_jacobian

        return com_jacobian(model, q)

    def bias(self, model: Model, q: ArrayLike, v: ArrayLike) -> FloatArray:
        from robodyn.kinematics import frame_acceleration_bias

        out = np.zeros(3)
        for b in model.bodies:
            mass = b.inertia.mass
            if mass > 0:
                out += mass * frame_acceleration_bias(model, q, v, b.name,
                                                      point=b.inertia.com)[:3]
        return out / model.total_mass


class PostureTask(Task):
    """Joint posture: e = q* ⊖ q (``rd.difference(model, q, q*)``, nv), J = I (or the rows
    of the selected ``joints``), J̇ q̇ = 0.

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.irb120()
    >>> t = rd.PostureTask(np.full(6, 0.1), joints=["joint2"])
    >>> t.error(m, np.zeros(6)), t.jacobian(m, np.zeros(6))
    (array([0.1]), array([[0., 1., 0., 0., 0., 0.]]))
    """

    def __init__(self, target: ArrayLike | None = None, joints: Sequence[str | int] | None = None,
                 **kw: Any) -> None:
        super().__init__(**kw)
        self.target = None if target is None else as_array(target, "target", (None,))
        self.joints = None if joints is None else tuple(joints)

    def set_target(self, q: ArrayLike, velocity: ArrayLike | None = None,
                   acceleration: ArrayLike | None = None) -> None:
        self.target = as_array(q, "target", (None,))
        self.w_ref = None if velocity is None else as_array(velocity, "velocity", (None,))
        self.a_ref = None if acceleration is None else as_array(acceleration, "acceleration",
                                                                 (None,))

    def _prep(self, model):
        """(rows (m,), J (m, nv), q indices of the rows or None if a row is a free joint's)."""
        c = self.__dict__.get("_prep_cache")
        if c is not None and c[0] is model:
            return c[1]
        if self.joints is None:
            rows = np.arange(model.nv)
        else:
            rows = np.concatenate([np.arange(model.nv)[model.v_slice(j)] for j in self.joints])
        vq = {}
        for b in model.bodies:
            j = b.joint
            if j.nq == 1 and j.nv == 1:
                vq[model.v_slice(j.name).start] = model.q_slice(j.name).start
        qidx = np.array([vq[r] for r in rows]) if all(r in vq for r in rows) else None
        out = (rows, np.eye(model.nv)[rows], qidx)
        self.__dict__["_prep_cache"] = (model, out)
        return out

    def _rows(self, model) -> np.ndarray:
        return self._prep(model)[0]

    def error(self, model: Model, q: ArrayLike) -> FloatArray:
        from robodyn.model import difference

        target = model.neutral() if self.target is None else self.target
        rows, _, qidx = self._prep(model)
        if qidx is not None and np.shape(q) == (model.nq,) and target.shape == (model.nq,):
            return target[qidx] - np.asarray(q, dtype=float)[qidx]
        return difference(model, q, target)[rows]

    def jacobian(self, model: Model, q: ArrayLike) -> FloatArray:
        return self._prep(model)[1].copy()

    def bias(self, model: Model, q: ArrayLike, v: ArrayLike) -> FloatArray:
        return np.zeros(len(self._prep(model)[0]))


class JointLimitTask(Task):
    """Joint position limits (one-coordinate joints with finite limits).

    As inequalities (for a QP), velocity level: −k (q − q_min) ≤ q̇ ≤ k (q_max − q);
    acceleration level (step ``dt``): q + q̇ dt + ½ q̈ dt² within the limits. As equality
    rows (for the null-space cascades) only joints closer than ``margin`` (a fraction of
    their range) to a limit are active, with e the distance back to the margin
    (row count varies with q).

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.irb120()
    >>> t = rd.JointLimitTask(gain=10.0)
    >>> t.inequalities(m, np.zeros(6)).G.shape
    (12, 6)
    >>> t.velocity(m, np.zeros(6)).dim          # far from every limit: no active rows
    0
    """

    def __init__(self, margin: float = 0.05, **kw: Any) -> None:
        super().__init__(**kw)
        self.margin = float(margin)

    @staticmethod
    def _limited(model):
        lo, hi = model.lower, model.upper
        return [(model.idx_q[i], model.idx_v[i]) for i, b in enumerate(model.bodies)
                if b.joint.nq == 1 and np.isfinite(lo[model.idx_q[i]])
                and np.isfinite(hi[model.idx_q[i]])]

    def _active(self, model, q):
        q = np.asarray(q, dtype=float)
        rows, errs = [], []
        for iq, iv in self._limited(model):
            lo, hi = model.lower[iq], model.upper[iq]
            d = self.margin * (hi - lo)
            if q[iq] < lo + d:
                rows.append(iv)
                errs.append(lo + d - q[iq])
            elif q[iq] > hi - d:
                rows.append(iv)
                errs.append(hi - d - q[iq])
        return np.array(rows, dtype=np.int64), np.array(errs, dtype=float)

    def error(self, model: Model, q: ArrayLike) -> FloatArray:
        return self._active(model, q)[1]

    def jacobian(self, model: Model, q: ArrayLike) -> FloatArray:
        return np.eye(model.nv)[self._active(model, q)[0]]

    def bias(self, model: Model, q: ArrayLike, v: ArrayLike) -> FloatArray:
        return np.zeros(len(self._active(model, q)[0]))

    def inequalities(self, model: Model, q: ArrayLike, v: ArrayLike | None = None,
                     dt: float | None = None, level: str = "velocity") -> Inequality:
        q = np.asarray(q, dtype=float)
        lim = self._limited(model)
        iq = np.array([a for a, _ in lim], dtype=np.int64)
        iv = np.array([b for _, b in lim], dtype=np.int64)
        n = len(lim)
        G = np.zeros((2 * n, model.nv))
        G[np.arange(n), iv] = 1.0
        G[n + np.arange(n), iv] = -1.0
        up, down = model.upper[iq] - q[iq], q[iq] - model.lower[iq]
        if level == "velocity":
            k = self.gain if dt is None else np.minimum(self.gain, 1.0 / float(dt))
            h = np.concatenate([k * up, k * down])
        elif level == "acceleration":
            if dt is None or v is None:
                raise InputError("acceleration-level limits need v and dt")
            dt = float(dt)
            vv = np.asarray(v, dtype=float)[iv]
            h = np.concatenate([2 * (up - vv * dt) / dt**2, 2 * (down + vv * dt) / dt**2])
        else:
            raise InputError(f"level must be 'velocity' or 'acceleration', got {level!r}")
        return Inequality(G, h)


class CustomTask(Task):
    """A user task from callables: ``error(model, q) -> e`` (m,),
    ``jacobian(model, q) -> J`` (m, nv) and optionally ``bias(model, q, v) -> J̇ q̇``.

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.irb120()
    >>> height = rd.CustomTask(lambda m, q: [0.5 - rd.frame_pose(m, q, "ee")[2, 3]],
    ...                        lambda m, q: rd.frame_jacobian(m, q, "ee")[2:3])
    >>> height.velocity(m, np.zeros(6)).A.shape
    (1, 6)
    """

    def __init__(self, error: Callable[..., ArrayLike], jacobian: Callable[..., ArrayLike],
                 bias: Callable[..., ArrayLike] | None = None, **kw: Any) -> None:
        super().__init__(**kw)
        self._error, self._jacobian, self._bias = error, jacobian, bias

    def error(self, model: Model, q: ArrayLike) -> FloatArray:
        return np.atleast_1d(np.asarray(self._error(model, q), dtype=float))

    def jacobian(self, model: Model, q: ArrayLike) -> FloatArray:
        return np.atleast_2d(np.asarray(self._jacobian(model, q), dtype=float))

    def bias(self, model: Model, q: ArrayLike, v: ArrayLike) -> FloatArray:
        if self._bias is None:
            return np.zeros(self.jacobian(model, q).shape[0])
        return np.atleast_1d(np.asarray(self._bias(model, q, v), dtype=float))
