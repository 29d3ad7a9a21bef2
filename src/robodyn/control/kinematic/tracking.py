"""Kinematic trajectory control: q̇ = J⁺ (ẇ* + K Δχ), integrated with Euler steps.

Geometric (default): position rows q̇ = J_P⁺ (v* + K_p (r* − r)), and for a pose the
rotation rows with ω* + K_R Δφ, C(Δφ) = C* Cᵀ (the summary's rotation error), J = J_e0.
Analytic: χ = (r, χ_R) in an Euler parameterization, q̇ = J_eA⁺ (χ̇* + K (χ* − χ)) with
χ̇*_R = E_R⁻¹ ω*. J⁺ is the damped pseudo-inverse (``damping`` λ), which keeps the motion
bounded at singularities and toward unreachable targets.

>>> import numpy as np
>>> import robodyn as rd
>>> m = rd.models.irb120()
>>> q0 = np.array([0.0, 0.5, 0.3, 0.0, 0.4, 0.0])
>>> r0 = rd.frame_pose(m, q0, "ee")[:3, 3]
>>> line = rd.LineTrajectory(r0, r0 + [0.0, 0.2, -0.1], speed=0.4)
>>> run = rd.track_trajectory(m, "ee", line, q0, dt=0.05, duration=1.5)
>>> bool(run.position_error[-1] < 1e-3)
True
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from robodyn import spatial
from robodyn._checks import as_array
from robodyn._typing import FloatArray
from robodyn.control.kinematic.pseudoinverse import damped_pinv
from robodyn.errors import InputError
from robodyn.model.model import Model

__all__ = ["KinematicController", "TrackingResult", "track_trajectory"]


@dataclass(frozen=True)
class TrackingResult:
    """A kinematic control run, sampled at ``t`` (K,): ``q`` (K, nq), ``qd`` (K, nv),
    desired and actual positions ``r_desired``, ``r`` (K, 3), ``position_error`` |r* − r|
    and ``rotation_error`` |Δφ| (K,) (zero in position mode)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    r_desired: np.ndarray
    r: np.ndarray
    position_error: np.ndarray
    rotation_error: np.ndarray


class _Constant:
    """A fixed target as a trajectory (zero feed-forward)."""

    def __init__(self, T: np.ndarray):
        self.T = T
        self.duration = 0.0

    def __call__(self, t):
        from robodyn.control.trajectories import PoseSample

        return PoseSample(self.T, np.zeros(6), np.zeros(6))


def _as_trajectory(target):
    if callable(target):
        return target
    a = as_array(target, "target")
    if a.shape == (3,):
        return _Constant(spatial.homogeneous(np.eye(3), a))
    if a.shape == (4, 4):
        return _Constant(a)
    raise InputError(f"target must be a trajectory, a position (3,) or a pose (4, 4), "
                     f"got shape {a.shape}")


