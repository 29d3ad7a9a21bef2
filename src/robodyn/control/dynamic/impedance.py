"""Joint impedance control (joint PD), with or without gravity compensation.

The lecture's joint impedance controller, a virtual spring and damper per joint,

    τ = K_p (q* − q) + K_d (q̇* − q̇) [+ ĝ(q)]

Without compensation the robot settles where the spring carries the weight,
K_p (q* − q) = g(q): a static offset q* − q = K_p⁻¹ g(q). With it (ĝ from the
model, or from a perturbed ``model_estimate``) the offset vanishes when ĝ = g.

Exercise 2b's gains K_p = 10·diag(5000, 3000, 5, 1, 0.5, 0.01), K_d = 2·diag(same)
are stiff for a fixed-step simulation of the IRB 120: the fast poles are
≈ K_d,i / M_ii (≈ 10⁴ s⁻¹ at the shoulder), and a torque held over a step acts
like explicit Euler on the damping (stable for K_d,i dt / M_ii < 2). RK4 at 1 kHz
diverges; use dt ≤ 0.1 ms (as the tests do) or gentler gains.

>>> import numpy as np, robodyn as rd
>>> m = rd.models.planar_2r()
>>> ctrl = JointImpedance(m, kp=100.0, kd=20.0, q_des=[0.1, 0.0])
>>> ctrl(0.0, np.zeros(4)).round(3)                        # spring + gravity
array([29.62 ,  4.905])
"""

from __future__ import annotations

import numpy as np

from robodyn._typing import ArrayLike, FloatArray
from robodyn.control.dynamic import _kernels as _k
from robodyn.dynamics import gravity_forces
from robodyn.errors import InputError
from robodyn.model.model import Model

__all__ = ["JointImpedance"]


def _gain(k, n: int, name: str) -> np.ndarray:
    k = np.asarray(k, dtype=float)
    shape = k.shape
    if k.ndim == 2 and shape == (n, n):
        k = np.diag(k).copy()
    elif k.ndim == 0 or shape == (n,):
        k = np.broadcast_to(k, (n,)).copy()
    else:
        raise InputError(f"{name} must be a scalar, ({n},) or ({n}, {n}) diagonal, got {shape}")
    if not np.isfinite(k).all():
        raise InputError(f"{name} contains NaN or infinity")
    return k


def _fixed_base(model) -> int:
    if model.floating_base or model.nq != model.nv:
        raise InputError("the dynamic joint controllers need a fixed-base model with nq = nv")
    return model.nv


class JointImpedance:
    """τ = K_p (q* − q) + K_d (q̇* − q̇) + ĝ(q) (``gravity_compensation``) on all joints.

    ``kp``, ``kd``: scalars, (n,) or diagonal (n, n) gains; ``q_des`` (n,),
    ``v_des`` (default 0); ``model_estimate``: the model used for ĝ (default
    ``model``); ``rate`` [Hz] (None: every simulation step). The state is
    x = (q, v). Publishes ``signals["q_error"]``.
    """

    def __init__(self, model: Model, kp: ArrayLike, kd: ArrayLike, q_des: ArrayLike,
                 v_des: ArrayLike | None = None, *, gravity_compensation: bool = True,
                 model_estimate: Model | None = None, rate: float | None = None) -> None:
        n = _fixed_base(model)
        self.model, self.n = model, n
        self.model_hat = model if model_estimate is None else model_estimate
        self.kp, self.kd = _gain(kp, n, "kp"), _gain(kd, n, "kd")
        self.q_des = np.broadcast_to(np.asarray(q_des, dtype=float), (n,)).copy()
        self.v_des = np.zeros(n) if v_des is None else \
            np.broadcast_to(np.asarray(v_des, dtype=float), (n,)).copy()
        self.gravity_compensation = bool(gravity_compensation)
        self._zero = np.zeros(n)
        self.rate = rate
        self.reset()

    def reset(self) -> None:
        self.signals: dict = {}

    def torque(self, q: ArrayLike, v: ArrayLike) -> FloatArray:
        """The joint torques at (q, v)."""
        return self(0.0, np.concatenate([np.asarray(q, dtype=float).reshape(self.n),
                                         np.asarray(v, dtype=float).reshape(self.n)]))

    def __call__(self, t: float, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if x.shape != (2 * self.n,):
            raise InputError(f"x must have shape ({2 * self.n},) = (q, v), got {x.shape}")
        g = gravity_forces(self.model_hat, x[: self.n]) if self.gravity_compensation \
            else self._zero
        e, tau = np.empty(self.n), np.empty(self.n)
        _k.pd_torque(self.kp, self.kd, self.q_des, self.v_des, x, g, e, tau)
        self.signals = {"q_error": e}
        return tau
