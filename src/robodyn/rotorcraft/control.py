"""Multicopter controllers: each maps (t, x) to rotor-speed commands through a wrench.

Levels: a reference (position, :mod:`~robodyn.rotorcraft.trajectories`) or a set-point
(attitude and thrust) in; the wrench U = (T, M_x, M_y, M_z) (``.wrench(t, x)``) and the rotor
speeds ω = alloc(U) [rad/s] (``controller(t, x)``) out. Each object has ``reset()``, ``rate``
[Hz] and ``signals`` (the last wrench, reference and errors), the simulation's Controller
contract.

* :class:`CourseCascade` — exercise 4: position P → body-velocity P (k = 0.25, 0.25, 3) with
  gravity feed-forward → attitude PD on roll-pitch-yaw (K_p = 42, 42, 4; K_d = 2, 2, 3.5)
  through E_r → allocation by pseudo-inverse with ω² clipped at zero.
* :class:`ThrustVectorController` — position PD → desired thrust vector → desired attitude →
  the course's attitude PD.
* :class:`GeometricController` — Lee et al.'s geometric tracking controller on SE(3).
* :class:`AttitudeController` — thrust and roll/pitch/yaw set-point → the course's PD.
* :class:`LQRController` — LQR on the hover linearization, u = u0 − K (x ⊖ x0).
* :class:`NoisyFeedback` — wraps a controller and feeds it a noisy state (sensor noise).

>>> import numpy as np, robodyn as rd
>>> hexa = rd.rotorcraft.hexacopter()
>>> ctrl = CourseCascade(hexa, rd.rotorcraft.Hover((0, 0, 1)))
>>> bool(np.allclose(ctrl(0.0, hexa.hover_state((0, 0, 1))), hexa.hover_rotor_speeds()))
True
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike

from robodyn._checks import as_array
from robodyn._typing import FloatArray
from robodyn.errors import InputError
from robodyn.rotorcraft import _control_kernels as CK
from robodyn.rotorcraft.allocation import Allocator
from robodyn.rotorcraft.linearize import hover_linearization, lqr
from robodyn.rotorcraft.trajectories import NREF, Reference, ref_eval
from robodyn.rotorcraft.vehicle import Multirotor

__all__ = [
    "COURSE_ATTITUDE_KD",
    "COURSE_ATTITUDE_KP",
    "COURSE_VELOCITY_GAINS",
    "AttitudeController",
    "CourseCascade",
    "GeometricController",
    "LQRController",
    "NoisyFeedback",
    "ThrustVectorController",
]

COURSE_ATTITUDE_KP = (42.0, 42.0, 4.0)  # N m/rad, roll pitch yaw (exercise 4)
COURSE_ATTITUDE_KD = (2.0, 2.0, 3.5)  # N m s/rad
COURSE_VELOCITY_GAINS = (0.25, 0.25, 3.0)  # rad/(m/s), rad/(m/s), 1/s
_COURSE_INERTIA = np.array([0.034, 0.034, 0.09])


def _gain3(v, name: str) -> np.ndarray:
    a = np.broadcast_to(as_array(v, name), (3,)).astype(float)
    if np.any(a < 0):
        raise InputError(f"{name} must be non-negative, got {a.tolist()}")
    return a


def _course_scaled(vehicle: Multirotor, gains) -> np.ndarray:
    """The course's attitude gains scaled by Θ_ii / Θ_ii,course (exact for the hexacopter)."""
    return np.asarray(gains) * np.diag(vehicle.params.inertia) / _COURSE_INERTIA