class KinematicController:
    """The control law q̇ = J⁺ (ẇ* + K Δχ) for one frame, as an object: ``velocity(q, t)``.

    ``mode``: "position" (3 rows) or "pose" (6 rows). ``gain_position`` K_p and
    ``gain_rotation`` K_R [1/s]; ``damping`` λ of J⁺_λ = Jᵀ (J Jᵀ + λ² I)⁻¹;
    ``jacobian``: "geometric" (J_e0, rotation error Δφ) or "analytic" (J_eA, Euler
    ``parameterization``, error χ* − χ). ``target``: a trajectory (called with t, giving
    a PoseSample or Sample of positions), a position (3,) or a pose (4, 4).

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.irb120()
    >>> ctl = rd.KinematicController(m, "ee", [0.4, 0.1, 0.5], gain_position=5.0)
    >>> ctl.velocity(np.array([0.0, 0.5, 0.3, 0.0, 0.4, 0.0]), 0.0).shape
    (6,)
    """

    def __init__(self, model: Model, frame: str | int, target: ArrayLike | Callable[[float], Any],
                 *, mode: str = "position",
                 gain_position: float = 5.0, gain_rotation: float = 5.0, damping: float = 0.1,
                 jacobian: str = "geometric", parameterization: str = "zyx") -> None:
        if mode not in ("position", "pose"):
            raise InputError(f"mode must be 'position' or 'pose', got {mode!r}")
        if jacobian not in ("geometric", "analytic"):
            raise InputError(f"jacobian must be 'geometric' or 'analytic', got {jacobian!r}")
        if jacobian == "analytic" and parameterization not in spatial.EULER_SEQUENCES:
            raise InputError(f"parameterization must be an Euler sequence, got "
                             f"{parameterization!r}")
        from robodyn.kinematics._base import cache

        cache(model).spec(frame)  # unknown frame -> UnknownNameError now
        self.model, self.frame, self.mode = model, frame, mode
        self.trajectory = _as_trajectory(target)
        self.kp, self.kr = float(gain_position), float(gain_rotation)
        self.damping = float(damping)
        self.jacobian, self.parameterization = jacobian, parameterization

    def reference(self, t: float) -> tuple[FloatArray, FloatArray]:
        """(T* (4, 4), twist* (6,)) of the target at time t."""
        s = self.trajectory(t)
        if hasattr(s, "pose"):
            return s.pose, s.twist
        T = spatial.homogeneous(np.eye(3), s.position)
        return T, np.concatenate([s.velocity, np.zeros(3)])

    def velocity(self, q: ArrayLike, t: float) -> np.ndarray:
        """q̇ (nv,) at configuration q and time t."""
        from robodyn.kinematics import analytic_jacobian, frame_jacobian, frame_pose

        model = self.model
        Td, tw = self.reference(t)
        T = frame_pose(model, q, self.frame)
        dr = Td[:3, 3] - T[:3, 3]
        if self.mode == "position":
            J = frame_jacobian(model, q, self.frame)[:3]
            w = tw[:3] + self.kp * dr
        elif self.jacobian == "geometric":
            J = frame_jacobian(model, q, self.frame)
            dphi = spatial.rotation_error(Td[:3, :3], T[:3, :3], check=False)
            w = np.concatenate([tw[:3] + self.kp * dr, tw[3:] + self.kr * dphi])
        else:
            p = self.parameterization
            J = analytic_jacobian(model, q, self.frame, p)
            chi_d = spatial.rotmat_to_euler(Td[:3, :3], p)
            dchi = (chi_d - spatial.rotmat_to_euler(T[:3, :3], p) + np.pi) % (2 * np.pi) - np.pi
            chi_rate = spatial.angular_velocity_map_inverse(chi_d, p, "world") @ tw[3:]
            w = np.concatenate([tw[:3] + self.kp * dr, chi_rate + self.kr * dchi])
        return damped_pinv(J, self.damping) @ w


def track_trajectory(model: Model, frame: str | int, target: ArrayLike | Callable[[float], Any],
                     q0: ArrayLike, *, dt: float = 0.05,
                     duration: float | None = None, mode: str = "position",
                     gain_position: float = 5.0, gain_rotation: float = 5.0,
                     damping: float = 0.1, jacobian: str = "geometric",
                     parameterization: str = "zyx") -> TrackingResult:
    """Run :class:`KinematicController` from q0 with Euler steps q ← q ⊕ q̇ dt.

    Exercise 1c's defaults: K_p = 5, λ = 0.1, dt = 0.05 s. ``duration`` defaults to the
    trajectory's duration + 1 s. Joint limits are not enforced (kinematic control of the
    course); check ``run.q`` against ``model.lower``/``upper`` if they matter.

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.irb120()
    >>> q0 = np.array([0.0, 0.5, 0.3, 0.0, 0.4, 0.0])
    >>> run = rd.track_trajectory(m, "ee", [2.0, 0.0, 0.5], q0, duration=3.0)  # unreachable
    >>> bool(np.isfinite(run.q).all()), bool(run.position_error[-1] > 1.0)
    (True, True)
    """
    from robodyn.kinematics import frame_pose
    from robodyn.model import integrate

    ctl = KinematicController(model, frame, target, mode=mode, gain_position=gain_position,
                              gain_rotation=gain_rotation, damping=damping, jacobian=jacobian,
                              parameterization=parameterization)
    dt = float(dt)
    if not dt > 0:
        raise InputError(f"dt must be > 0, got {dt!r}")
    if duration is None:
        duration = float(getattr(ctl.trajectory, "duration", 0.0) or 0.0) + 1.0
    n = round(float(duration) / dt) + 1
    q = as_array(q0, "q0", (model.nq,)).copy()
    t = np.arange(n) * dt
    Q = np.empty((n, model.nq))
    QD = np.zeros((n, model.nv))
    Rd = np.empty((n, 3))
    R = np.empty((n, 3))
    pe = np.empty(n)
    re = np.zeros(n)
    for k in range(n):
        Td, _ = ctl.reference(t[k])
        T = frame_pose(model, q, frame)
        Q[k], Rd[k], R[k] = q, Td[:3, 3], T[:3, 3]
        pe[k] = np.linalg.norm(Td[:3, 3] - T[:3, 3])
        if mode == "pose":
            re[k] = np.linalg.norm(spatial.rotation_error(Td[:3, :3], T[:3, :3], check=False))
        if k < n - 1:
            QD[k] = ctl.velocity(q, t[k])
            q = integrate(model, q, QD[k], dt)
    return TrackingResult(t, Q, QD, Rd, R, pe, re)
