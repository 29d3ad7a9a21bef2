"""Small systems with known solutions for the simulation tests."""

from __future__ import annotations

import numpy as np

from robodyn import spatial


class Oscillator:
    """q̈ = −ω² q (+ u): x(t) = (cos ωt, −ω sin ωt) from (1, 0); E = ½ v² + ½ ω² q²."""

    nx, nu, split = 2, 1, 1
    batched = True

    def __init__(self, omega: float = 1.0):
        self.omega = float(omega)

    def f(self, t, x, u):
        out = np.empty(x.shape)
        out[..., 0] = x[..., 1]
        out[..., 1] = -self.omega**2 * x[..., 0] + u[..., 0]
        return out

    def configuration_rate(self, t, x):
        return x[..., 1:].copy()

    def exact(self, t):
        w = self.omega
        return np.array([np.cos(w * t), -w * np.sin(w * t)])

    def energy(self, x):
        return 0.5 * x[..., 1] ** 2 + 0.5 * self.omega**2 * x[..., 0] ** 2


class RigidBody:
    """Torque-free rigid body: x = (ξ_IB (w, x, y, z), B_ω), Euler's equations
    Θ ω̇ = −ω × Θ ω; ξ̇ = ½ ξ ⊗ (0, ω), integrated on SO(3) (x ⊕ δ = ξ ⊗ exp(δ_θ))."""

    nx, ndx, nu, split = 7, 6, 0, 3

    def __init__(self, inertia=(1.0, 2.0, 3.0)):
        self.I = np.asarray(inertia, dtype=float)

    def f(self, t, x, u):
        w = x[4:]
        return np.concatenate([w, np.cross(self.I * w, w) / self.I])

    def configuration_rate(self, t, x):
        return x[4:].copy()

    def integrate(self, x, dx):
        xi = spatial.quat_multiply(x[:4], spatial.rotvec_to_quat(dx[:3]))
        return np.concatenate([xi / np.linalg.norm(xi), x[4:] + dx[3:]])

    def difference(self, x0, x1):
        rel = spatial.quat_multiply(spatial.quat_conjugate(x0[:4]), x1[:4])
        return np.concatenate([spatial.quat_to_rotvec(rel), x1[4:] - x0[4:]])

    def energy(self, x):
        w = x[..., 4:]
        return 0.5 * np.sum(self.I * w * w, axis=-1)

    def world_momentum(self, x):
        C = spatial.quat_to_rotmat(x[..., :4])
        return np.einsum("...ij,...j->...i", C, self.I * x[..., 4:])


ANYMAL_FEET = ["LF_FOOT", "LH_FOOT", "RF_FOOT", "RH_FOOT"]


def anymal_drop_state(model, radius: float = 0.02, height: float = 0.03) -> np.ndarray:
    """ANYmal C's q with bent legs, the lowest foot sphere ``height`` above the ground and
    the base rolled by 0.1 rad, so that the feet land one by one."""
    from robodyn.kinematics import frame_pose

    q = model.neutral()
    for leg, s in (("LF", 1), ("RF", 1), ("LH", -1), ("RH", -1)):
        q[model.q_slice(f"{leg}_HFE")] = 0.4 * s
        q[model.q_slice(f"{leg}_KFE")] = -0.8 * s
    lowest = min(frame_pose(model, q, f)[2, 3] for f in ANYMAL_FEET)
    q[2] = height - lowest + radius
    q[3:7] = [np.cos(0.05), np.sin(0.05), 0.0, 0.0]
    return q