class _WrenchController:
    kind: int = -1

    def __init__(self, vehicle: Multirotor, reference: Reference | None, allocation: str,
                 rate: float | None) -> None:
        if not isinstance(vehicle, Multirotor):
            raise InputError(f"vehicle must be a Multirotor, got {type(vehicle).__name__}")
        if reference is not None and not isinstance(reference, Reference):
            raise InputError("reference must be a robodyn.rotorcraft trajectory (Reference)")
        if rate is not None and not rate > 0:
            raise InputError(f"rate must be positive or None, got {rate}")
        self.vehicle = vehicle
        self.reference = reference
        self.allocator = Allocator(vehicle, allocation)
        self.rate = rate
        self.gains = np.zeros(CK.NGAINS)
        self.signals: dict[str, np.ndarray] = {}
        p = vehicle.params
        self._m, self._g = p.mass, p.gravity
        self._J = np.ascontiguousarray(p.inertia)
        self._ref = np.empty(NREF)
        self._U = np.empty(4)
        self._tmp = np.zeros((2, max(vehicle.n_rotors, 4)))
        self._W = CK.workspace()

    def reset(self) -> None:
        self.signals = {}

    def _reference(self, t: float) -> np.ndarray:
        ref_eval(self.reference.kind, self.reference.data, float(t), self._ref)
        return self._ref

    def _check_x(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=np.float64)
        if x.shape != (self.vehicle.nx,):
            raise InputError(f"x must have shape ({self.vehicle.nx},), got {x.shape}")
        return x

    def wrench(self, t: float, x: ArrayLike) -> np.ndarray:
        """The commanded wrench U = (T [N], M_x, M_y, M_z [N m]) at (t, x)."""
        x = self._check_x(x)
        U = np.empty(4)
        CK.control_wrench(self.kind, self.gains, x, self._reference(t), self._m, self._g,
                          self._J, U, self._W)
        return U

    def __call__(self, t: float, x: np.ndarray) -> np.ndarray:
        x = self._check_x(x)
        ref = self._reference(t)
        out = np.empty(self.vehicle.n_rotors)
        a = self.allocator
        CK.control_speeds(self.kind, self.gains, x, ref, self._m, self._g, self._J, a.A, a.P,
                          a.lo, a.hi, a.mode, self._U, out, self._tmp, self._W)
        self.signals = {"wrench": self._U.copy(), "reference": ref[:3].copy(),
                        "position_error": x[:3] - ref[:3]}
        return out


class GeometricController(_WrenchController):
    """Lee, Leok & McClamroch (2010) geometric tracking control on SE(3).

    Gains per axis: k_x [N/m], k_v [N s/m], k_R [N m/rad], k_Ω [N m s/rad]. Defaults scale
    with the vehicle: k_x = m (6.25, 6.25, 16), k_v = m (4.5, 4.5, 7.2) (position ω_n 2.5 /
    4 rad/s, ζ 0.9) and k_R = 400 diag(Θ), k_Ω = 36 diag(Θ) (attitude ω_n 20 rad/s, ζ 0.9).
    """

    kind = CK.GEOMETRIC

    def __init__(self, vehicle: Multirotor, reference: Reference, kx: ArrayLike | None = None,
                 kv: ArrayLike | None = None, kR: ArrayLike | None = None,
                 kOmega: ArrayLike | None = None, allocation: str = "prioritized",
                 rate: float | None = 100.0) -> None:
        super().__init__(vehicle, reference, allocation, rate)
        m, Jd = vehicle.params.mass, np.diag(vehicle.params.inertia)
        g = self.gains
        g[0:3] = _gain3(m * np.array([6.25, 6.25, 16.0]) if kx is None else kx, "kx")
        g[3:6] = _gain3(m * np.array([4.5, 4.5, 7.2]) if kv is None else kv, "kv")
        g[6:9] = _gain3(400.0 * Jd if kR is None else kR, "kR")
        g[9:12] = _gain3(36.0 * Jd if kOmega is None else kOmega, "kOmega")


