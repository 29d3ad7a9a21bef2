"""Trajectories for every controller: joint-space polynomials and trapezoidal profiles,
Cartesian lines, circles and waypoint splines with SLERP orientation, time scaling to
velocity and acceleration limits.

Every trajectory is called with a time t (scalar or array) and returns position,
velocity and acceleration at t, batched over the time samples:

- vector trajectories (joint space, or Cartesian positions) return a
  :class:`Sample` ``(position, velocity, acceleration)``, each (..., n);
- pose trajectories return a :class:`PoseSample` ``(pose, twist, acceleration)``:
  world_T_frame* (..., 4, 4), the twist (v*, ω*) (..., 6) and its derivative (a*, α*)
  (..., 6), world frame, translational part first (the course's w = (v, ω)).

Outside [0, duration] a trajectory holds its end points at rest (except
:class:`CircleTrajectory`, which is periodic).

>>> import numpy as np
>>> import robodyn as rd
>>> traj = rd.polynomial_trajectory([0.0, 1.0], [1.0, -1.0], duration=2.0, order=5)
>>> s = traj(np.linspace(0.0, 2.0, 5))
>>> s.position.shape, s.velocity[0].tolist(), s.position[-1].tolist()
((5, 2), [0.0, 0.0], [1.0, -1.0])
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from robodyn import spatial
from robodyn._checks import as_array
from robodyn.errors import InputError

__all__ = [
    "CircleTrajectory",
    "JointLineTrajectory",
    "LineTrajectory",
    "PolynomialTrajectory",
    "PoseSample",
    "Sample",
    "SplineTrajectory",
    "TimeScaling",
    "WaypointTrajectory",
    "polynomial_trajectory",
    "time_scaling",
    "trapezoidal_trajectory",
]


@dataclass(frozen=True)
class Sample:
    """Position, velocity and acceleration (..., n) at the requested times."""

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray

    def __iter__(self):
        return iter((self.position, self.velocity, self.acceleration))


@dataclass(frozen=True)
class PoseSample:
    """Pose T* (..., 4, 4), twist (v*, ω*) (..., 6) and acceleration (a*, α*) (..., 6)."""

    pose: np.ndarray
    twist: np.ndarray
    acceleration: np.ndarray

    @property
    def position(self) -> np.ndarray:
        return self.pose[..., :3, 3]

    @property
    def rotation(self) -> np.ndarray:
        return self.pose[..., :3, :3]

    @property
    def linear_velocity(self) -> np.ndarray:
        return self.twist[..., :3]

    @property
    def angular_velocity(self) -> np.ndarray:
        return self.twist[..., 3:]

    def __iter__(self):
        return iter((self.pose, self.twist, self.acceleration))


def _time(t) -> np.ndarray:
    return as_array(t, "t")


def _duration(T, name="duration") -> float:
    T = float(T)
    if not (T > 0 and np.isfinite(T)):
        raise InputError(f"{name} must be a finite number > 0, got {T!r}")
    return T


# -- time scaling s(t) ∈ [0, 1] -----------------------------------------------------------
_KINDS = ("linear", "cubic", "quintic", "trapezoidal")


class TimeScaling:
    """A scalar time law s(t) from 0 to 1 over ``duration``, with ṡ and s̈.

    ``kind``: "linear" (s = t/T: constant speed), "cubic" (3τ² − 2τ³), "quintic"
    (10τ³ − 15τ⁴ + 6τ⁵), or "trapezoidal" (constant acceleration for a fraction
    ``blend`` of T, cruise, constant deceleration). Rest-to-rest except "linear".

    >>> s = TimeScaling("cubic", 2.0)
    >>> [round(float(x), 6) for x in s(1.0)]               # s, ṡ, s̈ at half time
    [0.5, 0.75, 0.0]
    """

    def __init__(self, kind: str, duration: float, blend: float = 0.25) -> None:
        if kind not in _KINDS:
            raise InputError(f"kind must be one of {', '.join(_KINDS)}; got {kind!r}")
        self.kind = kind
        self.duration = _duration(duration)
        blend = float(blend)
        if not 0 < blend <= 0.5:
            raise InputError(f"blend must be in (0, 0.5], got {blend!r}")
        self.blend = blend

    @property
    def peak_velocity(self) -> float:
        """max ṡ (1/s)."""
        c = {"linear": 1.0, "cubic": 1.5, "quintic": 1.875,
             "trapezoidal": 1.0 / (1.0 - self.blend)}[self.kind]
        return c / self.duration

    @property
    def peak_acceleration(self) -> float:
        """max |s̈| (1/s²); 0 for "linear" (whose start and stop are steps in velocity)."""
        c = {"linear": 0.0, "cubic": 6.0, "quintic": 10.0 / np.sqrt(3.0),
             "trapezoidal": 1.0 / (self.blend * (1.0 - self.blend))}[self.kind]
        return c / self.duration**2

    def __call__(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t = _time(t)
        T = self.duration
        tau = np.clip(t / T, 0.0, 1.0)
        inside = (t >= 0) & (t <= T)
        if self.kind == "linear":
            s, sd, sdd = tau, np.full_like(tau, 1.0 / T), np.zeros_like(tau)
        elif self.kind == "cubic":
            s = tau**2 * (3 - 2 * tau)
            sd = 6 * tau * (1 - tau) / T
            sdd = (6 - 12 * tau) / T**2
        elif self.kind == "quintic":
            s = tau**3 * (10 - 15 * tau + 6 * tau**2)
            sd = 30 * tau**2 * (1 - tau) ** 2 / T
            sdd = 60 * tau * (1 - tau) * (1 - 2 * tau) / T**2
        else:
            b = self.blend
            vmax = 1.0 / (1.0 - b)  # in τ units
            a = vmax / b
            s = np.where(tau < b, 0.5 * a * tau**2,
                         np.where(tau <= 1 - b, 0.5 * a * b**2 + vmax * (tau - b),
                                  1.0 - 0.5 * a * (1 - tau) ** 2))
            sd = np.where(tau < b, a * tau, np.where(tau <= 1 - b, vmax, a * (1 - tau))) / T
            sdd = np.where(tau < b, a, np.where(tau <= 1 - b, 0.0, -a)) / T**2
        sd = np.where(inside, sd, 0.0)
        sdd = np.where(inside, sdd, 0.0)
        return s, sd, sdd


def time_scaling(kind: str, distance: float, v_max: float, a_max: float | None = None,
                 blend: float | None = None) -> TimeScaling:
    """The shortest :class:`TimeScaling` of a path of length ``distance`` whose speed
    stays ≤ ``v_max`` and acceleration ≤ ``a_max``: T = max(c_v d / v_max, √(c_a d / a_max))
    with c_v = T max ṡ, c_a = T² max |s̈| of the kind. "trapezoidal" picks the blend
    that reaches exactly v_max (or a triangle when the path is too short).

    >>> s = time_scaling("trapezoidal", 1.0, v_max=0.5, a_max=1.0)
    >>> round(s.duration, 6), round(s.peak_velocity * 1.0, 6), round(s.peak_acceleration, 6)
    (2.5, 0.5, 1.0)
    """
    d = float(distance)
    if not (d >= 0 and np.isfinite(d)):
        raise InputError(f"distance must be a finite number >= 0, got {distance!r}")
    v = _duration(v_max, "v_max")
    a = None if a_max is None else _duration(a_max, "a_max")
    if d == 0:
        return TimeScaling(kind if kind in _KINDS else "linear", 1e-9)
    if kind == "trapezoidal":
        if a is None:
            raise InputError("a trapezoidal profile needs a_max")
        if v * v / a >= d:  # triangle: never reaches v_max
            return TimeScaling("trapezoidal", 2.0 * np.sqrt(d / a), 0.5)
        T = d / v + v / a
        return TimeScaling("trapezoidal", T, (v / a) / T)
    probe = TimeScaling(kind, 1.0, 0.25 if blend is None else blend)
    T = probe.peak_velocity * d / v
    if a is not None and probe.peak_acceleration > 0:
        T = max(T, np.sqrt(probe.peak_acceleration * d / a))
    return TimeScaling(kind, T, probe.blend)


# -- joint-space (vector) trajectories ------------------------------------------------------
class PolynomialTrajectory:
    """q(t) = Σ_k c_k t^k per coordinate on [0, duration]; ``coefficients`` (deg + 1, n).

    >>> import numpy as np
    >>> p = PolynomialTrajectory(np.array([[1.0], [2.0]]), 1.0)       # q = 1 + 2t
    >>> p(0.5).position.tolist(), p(0.5).velocity.tolist()
    ([2.0], [2.0])
    """

    def __init__(self, coefficients: ArrayLike, duration: float) -> None:
        c = as_array(coefficients, "coefficients", (None, None))
        if c.ndim != 2:
            raise InputError(f"coefficients must have shape (degree + 1, n), got {c.shape}")
        self.coefficients = c
        self.duration = _duration(duration)

    def __call__(self, t) -> Sample:
        t = _time(t)
        tc = np.clip(t, 0.0, self.duration)[..., None]
        c = self.coefficients
        deg = c.shape[0] - 1
        p = np.zeros((*t.shape, c.shape[1]))
        v = np.zeros_like(p)
        a = np.zeros_like(p)
        for k in range(deg, -1, -1):  # Horner for p, v, a together
            a = a * tc + 2 * v
            v = v * tc + p
            p = p * tc + c[k]
        inside = ((t >= 0) & (t <= self.duration))[..., None]
        return Sample(p, np.where(inside, v, 0.0), np.where(inside, a, 0.0))


def polynomial_trajectory(q0: ArrayLike, q1: ArrayLike, duration: float, order: int = 3,
                          v0: ArrayLike = 0.0, v1: ArrayLike = 0.0, a0: ArrayLike = 0.0,
                          a1: ArrayLike = 0.0) -> PolynomialTrajectory:
    """Cubic (``order=3``: q, q̇ at both ends) or quintic (``order=5``: q, q̇, q̈ at both
    ends) joint-space polynomial from q0 to q1 in ``duration``; q0, q1 (n,).

    >>> p = polynomial_trajectory([0.0], [1.0], duration=1.0)
    >>> p.coefficients[:, 0].tolist()                     # 3t² − 2t³
    [0.0, 0.0, 3.0, -2.0]
    """
    q0 = np.atleast_1d(as_array(q0, "q0"))
    q1 = np.atleast_1d(as_array(q1, "q1"))
    if q0.shape != q1.shape or q0.ndim != 1:
        raise InputError(f"q0 and q1 must be vectors of one length, got {q0.shape}, {q1.shape}")
    T = _duration(duration)
    n = q0.shape[0]
    v0, v1, a0, a1 = (np.broadcast_to(as_array(x, nm), (n,)) for x, nm in
                      ((v0, "v0"), (v1, "v1"), (a0, "a0"), (a1, "a1")))
    if order == 3:
        M = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [1, T, T**2, T**3], [0, 1, 2 * T, 3 * T**2]])
        rhs = np.stack([q0, v0, q1, v1])
    elif order == 5:
        M = np.array([[1, 0, 0, 0, 0, 0], [0, 1, 0, 0, 0, 0], [0, 0, 2, 0, 0, 0],
                      [1, T, T**2, T**3, T**4, T**5],
                      [0, 1, 2 * T, 3 * T**2, 4 * T**3, 5 * T**4],
                      [0, 0, 2, 6 * T, 12 * T**2, 20 * T**3]], dtype=float)
        rhs = np.stack([q0, v0, a0, q1, v1, a1])
    else:
        raise InputError(f"order must be 3 (cubic) or 5 (quintic), got {order!r}")
    return PolynomialTrajectory(np.linalg.solve(M, rhs), T)


class JointLineTrajectory:
    """Straight joint-space line q(t) = q0 + (q1 − q0) s(t) under a :class:`TimeScaling`.

    >>> import numpy as np
    >>> tr = JointLineTrajectory(np.zeros(2), np.ones(2), TimeScaling("quintic", 1.0))
    >>> tr(0.5).position.tolist()
    [0.5, 0.5]
    """

    def __init__(self, q0: ArrayLike, q1: ArrayLike, scaling: TimeScaling) -> None:
        self.q0 = np.atleast_1d(as_array(q0, "q0"))
        self.q1 = np.atleast_1d(as_array(q1, "q1"))
        if self.q0.shape != self.q1.shape or self.q0.ndim != 1:
            raise InputError(f"q0 and q1 must be vectors of one length, got {self.q0.shape}, "
                             f"{self.q1.shape}")
        if not isinstance(scaling, TimeScaling):
            raise InputError(f"scaling must be a TimeScaling, got {type(scaling).__name__}")
        self.scaling = scaling
        self.duration = scaling.duration

    def __call__(self, t) -> Sample:
        s, sd, sdd = self.scaling(t)
        d = self.q1 - self.q0
        return Sample(self.q0 + s[..., None] * d, sd[..., None] * d, sdd[..., None] * d)


def trapezoidal_trajectory(q0: ArrayLike, q1: ArrayLike, v_max: ArrayLike, a_max: ArrayLike,
                           duration: float | None = None) -> JointLineTrajectory:
    """Straight joint-space line with a trapezoidal velocity profile, all joints in sync.

    ``v_max``, ``a_max`` (scalar or (n,)) bound every joint: the common profile has
    ṡ ≤ min_i v_max,i / |Δq_i| and s̈ ≤ min_i a_max,i / |Δq_i|; the duration is the
    shortest possible (or ``duration``, if longer, with the same blend).

    >>> tr = trapezoidal_trajectory([0.0, 0.0], [1.0, 2.0], v_max=1.0, a_max=2.0)
    >>> round(tr.duration, 6), tr(tr.duration).position.tolist()
    (2.5, [1.0, 2.0])
    """
    q0 = np.atleast_1d(as_array(q0, "q0"))
    q1 = np.atleast_1d(as_array(q1, "q1"))
    if q0.shape != q1.shape or q0.ndim != 1:
        raise InputError(f"q0 and q1 must be vectors of one length, got {q0.shape}, {q1.shape}")
    d = np.abs(q1 - q0)
    v = np.broadcast_to(as_array(v_max, "v_max"), d.shape)
    a = np.broadcast_to(as_array(a_max, "a_max"), d.shape)
    if (v <= 0).any() or (a <= 0).any():
        raise InputError("v_max and a_max must be > 0")
    mv = d > 0
    if not mv.any():
        return JointLineTrajectory(q0, q1, TimeScaling("trapezoidal", duration or 1e-9))
    sv = float(np.min(v[mv] / d[mv]))  # limits on ṡ and s̈ for a path of length 1
    sa = float(np.min(a[mv] / d[mv]))
    sc = time_scaling("trapezoidal", 1.0, sv, sa)
    if duration is not None and duration > sc.duration:
        sc = TimeScaling("trapezoidal", duration, sc.blend)
    return JointLineTrajectory(q0, q1, sc)


class SplineTrajectory:
    """Cubic spline through waypoints ``points`` (k, n) at ``times`` (k,), clamped
    (zero velocity) at both ends, so q̈ is continuous.

    >>> import numpy as np
    >>> sp = SplineTrajectory([0.0, 1.0, 2.0], [[0.0], [1.0], [0.0]])
    >>> sp(1.0).position.tolist(), sp(0.0).velocity.tolist()
    ([1.0], [0.0])
    """

    def __init__(self, times: ArrayLike, points: ArrayLike, bc: str = "clamped") -> None:
        from scipy.interpolate import CubicSpline

        t = as_array(times, "times", (None,))
        p = as_array(points, "points", (None,))
        if p.ndim == 1:
            p = p[:, None]
        if t.ndim != 1 or t.shape[0] < 2 or p.shape[0] != t.shape[0] or not (
                np.diff(t) > 0).all():
            raise InputError("times must be k >= 2 increasing values and points (k, n)")
        self.times = t
        self.t0 = float(t[0])
        self.duration = float(t[-1] - t[0])
        self._cs = CubicSpline(t, p, bc_type=bc, axis=0)

    def __call__(self, t) -> Sample:
        t = _time(t)
        tc = np.clip(t, self.times[0], self.times[-1])
        inside = ((t >= self.times[0]) & (t <= self.times[-1]))[..., None]
        cs = self._cs
        return Sample(cs(tc), np.where(inside, cs(tc, 1), 0.0), np.where(inside, cs(tc, 2), 0.0))


# -- Cartesian (pose) trajectories ----------------------------------------------------------
def _pose(x, name) -> np.ndarray:
    a = as_array(x, name)
    if a.shape == (3,):
        return spatial.homogeneous(np.eye(3), a)
    if a.shape == (4, 4):
        if not spatial.is_rotation_matrix(a[:3, :3], tol=1e-6):
            raise InputError(f"{name}: the rotation part is not a rotation matrix")
        return a
    raise InputError(f"{name} must be a position (3,) or a pose (4, 4), got shape {a.shape}")


class LineTrajectory:
    """Straight line from pose ``start`` to ``end`` (each (4, 4), or a position (3,) with
    identity orientation); orientation by SLERP, C(s) = exp(s [Δφ]×) C0 with
    C(Δφ) = C1 C0ᵀ; both follow one time scaling s(t):

        r* = r0 + s (r1 − r0),  v* = ṡ (r1 − r0),  ω* = ṡ Δφ,  (a*, α*) = s̈ (r1 − r0, Δφ).

    Timing: ``speed`` (constant linear speed, "linear" scaling — the exercise's 0.4 m/s
    line), or ``duration`` with ``kind``, or ``v_max``/``a_max`` (and
    ``omega_max``/``alpha_max`` for the rotation) with ``kind``: the shortest duration
    within the limits.

    >>> import numpy as np
    >>> line = LineTrajectory([0.0, 0.0, 0.0], [0.4, 0.0, 0.0], speed=0.4)
    >>> line.duration, line(0.5).position.tolist(), line(0.5).twist[:3].tolist()
    (1.0, [0.2, 0.0, 0.0], [0.4, 0.0, 0.0])
    """

    def __init__(self, start: ArrayLike, end: ArrayLike, *, duration: float | None = None,
                 speed: float | None = None, kind: str = "quintic", v_max: float | None = None,
                 a_max: float | None = None, omega_max: float | None = None,
                 alpha_max: float | None = None) -> None:
        self.start = _pose(start, "start")
        self.end = _pose(end, "end")
        self.delta_r = self.end[:3, 3] - self.start[:3, 3]
        self.delta_phi = spatial.rotation_error(self.end[:3, :3], self.start[:3, :3])
        L = float(np.linalg.norm(self.delta_r))
        th = float(np.linalg.norm(self.delta_phi))
        if speed is not None:
            self.scaling = TimeScaling("linear", L / _duration(speed, "speed") if L > 0 else 1e-9)
        elif duration is not None:
            self.scaling = TimeScaling(kind, duration)
        elif v_max is not None or omega_max is not None:
            cand = []
            if v_max is not None:
                cand.append(time_scaling(kind, L, v_max, a_max))
            if omega_max is not None:
                cand.append(time_scaling(kind, th, omega_max, alpha_max))
            self.scaling = max(cand, key=lambda s: s.duration)
        else:
            raise InputError("give speed, duration, or v_max / omega_max")
        self.duration = self.scaling.duration

    def __call__(self, t) -> PoseSample:
        s, sd, sdd = self.scaling(t)
        T = np.broadcast_to(self.start, (*s.shape, 4, 4)).copy()
        T[..., :3, 3] = self.start[:3, 3] + s[..., None] * self.delta_r
        C = spatial.rotvec_to_rotmat(s[..., None] * self.delta_phi)
        T[..., :3, :3] = C @ self.start[:3, :3]
        d = np.concatenate([self.delta_r, self.delta_phi])
        return PoseSample(T, sd[..., None] * d, sdd[..., None] * d)


class CircleTrajectory:
    """Circle of ``radius`` about ``center`` in the plane normal to ``normal``, at constant
    angular rate 2π ``frequency`` (periodic, any t), starting along ``start_direction``
    (projected into the plane; default: any direction in it) at t = 0, with fixed
    ``orientation`` (3, 3):

        r* = c + ρ (cos θ u + sin θ w),  θ = θ0 + Ω t,  v* = ρ Ω (−sin θ u + cos θ w),
        a* = −Ω² (r* − c),  ω* = α* = 0.

    >>> import numpy as np
    >>> c = CircleTrajectory([0.0, 0.0, 0.5], 0.15, normal=[0, 1, 0], frequency=1.0,
    ...                      start_direction=[1, 0, 0])
    >>> c(0.0).position.round(12).tolist(), round(float(np.linalg.norm(c(0.3).twist[:3])), 6)
    ([0.15, 0.0, 0.5], 0.942478)
    """

    def __init__(self, center: ArrayLike, radius: float, normal: ArrayLike = (0.0, 0.0, 1.0),
                 frequency: float = 1.0, start_direction: ArrayLike | None = None,
                 orientation: ArrayLike | None = None, phase: float = 0.0) -> None:
        self.center = as_array(center, "center", (3,))
        self.radius = _duration(radius, "radius")
        n = as_array(normal, "normal", (3,))
        if np.linalg.norm(n) < 1e-12:
            raise InputError("normal must be non-zero")
        n = n / np.linalg.norm(n)
        u = np.array([1.0, 0, 0]) if start_direction is None else as_array(
            start_direction, "start_direction", (3,))
        u = u - n * (u @ n)
        if np.linalg.norm(u) < 1e-9:  # start direction along the normal: pick another
            u = np.array([0.0, 1.0, 0.0]) - n * n[1]
        self.u = u / np.linalg.norm(u)
        self.w = np.cross(n, self.u)
        self.normal = n
        self.omega = 2 * np.pi * float(frequency)
        self.phase = float(phase)
        self.orientation = np.eye(3) if orientation is None else as_array(orientation,
                                                                           "orientation", (3, 3))
        self.duration = 2 * np.pi / abs(self.omega) if self.omega else np.inf

    def __call__(self, t) -> PoseSample:
        t = _time(t)
        th = self.phase + self.omega * t
        c, s = np.cos(th)[..., None], np.sin(th)[..., None]
        rho, W = self.radius, self.omega
        d = rho * (c * self.u + s * self.w)
        T = np.broadcast_to(np.eye(4), (*t.shape, 4, 4)).copy()
        T[..., :3, :3] = self.orientation
        T[..., :3, 3] = self.center + d
        tw = np.zeros((*t.shape, 6))
        tw[..., :3] = rho * W * (-s * self.u + c * self.w)
        acc = np.zeros((*t.shape, 6))
        acc[..., :3] = -(W**2) * d
        return PoseSample(T, tw, acc)


class WaypointTrajectory:
    """Poses through waypoints at ``times`` (k,): positions by a clamped cubic spline,
    orientations by SLERP between consecutive waypoints, each segment with a quintic time
    scaling (so ω* and α* are continuous and zero at the waypoints).

    ``waypoints``: (k, 4, 4) poses or (k, 3) positions (identity orientation).

    >>> import numpy as np
    >>> import robodyn as rd
    >>> P = np.stack([rd.spatial.homogeneous(rd.spatial.rotz(a), [a, 0, 0]) for a in (0, 1, 2)])
    >>> wp = WaypointTrajectory([0.0, 1.0, 3.0], P)
    >>> bool(np.allclose(wp(1.0).pose, P[1])), wp(3.0).twist.tolist()
    (True, [0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    """

    def __init__(self, times: ArrayLike, waypoints: ArrayLike) -> None:
        W = as_array(waypoints, "waypoints")
        if W.ndim == 2 and W.shape[1] == 3:
            W = np.stack([spatial.homogeneous(np.eye(3), p) for p in W])
        if W.ndim != 3 or W.shape[1:] != (4, 4):
            raise InputError(f"waypoints must be (k, 4, 4) or (k, 3), got {W.shape}")
        if not spatial.is_rotation_matrix(W[:, :3, :3], tol=1e-6).all():
            raise InputError("waypoints: a rotation part is not a rotation matrix")
        self.waypoints = W
        self._pos = SplineTrajectory(times, W[:, :3, 3])
        self.times = self._pos.times
        self.duration = self._pos.duration
        self._dphi = spatial.rotation_error(W[1:, :3, :3], W[:-1, :3, :3])  # (k-1, 3)

    def __call__(self, t) -> PoseSample:
        t = _time(t)
        p = self._pos(t)
        tk = self.times
        i = np.clip(np.searchsorted(tk, t, side="right") - 1, 0, len(tk) - 2)
        h = tk[i + 1] - tk[i]
        tau = np.clip((t - tk[i]) / h, 0.0, 1.0)
        inside = (t >= tk[0]) & (t <= tk[-1])
        s = tau**3 * (10 - 15 * tau + 6 * tau**2)
        sd = np.where(inside, 30 * tau**2 * (1 - tau) ** 2 / h, 0.0)
        sdd = np.where(inside, 60 * tau * (1 - tau) * (1 - 2 * tau) / h**2, 0.0)
        dphi = self._dphi[i]
        T = np.broadcast_to(np.eye(4), (*t.shape, 4, 4)).copy()
        T[..., :3, :3] = spatial.rotvec_to_rotmat(s[..., None] * dphi) @ self.waypoints[i, :3, :3]
        T[..., :3, 3] = p.position
        tw = np.concatenate([p.velocity, sd[..., None] * dphi], axis=-1)
        acc = np.concatenate([p.acceleration, sdd[..., None] * dphi], axis=-1)
        return PoseSample(T, tw, acc)
