"""Hybrid motion/force control: operational space control with selection matrices.

In contact, the end-effector dynamics gain the contact wrench F_c (the wrench the
end effector applies to the environment): F_c + Λ ẇ_e + μ + p = F_e. The lecture
splits the task space into motion and force directions with selection matrices
S_M and S_F = I − S_M and commands

    τ* = Jᵀ (Λ S_M ẇ_e* + S_F F_c* + μ + p),
    ẇ_e* = ẇ_ref + k_d (w_ref − w) + k_p [r* − r; Δφ].

S_M, S_F are given in the contact frame C (``contact_rotation``, its columns the
contact axes in world coordinates) and rotated to the world blockwise,
S = diag(C, C) S_C diag(C, C)ᵀ, as in the summary's rotated form; F_c* is given in
the contact frame too. With a perfect model the closed loop is
Λ (ẇ_e − S_M ẇ_e*) = S_F F_c* − F_c: without contact (F_c = 0) and F_c* = 0 the
task accelerates exactly as S_M ẇ_e*; in static contact the wall settles at
F_c = S_F F_c*. Optional force feedback with a measured contact wrench F_m
(world frame, the wrench applied to the environment) commands
F_c* + k_f (F_c* − F_m) in the force directions.

Exercise 2b's window cleaning: a wall normal to x, S_M = diag(0, 1, 1, 1, 1, 1),
10 N normal force, k_p = 50, k_d = 14 (see the tour's "control" chapter).

>>> import numpy as np, robodyn as rd
>>> m = rd.models.irb120()
>>> q, v = np.array([0.1, 0.3, -0.2, 0.4, 0.6, 0.1]), np.linspace(-1, 1, 6)
>>> S_M = np.diag([0.0, 1, 1, 1, 1, 1])
>>> ctrl = HybridForceMotionControl(m, "ee", rd.frame_pose(m, q + 0.05, "ee"),
...                                 np.zeros(6), S_M, 50.0, 14.0)
>>> qdd = rd.aba(m, q, v, ctrl(0.0, np.r_[q, v]))
>>> wdot = rd.frame_jacobian(m, q, "ee") @ qdd + rd.frame_acceleration_bias(m, q, v, "ee")
>>> bool(np.allclose(wdot, S_M @ ctrl.signals["wdot_des"]))
True
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from robodyn._typing import ArrayLike, FloatArray
from robodyn.control.dynamic import _kernels as _k
from robodyn.control.dynamic.impedance import _fixed_base, _gain
from robodyn.dynamics import mass_matrix, nonlinear_effects
from robodyn.errors import InputError, SingularityError
from robodyn.kinematics import frame_acceleration_bias, frame_jacobian, frame_pose
from robodyn.model.model import Model

__all__ = ["HybridForceMotionControl"]


def _rotation6(C) -> np.ndarray:
    C = np.asarray(C, dtype=float)
    if C.shape != (3, 3) or not np.allclose(C @ C.T, np.eye(3), atol=1e-8) \
            or np.linalg.det(C) < 0:
        raise InputError("contact_rotation must be a (3, 3) rotation matrix")
    R = np.zeros((6, 6))
    R[:3, :3] = R[3:, 3:] = C
    return R


def _selection(S) -> np.ndarray:
    S = np.asarray(S, dtype=float)
    if S.shape == (6,):
        S = np.diag(S)
    if S.shape != (6, 6):
        raise InputError(f"S_M must be (6,) (a diagonal) or (6, 6), got {S.shape}")
    if not (np.allclose(S, S.T, atol=1e-10) and np.allclose(S @ S, S, atol=1e-10)):
        raise InputError("S_M must be a symmetric projector (S_M S_M = S_M), e.g. a 0/1 "
                         "diagonal")
    return S


class HybridForceMotionControl:
    """τ = Jᵀ (Λ S_M ẇ* + S_F F* + μ + p) for ``frame`` in contact (see the module).

    ``T_des``: the desired pose (4, 4), or a callable ``t -> T`` or
    ``t -> (T, w_ref, ẇ_ref)`` (a trajectory; twists [v; ω] in the world);
    ``F_des`` (6,): the desired wrench on the environment, in the contact frame;
    ``S_M``: (6,) or (6, 6) motion selection in the contact frame (S_F = I − S_M);
    ``kp``, ``kd``: scalars or (6,); ``contact_rotation``: C (3, 3) of the contact
    frame (default identity: S_M, F_des in world axes); ``force_gain`` k_f of the
    force feedback, with ``F_measured`` given to :meth:`torque` or a
    ``force_sensor(t, q, v) -> F_m`` (6,) (world) for ``__call__``; ``damping``
    λ regularizes Λ = (J M⁻¹ Jᵀ + λ² I)⁻¹; ``model_estimate``: the model behind
    Λ, μ, p. Publishes ``signals``: ``pose_error`` (S_M [Δr; Δφ], contact frame),
    ``force_error`` (S_F (F* − F_m), contact frame; NaN without a measurement),
    ``force_command`` (world) and ``wdot_des``.
    """

    def __init__(self, model: Model, frame: str | int,
                 T_des: ArrayLike | Callable[[float], Any], F_des: ArrayLike, S_M: ArrayLike,
                 kp: ArrayLike = 50.0, kd: ArrayLike = 14.0, *,
                 contact_rotation: ArrayLike | None = None, force_gain: float = 0.0,
                 force_sensor: Callable[..., ArrayLike] | None = None,
                 damping: float = 0.0, model_estimate: Model | None = None,
                 rate: float | None = None) -> None:
        self.n = _fixed_base(model)
        self.model, self.frame = model, frame
        self.model_hat = model if model_estimate is None else model_estimate
        if callable(T_des):
            self.reference = T_des
            self.T_des = None
        else:
            T = np.asarray(T_des, dtype=float)
            if T.shape != (4, 4):
                raise InputError(f"T_des must be (4, 4) or a callable, got {T.shape}")
            self.T_des = T
            self.reference = lambda t: T
        F = np.asarray(F_des, dtype=float)
        if F.shape != (6,):
            raise InputError(f"F_des must be (6,) (force; moment), got {F.shape}")
        self.F_des = F
        self.S_M_c = _selection(S_M)
        self.R = _rotation6(np.eye(3) if contact_rotation is None else contact_rotation)
        self.S_M = self.R @ self.S_M_c @ self.R.T                    # world frame
        self.S_F = np.eye(6) - self.S_M
        self.F_des_world = self.R @ F
        self.kp, self.kd = _gain(kp, 6, "kp"), _gain(kd, 6, "kd")
        self.force_gain = float(force_gain)
        if self.force_gain < 0:
            raise InputError(f"force_gain must be non-negative, got {force_gain!r}")
        self.force_sensor = force_sensor
        self.damping = float(damping)
        self._zero_n = np.zeros(self.n)
        self.rate = rate
        self.reset()

    def reset(self) -> None:
        self.signals: dict = {}
        self._t = 0.0

    def _ref(self, t):
        r = self.reference(t)
        if isinstance(r, tuple | list):
            T, w, a = (np.asarray(x, dtype=float) for x in r)
        else:
            T, w, a = np.asarray(r, dtype=float), np.zeros(6), np.zeros(6)
        return T, w, a

    def torque(self, q: ArrayLike, v: ArrayLike, F_measured: ArrayLike | None = None, *,
               t: float | None = None) -> FloatArray:
        """The joint torques at (q, v); ``F_measured`` (6,) world wrench on the environment."""
        q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
        t = self._t if t is None else float(t)
        m = self.model_hat
        J = frame_jacobian(m, q, self.frame)
        T_ref, w_ref, a_ref = self._ref(t)
        e = np.empty(6)
        _k.pose_error(T_ref, frame_pose(self.model, q, self.frame), e)
        wdot = a_ref + self.kd * (w_ref - J @ v) + self.kp * e
        F_cmd = self.F_des_world
        if F_measured is not None:
            F_m = np.asarray(F_measured, dtype=float)
            df = self.F_des_world - F_m
            F_cmd = F_cmd + self.force_gain * df
            f_err = self.R.T @ (self.S_F @ df)
        else:
            f_err = np.full(6, np.nan)
        # τ = Jᵀ (Λ S_M ẇ* + S_F F* + μ + p), μ + p = Λ (J M⁻¹ (b + g) − J̇ q̇): one compiled call
        r = self.S_M @ wdot - frame_acceleration_bias(m, q, v, self.frame)
        f_cmd = self.S_F @ F_cmd
        tau = np.empty(self.n)
        if _k.lambda_torque(mass_matrix(m, q), J, nonlinear_effects(m, q, v), r, self.damping,
                            f_cmd, self._zero_n, False, tau):
            raise SingularityError("Λ is singular at this configuration; pass damping > 0")
        self.signals = {"pose_error": self.R.T @ (self.S_M @ e), "force_error": f_err,
                        "force_command": f_cmd, "wdot_des": wdot}
        return tau

    def __call__(self, t: float, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        q, v = x[: self.n], x[self.n:]
        self._t = float(t)
        F_m = None if self.force_sensor is None else self.force_sensor(t, q, v)
        return self.torque(q, v, F_m)