class CourseCascade(_WrenchController):
    """The exercise-4 cascade: position P (``k_position`` [1/s], set 0 to fly the reference's
    velocity alone) → body-velocity P (``k_velocity``: pitch and roll per m/s, thrust per
    m/s²/(m/s)) with gravity feed-forward T = m (g + k_z e_vz)/(cos φ cos θ) → attitude PD on
    roll-pitch-yaw (``Kp`` [N m/rad], ``Kd`` [N m s/rad]; default the course's, scaled by the
    inertia for other vehicles) → allocation (default the course's ``"clip"``).
    Desired roll and pitch are limited to ±``max_tilt`` [rad].
    """

    kind = CK.CASCADE

    def __init__(self, vehicle: Multirotor, reference: Reference,
                 k_position: ArrayLike = (1.0, 1.0, 1.0),
                 k_velocity: ArrayLike = COURSE_VELOCITY_GAINS, Kp: ArrayLike | None = None,
                 Kd: ArrayLike | None = None, max_tilt: float = 0.5, allocation: str = "clip",
                 rate: float | None = 100.0) -> None:
        super().__init__(vehicle, reference, allocation, rate)
        g = self.gains
        g[0:3] = _gain3(k_position, "k_position")
        g[3:6] = _gain3(k_velocity, "k_velocity")
        g[6:9] = _gain3(_course_scaled(vehicle, COURSE_ATTITUDE_KP) if Kp is None else Kp, "Kp")
        g[9:12] = _gain3(_course_scaled(vehicle, COURSE_ATTITUDE_KD) if Kd is None else Kd, "Kd")
        if not 0 < max_tilt < np.pi / 2:
            raise InputError(f"max_tilt must be in (0, π/2), got {max_tilt}")
        g[12] = max_tilt


class ThrustVectorController(_WrenchController):
    """Position control through a desired thrust vector and attitude (the course's lecture):
    F* = m (a_d + k_p e_r + k_d e_v + g e_z) → C* with b3 ∥ F* and the reference yaw → the
    course's attitude PD on the ZYX angles of C*; T = F*ᵀ C_IB e_z.

    ``kp`` [1/s²], ``kd`` [1/s] (default ω_n 2 / 3 rad/s, ζ 0.9); attitude gains as in
    :class:`CourseCascade`.
    """

    kind = CK.THRUST_VECTOR

    def __init__(self, vehicle: Multirotor, reference: Reference,
                 kp: ArrayLike = (4.0, 4.0, 9.0), kd: ArrayLike = (3.6, 3.6, 5.4),
                 Kp: ArrayLike | None = None, Kd: ArrayLike | None = None,
                 max_tilt: float = 0.6, allocation: str = "prioritized",
                 rate: float | None = 100.0) -> None:
        super().__init__(vehicle, reference, allocation, rate)
        g = self.gains
        g[0:3], g[3:6] = _gain3(kp, "kp"), _gain3(kd, "kd")
        g[6:9] = _gain3(_course_scaled(vehicle, COURSE_ATTITUDE_KP) if Kp is None else Kp, "Kp")
        g[9:12] = _gain3(_course_scaled(vehicle, COURSE_ATTITUDE_KD) if Kd is None else Kd, "Kd")
        if not 0 < max_tilt < np.pi / 2:
            raise InputError(f"max_tilt must be in (0, π/2), got {max_tilt}")
        g[12] = max_tilt


class AttitudeController(_WrenchController):
    """Thrust + attitude set-point → the course's attitude PD → rotor speeds.

    ``set(thrust, roll, pitch, yaw, yaw_rate=0)`` [N, rad, rad/s]; the default set-point is
    hover thrust, level, yaw 0.
    """

    kind = -1

    def __init__(self, vehicle: Multirotor, Kp: ArrayLike | None = None,
                 Kd: ArrayLike | None = None, allocation: str = "prioritized",
                 rate: float | None = None) -> None:
        super().__init__(vehicle, None, allocation, rate)
        g = self.gains
        g[6:9] = _gain3(_course_scaled(vehicle, COURSE_ATTITUDE_KP) if Kp is None else Kp, "Kp")
        g[9:12] = _gain3(_course_scaled(vehicle, COURSE_ATTITUDE_KD) if Kd is None else Kd, "Kd")
        p = vehicle.params
        self.setpoint = np.array([p.mass * p.gravity, 0.0, 0.0, 0.0, 0.0])

    def set(self, thrust: float, roll: float, pitch: float, yaw: float,
            yaw_rate: float = 0.0) -> None:
        if not thrust >= 0:
            raise InputError(f"thrust must be non-negative, got {thrust}")
        self.setpoint = np.array([thrust, roll, pitch, yaw, yaw_rate], dtype=float)

    def wrench(self, t: float, x: ArrayLike) -> np.ndarray:
        from robodyn.rotorcraft._kernels import quat_to_rotmat

        x = self._check_x(x)
        C = np.empty((3, 3))
        quat_to_rotmat(x[3:7], C)
        U = np.empty(4)
        s = self.setpoint
        U[0] = s[0]
        CK._attitude_pd(s[1], s[2], s[3], s[4], C, np.ascontiguousarray(x[10:13]), self.gains, U)
        return U

    def __call__(self, t: float, x: np.ndarray) -> np.ndarray:
        U = self.wrench(t, x)
        self.signals = {"wrench": U}
        return self.allocator(U)


