"""Operational space control: the end-effector dynamics inverted, with a null-space posture.

From the end-effector dynamics Λ ẇ_e + μ + p = F_e (see
:func:`robodyn.dynamics.operational_space_dynamics`), the lecture's controller

    τ = Jᵀ (Λ ẇ_e* + μ + p) + Nᵀ τ0,    ẇ_e* = k_p e − k_d w

(regulation to a fixed target pose; w = J q̇) with e = [r* − r; Δφ] (the task
``rows``), N = I − J̄ J the dynamically consistent null-space
projector (J̄ = M⁻¹ Jᵀ Λ) and the posture torque
τ0 = K_p,0 (q0 − q) − K_d,0 q̇. With a perfect model the task accelerates exactly
as ẇ_e* (J q̈ + J̇ q̇ = ẇ_e*), and J M⁻¹ Nᵀ τ0 = 0: the posture never disturbs it.

>>> import numpy as np, robodyn as rd
>>> m = rd.models.irb120()
>>> q, v = np.array([0.1, 0.3, -0.2, 0.4, 0.6, 0.1]), np.linspace(-1, 1, 6)
>>> T = rd.frame_pose(m, q + 0.05, "ee")
>>> osc = OperationalSpaceControl(m, "ee", T, rows="position", q_posture=np.zeros(6))
>>> qdd = rd.aba(m, q, v, osc(0.0, np.r_[q, v]))
>>> J = rd.frame_jacobian(m, q, "ee")[:3]
>>> bool(np.allclose(J @ qdd + rd.frame_acceleration_bias(m, q, v, "ee")[:3],
...                  osc.signals["wdot_des"]))
True
"""

from __future__ import annotations

import numpy as np

from robodyn._typing import ArrayLike, FloatArray
from robodyn.control.dynamic import _kernels as _k
from robodyn.control.dynamic.impedance import _fixed_base, _gain
from robodyn.control.dynamic.inverse_dynamics import _pose
from robodyn.dynamics import mass_matrix, nonlinear_effects
from robodyn.dynamics.operational_space import dynamically_consistent_inverse
from robodyn.errors import InputError, SingularityError
from robodyn.kinematics import frame_acceleration_bias, frame_jacobian, frame_pose
from robodyn.model.model import Model

__all__ = ["OperationalSpaceControl", "dynamic_nullspace"]

_ROWS = {"pose": slice(0, 6), "position": slice(0, 3), "rotation": slice(3, 6)}


def dynamic_nullspace(M: ArrayLike, J: ArrayLike, damping: float = 0.0) -> FloatArray:
    """N = I − J̄ J (nv, nv), J̄ = M⁻¹ Jᵀ Λ: Nᵀ τ0 leaves the task acceleration unchanged.

    Uses :func:`robodyn.dynamics.operational_space.dynamically_consistent_inverse`.

    >>> import numpy as np
    >>> M, J = np.diag([1.0, 2.0]), np.array([[1.0, 1.0]])
    >>> N = dynamic_nullspace(M, J)
    >>> bool(np.allclose(J @ np.linalg.solve(M, N.T @ [3.0, -1.0]), 0.0))
    True
    """
    M, J = np.asarray(M, dtype=float), np.asarray(J, dtype=float)
    return np.eye(M.shape[0]) - dynamically_consistent_inverse(M, J, damping) @ J


class OperationalSpaceControl:
    """τ = Jᵀ (Λ ẇ_e* + μ + p) + Nᵀ τ0 for ``frame`` reaching ``T_des`` (4, 4).

    ``rows``: "pose" (6), "position" or "rotation" (3) task rows; ``kp``, ``kd``
    scalars or (m,); ``q_posture`` (n,) with ``kp_posture``, ``kd_posture`` gives
    τ0 = K_p,0 (q0 − q) − K_d,0 q̇ (default: τ0 = −K_d,0 q̇, pure null-space
    damping); ``damping`` λ regularizes Λ near singularities; ``model_estimate``
    is the model behind Λ, μ, p, M̂ (default ``model``). Publishes
    ``signals["task_error"]`` and ``signals["wdot_des"]``.
    """

    def __init__(self, model: Model, frame: str | int, T_des: ArrayLike, kp: ArrayLike = 10.0,
                 kd: ArrayLike = 6.0, *, rows: str = "pose",
                 q_posture: ArrayLike | None = None, kp_posture: ArrayLike = 1.0,
                 kd_posture: ArrayLike = 1.0, damping: float = 0.0,
                 model_estimate: Model | None = None, rate: float | None = None) -> None:
        self.n = n = _fixed_base(model)
        if rows not in _ROWS:
            raise InputError(f"rows must be one of {', '.join(_ROWS)}, got {rows!r}")
        self.model, self.frame, self.rows = model, frame, rows
        self.model_hat = model if model_estimate is None else model_estimate
        self.T_des = _pose(T_des)
        k = 6 if rows == "pose" else 3
        self._zero = np.zeros(k)
        self.kp, self.kd = _gain(kp, k, "kp"), _gain(kd, k, "kd")
        self.q_posture = None if q_posture is None else np.asarray(q_posture, dtype=float)
        self.kp_posture, self.kd_posture = _gain(kp_posture, n, "kp_posture"), \
            _gain(kd_posture, n, "kd_posture")
        self.damping = float(damping)
        self.rate = rate
        self.reset()

    def reset(self) -> None:
        self.signals: dict = {}

    def torque(self, q: ArrayLike, v: ArrayLike) -> FloatArray:
        q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
        m, sl = self.model_hat, _ROWS[self.rows]
        J = np.ascontiguousarray(frame_jacobian(m, q, self.frame)[sl])
        err = np.empty(6)
        _k.pose_error(self.T_des, frame_pose(self.model, q, self.frame), err)
        e = err[sl]
        wdot = self.kp * e - self.kd * (J @ v)
        # τ = Jᵀ (Λ ẇ* + μ + p) + Nᵀ τ0 with μ + p = Λ (J M⁻¹ (b + g) − J̇ q̇), in one
        # compiled call (small numpy/scipy solves cost more than the whole tick)
        r = wdot - frame_acceleration_bias(m, q, v, self.frame)[sl]
        null = J.shape[0] < self.n
        tau0 = -self.kd_posture * v
        if null and self.q_posture is not None:
            tau0 = tau0 + self.kp_posture * (self.q_posture - q)
        tau = np.empty(self.n)
        if _k.lambda_torque(mass_matrix(m, q), J, nonlinear_effects(m, q, v), r, self.damping,
                            self._zero, tau0, null, tau):
            raise SingularityError("Λ = (J M⁻¹ Jᵀ)⁻¹ is singular at this configuration (the "
                                   "task Jacobian lost rank); pass damping > 0")
        self.signals = {"task_error": e, "wdot_des": wdot}
        return tau

    def __call__(self, t: float, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        return self.torque(x[: self.n], x[self.n:])


