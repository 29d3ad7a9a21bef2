"""Inverse dynamics (computed torque) control, in joint space and in task space.

Joint space: with the model estimate (M̂, b̂, ĝ),

    τ = M̂(q) q̈_d + b̂(q, q̇) + ĝ(q),   q̈_d = q̈* + K_d (q̇* − q̇) + K_p (q* − q)

With a perfect model the closed loop is linear and decoupled: for e = q* − q,
ë + K_d ė + K_p e = 0 (critically damped at K_d = 2 √K_p).

Task space (end-effector pose): the desired task acceleration
ẇ_e* = k_p [r* − r; Δφ] − k_d w (a fixed target pose, w = J q̇), with Δφ = rotation_error(C*, C),
maps to joint accelerations q̈_d = J⁺ (ẇ_e* − J̇ q̇) (damped least squares), then
τ = M̂ q̈_d + b̂ + ĝ. The course's exercise uses k_p = 10, k_d = 6.

>>> import numpy as np, robodyn as rd
>>> m = rd.models.planar_2r()
>>> ctrl = JointInverseDynamics(m, kp=100.0, kd=20.0, q_des=[0.5, -0.3])
>>> q, v = np.array([0.1, 0.2]), np.array([0.3, -0.1])
>>> qdd = rd.aba(m, q, v, ctrl(0.0, np.r_[q, v]))
>>> e, ed = ctrl.q_des - q, -v
>>> bool(np.allclose(-qdd + 20.0 * ed + 100.0 * e, 0.0))       # ë + K_d ė + K_p e = 0
True
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from robodyn._typing import ArrayLike, FloatArray
from robodyn.control.dynamic import _kernels as _k
from robodyn.control.dynamic.impedance import _fixed_base, _gain
from robodyn.dynamics import mass_matrix, nonlinear_effects
from robodyn.errors import InputError, SingularityError
from robodyn.kinematics import frame_acceleration_bias, frame_jacobian, frame_pose
from robodyn.model.model import Model
from robodyn.spatial import rotation_error

__all__ = ["JointInverseDynamics", "TaskSpaceInverseDynamics", "pose_error"]


def _pose(T, name: str = "T_des") -> np.ndarray:
    T = np.ascontiguousarray(T, dtype=float)
    if T.shape != (4, 4) or not np.isfinite(T).all():
        raise InputError(f"{name} must be a finite (4, 4) homogeneous transform, got shape "
                         f"{T.shape}")
    return T


def pose_error(T_des: ArrayLike, T: ArrayLike) -> FloatArray:
    """[r* − r; Δφ] (6,) with Δφ = rotation_error(C*, C), world frame."""
    T_des, T = np.asarray(T_des, dtype=float), np.asarray(T, dtype=float)
    return np.r_[T_des[:3, 3] - T[:3, 3], rotation_error(T_des[:3, :3], T[:3, :3])]


class JointInverseDynamics:
    """τ = M̂ (q̈* + K_d (q̇* − q̇) + K_p (q* − q)) + b̂ + ĝ (fixed base, x = (q, v)).

    ``q_des`` (n,) or a callable ``t -> (q*, q̇*, q̈*)`` (a trajectory); ``v_des``
    and ``a_des`` (default 0) with a constant ``q_des``; ``model_estimate``: the
    model for M̂, b̂, ĝ (default ``model``; a perturbed copy for robustness
    studies). Publishes ``signals["q_error"]``.
    """

    def __init__(self, model: Model, kp: ArrayLike, kd: ArrayLike,
                 q_des: ArrayLike | Callable[[float], tuple[ArrayLike, ArrayLike, ArrayLike]],
                 v_des: ArrayLike | None = None, a_des: ArrayLike | None = None, *,
                 model_estimate: Model | None = None,
                 rate: float | None = None) -> None:
        n = _fixed_base(model)
        self.model, self.n = model, n
        self.model_hat = model if model_estimate is None else model_estimate
        self.kp, self.kd = _gain(kp, n, "kp"), _gain(kd, n, "kd")
        if callable(q_des):
            self.reference = q_des
            self.q_des = None
        else:
            const = tuple(np.zeros(n) if a is None else
                          np.broadcast_to(np.asarray(a, dtype=float), (n,)).copy()
                          for a in (q_des, v_des, a_des))
            self.reference = lambda t: const
            self.q_des = const[0]
        self.rate = rate
        self.reset()

    def reset(self) -> None:
        self.signals: dict = {}

    def torque(self, t: float, q: ArrayLike, v: ArrayLike) -> FloatArray:
        q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
        qs, vs, as_ = (np.asarray(a, dtype=float) for a in self.reference(t))
        e = qs - q
        qdd = as_ + self.kd * (vs - v) + self.kp * e
        self.signals = {"q_error": e}
        return mass_matrix(self.model_hat, q) @ qdd + nonlinear_effects(self.model_hat, q, v)

    def __call__(self, t: float, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        return self.torque(t, x[: self.n], x[self.n:])


class TaskSpaceInverseDynamics:
    """τ = M̂ J⁺(ẇ_e* − J̇ q̇) + b̂ + ĝ,  ẇ_e* = k_p [r* − r; Δφ] − k_d w (pose of ``frame``).

    ``T_des`` (4, 4) the desired pose (world); ``kp``, ``kd`` scalars or (6,);
    ``damping`` λ of the damped pseudo-inverse J⁺; ``posture_kd`` adds the
    null-space joint damping (I − J⁺ J)(−k q̇) for redundant arms.
    Publishes ``signals["pose_error"]`` ([Δr; Δφ]).
    """

    def __init__(self, model: Model, frame: str | int, T_des: ArrayLike, kp: ArrayLike = 10.0,
                 kd: ArrayLike = 6.0, *, damping: float = 1e-3,
                 posture_kd: float = 0.0, model_estimate: Model | None = None,
                 rate: float | None = None) -> None:
        self.n = _fixed_base(model)
        self.model, self.frame = model, frame
        self.model_hat = model if model_estimate is None else model_estimate
        self.T_des = _pose(T_des)
        self.kp, self.kd = _gain(kp, 6, "kp"), _gain(kd, 6, "kd")
        self.damping, self.posture_kd = float(damping), float(posture_kd)
        self.rate = rate
        self.reset()

    def reset(self) -> None:
        self.signals: dict = {}

    def torque(self, q: ArrayLike, v: ArrayLike) -> FloatArray:
        q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
        m, mh = self.model, self.model_hat
        J = frame_jacobian(m, q, self.frame)
        err = np.empty(6)
        _k.pose_error(self.T_des, frame_pose(m, q, self.frame), err)
        r = self.kp * err - self.kd * (J @ v) - frame_acceleration_bias(m, q, v, self.frame)
        tau = np.empty(self.n)
        if _k.pinv_torque(mass_matrix(mh, q), J, nonlinear_effects(mh, q, v), r, v,
                          self.damping, self.posture_kd, tau):
            raise SingularityError("J Jᵀ is singular at this configuration; pass damping > 0")
        self.signals = {"pose_error": err}
        return tau

    def __call__(self, t: float, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        return self.torque(x[: self.n], x[self.n:])