class LQRController:
    """LQR about hover: u = u0 − K (x ⊖ x0), K from :func:`~robodyn.rotorcraft.linearize.lqr`
    on :func:`~robodyn.rotorcraft.linearize.hover_linearization`.

    Q (ndx,) or (ndx, ndx) weights the tangent error (δr, δθ, δv, δω[, δω_r]); R (nu,) or
    (nu, nu) the rotor-speed deviation [(rad/s)⁻²]. Output clipped to the rotor limits.
    """

    def __init__(self, vehicle: Multirotor, position: ArrayLike = (0, 0, 0), yaw: float = 0.0,
                 Q: ArrayLike | None = None, R: ArrayLike | None = None,
                 rate: float | None = 100.0) -> None:
        self.vehicle = vehicle
        self.x0 = vehicle.hover_state(position, yaw)
        self.u0 = vehicle.hover_rotor_speeds()
        A, B = hover_linearization(vehicle, yaw)
        nd, nu = B.shape
        if Q is None:
            Q = np.concatenate([[10.0] * 3, [1.0] * 3, [1.0] * 3, [0.1] * 3, [0.0] * (nd - 12)])
        if R is None:
            R = np.full(nu, 1.0 / self.u0.mean() ** 2 * 1e2)
        Q, R = np.asarray(Q, float), np.asarray(R, float)
        Q = np.diag(Q) if Q.ndim == 1 else Q
        R = np.diag(R) if R.ndim == 1 else R
        self.A, self.B = A, B
        self.K, self.P = lqr(A, B, Q, R)
        self.rate = rate
        self.signals: dict[str, np.ndarray] = {}
        p = vehicle.params
        self._lo, self._hi = p.omega_min, p.omega_max

    def reset(self) -> None:
        self.signals = {}

    def __call__(self, t: float, x: np.ndarray) -> np.ndarray:
        d = self.vehicle.difference(self.x0, x)
        u = np.clip(self.u0 - self.K @ d, self._lo, self._hi)
        self.signals = {"error": d}
        return u


class NoisyFeedback:
    """Feed ``controller`` a measured state: Gaussian noise of the given standard deviations
    on position [m], attitude (a body rotation vector) [rad], velocity [m/s] and body rates
    [rad/s]. Reproducible through ``seed``; ``reset()`` restarts the noise sequence.
    """

    def __init__(self, controller: Callable[[float, FloatArray], ArrayLike], vehicle: Multirotor,
                 position_std: float = 0.0,
                 attitude_std: float = 0.0, velocity_std: float = 0.0, rate_std: float = 0.0,
                 seed: int | None = 0) -> None:
        stds: Sequence[float] = (position_std, attitude_std, velocity_std, rate_std)
        if any(not s >= 0 for s in stds):
            raise InputError("noise standard deviations must be non-negative")
        self.controller, self.vehicle, self.seed = controller, vehicle, seed
        self._std = np.repeat(np.asarray(stds, float), 3)
        self.rate = getattr(controller, "rate", None)
        self.reset()

    @property
    def signals(self) -> dict:
        return getattr(self.controller, "signals", {})

    def reset(self) -> None:
        self._rng = np.random.default_rng(self.seed)
        if hasattr(self.controller, "reset"):
            self.controller.reset()

    def __call__(self, t: float, x: np.ndarray) -> np.ndarray:
        dx = np.zeros(self.vehicle.ndx)
        dx[:12] = self._rng.standard_normal(12) * self._std
        return self.controller(t, self.vehicle.integrate(x, dx))
