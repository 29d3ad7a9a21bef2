"""Autopilot: attitude PID with rate dampers and turn coordination, TECS, L1 guidance.

Inner loop (normalized surface commands around the trim):

    δa = δa* + k_φ e_φ + k_iφ ∫e_φ − k_p p
    δe = δe* + k_θ e_θ + k_iθ ∫e_θ − k_q (q − q_turn),   q_turn = (g/V) sin²φ/cos φ · cos θ
    δr = δr* + k_r (r_turn − r) + k_β β + k_iβ ∫β,       r_turn = (g/V) sin φ cos θ

(the pitch and yaw rates of a steady coordinated turn; the sideslip terms null β, which
the yaw-rate damper alone cannot: in a steady turn r already equals r_turn). TECS (Lambregts) with
specific energy rate Ė/(mgV) = γ + V̇/g and balance γ − V̇/g:

    ḣ_c = sat(k_h (h_c − h)),  V̇_c = sat(k_V (V_c − V)),  γ_c = ḣ_c / V
    δt = δt* + k_Tp e_T + k_Ti ∫e_T,  θ_c = θ* + k_θp e_B + k_θi ∫e_B

with e_T = (γ_c − γ) + (V̇_c − V̇)/g and e_B = (γ_c − γ) − (V̇_c − V̇)/g.
L1 guidance (Park, Deyst & How 2004): a reference point at distance
L1 = ζ T V_g / π ahead on the path (a line or a loiter circle), η the angle
from the ground velocity to it, a_cmd = 4ζ² V_g²/L1 sin η, φ_c = atan(a_cmd/g);
with ζ = 1/√2 a circle of radius R is flown exactly (a_cmd = V²/R).

The law is compiled (numba) and the same kernel runs in :func:`robodyn.fixedwing.rollout`.
Gains come from the aircraft's linearization by pole placement on the
second-order attitude loops (``design_gains``), so the signs follow each
aircraft's control derivatives.

>>> from robodyn.fixedwing import techpod, trim
>>> ap = Autopilot(techpod(), trim(techpod(), 13.0)).hold_attitude(roll=0.2)
>>> ap(0.0, trim(techpod(), 13.0).state).shape
(4,)
"""

from __future__ import annotations

import copy
import math
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING

import numpy as np

from robodyn._typing import ArrayLike
from robodyn.errors import InputError

if TYPE_CHECKING:
    from robodyn.fixedwing.aircraft import Aircraft
    from robodyn.fixedwing.eom import Wind
    from robodyn.fixedwing.trim import TrimResult

__all__ = ["Autopilot", "AutopilotGains", "design_gains"]

NG = 46
NM = 12
_LAT = {"roll": 0, "line": 2, "loiter": 3}


@dataclass(frozen=True)
class AutopilotGains:
    """Gains per normalized input: attitude [1/rad], [s/rad], rate dampers [s/rad];
    TECS k_h, k_V [1/s], k_Tp, k_θp [-], k_Ti, k_θi [1/s]; limits in rad, m/s, m/s²;
    L1 period [s] and damping [-]; integrator limit [rad s]."""

    kp_phi: float
    ki_phi: float
    kd_p: float
    kp_theta: float
    ki_theta: float
    kd_q: float
    k_r: float
    k_beta: float = 0.0
    ki_beta: float = 0.0
    k_h: float = 0.25
    k_V: float = 0.4
    kT_p: float = 1.5
    kT_i: float = 0.5
    ktheta_p: float = 1.0
    ktheta_i: float = 0.3
    phi_max: float = math.radians(35.0)
    theta_max: float = math.radians(25.0)
    theta_min: float = math.radians(-20.0)
    climb_max: float = 2.5
    accel_max: float = 1.5
    l1_period: float = 20.0
    l1_damping: float = 1.0 / math.sqrt(2.0)
    vdot_filter: float = 0.05
    integrator_limit: float = 0.3


def design_gains(aircraft: Aircraft, trim_result: TrimResult, *, roll_bandwidth: float = 5.0,
                 pitch_bandwidth: float = 5.0, damping: float = 0.8,
                 yaw_time_constant: float = 0.3, **tecs: float) -> AutopilotGains:
    """Attitude gains by pole placement on φ̈ = L_p φ̇ + L_δa δa and θ̈ = M_q θ̇ + M_δe δe:

    k_φ = ω²/L_δa, k_p = (2ζω + L_p)/L_δa (held ≥ 0 in the control's sign), and
    likewise in pitch; yaw damper k_r = (1/τ + N_r)/N_δr; integral gains ω/4 k.
    L_δa = ∂ṗ/∂δa etc. come from the linearization at ``trim_result``.

    >>> from robodyn.fixedwing import techpod, trim
    >>> g = design_gains(techpod(), trim(techpod(), 13.0))
    >>> g.kp_phi > 0 and g.kp_theta > 0 and g.k_r > 0
    True
    """
    from robodyn.fixedwing.linearize import jacobians

    A, B = jacobians(aircraft, trim_result.state, trim_result.inputs)
    L_da, L_p = B[3, 1], A[3, 3]
    M_de, M_q = B[4, 2], A[4, 4]
    N_dr, N_r = B[5, 3], A[5, 5]
    N_beta = A[5, 1] * trim_result.airspeed
    for name, val in (("L_δa", L_da), ("M_δe", M_de), ("N_δr", N_dr)):
        if abs(val) < 1e-9:
            raise InputError(f"{aircraft.name}: control derivative {name} is zero; "
                             "the autopilot cannot be designed")

    def pd(w, lam_damp, b):
        kp = w * w / b
        kd = (2 * damping * w + lam_damp) / b
        if kd * np.sign(b) < 0:
            kd = 0.0
        return kp, kd

    kp_phi, kd_p = pd(roll_bandwidth, L_p, L_da)
    kp_th, kd_q = pd(pitch_bandwidth, M_q, M_de)
    k_r = (1.0 / yaw_time_constant + N_r) / N_dr
    if k_r * np.sign(N_dr) < 0:
        k_r = 0.0
    thr_per_gamma = aircraft.weight / max(abs(float(
        aircraft.propulsion(1.0, trim_result.airspeed, aircraft.rho or 1.225)
        - aircraft.propulsion(0.0, trim_result.airspeed, aircraft.rho or 1.225))), 1e-9)
    tecs.setdefault("kT_p", 0.8 * thr_per_gamma)
    tecs.setdefault("kT_i", 0.25 * thr_per_gamma)
    k_beta = N_beta / N_dr
    vals = (kp_phi, 0.2 * roll_bandwidth * kp_phi, kd_p, kp_th,
            0.2 * pitch_bandwidth * kp_th, kd_q, k_r, k_beta, 2.0 * k_beta)
    tecs = {k: float(v) for k, v in tecs.items()}
    return AutopilotGains(*(float(v) for v in vals), **tecs)


class Autopilot:
    """Closed-loop autopilot for one aircraft about a trim; a :class:`robodyn.sim.Controller`.

    Set the task with :meth:`hold_attitude`, :meth:`hold_altitude_airspeed`,
    :meth:`follow_line` or :meth:`loiter` (each returns ``self``). ``rate`` [Hz]
    is the controller's own rate; ``wind`` (NED, m/s) lets it compute the
    airspeed from the state (the "airspeed sensor").
    """

    def __init__(self, aircraft: Aircraft, trim_result: TrimResult,
                 gains: AutopilotGains | None = None,
                 rate: float = 100.0, wind: Wind | ArrayLike | None = None) -> None:
        self.aircraft = aircraft
        self.trim = trim_result
        self.gains = gains or design_gains(aircraft, trim_result)
        self.rate = float(rate)
        self.wind = np.zeros(3) if wind is None else np.asarray(wind, float).reshape(3)
        G = np.zeros(NG)
        x = trim_result.state
        g = self.gains
        G[15:19] = trim_result.inputs
        G[19] = x[7]
        G[20] = trim_result.airspeed
        G[21:29] = (g.kp_phi, g.ki_phi, g.kd_p, g.kp_theta, g.ki_theta, g.kd_q, g.k_r,
                    g.k_beta)
        G[44] = g.ki_beta
        G[29:35] = (g.k_h, g.k_V, g.kT_p, g.kT_i, g.ktheta_p, g.ktheta_i)
        G[35], G[36], G[42] = g.phi_max, g.theta_max, g.theta_min
        G[37], G[38] = g.climb_max, g.accel_max
        G[13], G[14] = g.l1_period, g.l1_damping
        G[39] = 1.0 / self.rate
        G[40] = g.vdot_filter
        G[41] = aircraft.gravity
        G[43] = g.integrator_limit
        G[3], G[4] = x[7], trim_result.inputs[0]
        G[5], G[6] = -x[11], trim_result.airspeed
        self.config = G
        self.memory = np.zeros(NM)
        self.signals: dict[str, float] = {}
        self._u = np.empty(4)

    # ---- tasks
    def hold_attitude(self, roll: float = 0.0, pitch: float | None = None,
                      throttle: float | None = None) -> Autopilot:
        """Hold roll φ_c and pitch θ_c [rad] (default: the trim's) at fixed throttle."""
        G = self.config
        G[0], G[1] = _LAT["roll"], 0
        G[2] = roll
        G[3] = self.trim.theta if pitch is None else pitch
        G[4] = self.trim.throttle if throttle is None else throttle
        return self

    def hold_altitude_airspeed(self, altitude: float, airspeed: float,
                               roll: float = 0.0) -> Autopilot:
        """TECS to altitude h_c [m] and airspeed V_c [m/s], roll φ_c [rad]."""
        G = self.config
        G[0], G[1] = _LAT["roll"], 1
        G[2], G[5], G[6] = roll, altitude, airspeed
        return self

    def follow_line(self, start: ArrayLike, end: ArrayLike, altitude: float | None = None,
                    airspeed: float | None = None) -> Autopilot:
        """L1 guidance along the line start → end ((north, east) [m]) with TECS."""
        a, b = np.asarray(start, float), np.asarray(end, float)
        if np.allclose(a, b):
            raise InputError("follow_line needs two distinct points")
        G = self.config
        G[0], G[1] = _LAT["line"], 1
        G[7:9], G[9:11] = a, b
        self._tecs_defaults(altitude, airspeed)
        return self

    def loiter(self, center: ArrayLike, radius: float, clockwise: bool = True,
               altitude: float | None = None, airspeed: float | None = None) -> Autopilot:
        """L1 guidance on a circle (center (north, east) [m], radius [m]) with TECS."""
        if not radius > 0:
            raise InputError(f"radius must be positive, got {radius}")
        G = self.config
        G[0], G[1] = _LAT["loiter"], 1
        G[7:9] = np.asarray(center, float)
        G[11] = radius
        G[12] = 1.0 if clockwise else -1.0
        self._tecs_defaults(altitude, airspeed)
        return self

    def _tecs_defaults(self, altitude, airspeed):
        G = self.config
        G[5] = -self.trim.state[11] if altitude is None else altitude
        G[6] = self.trim.airspeed if airspeed is None else airspeed

    # ---- the Controller contract
    def reset(self) -> None:
        self.memory[:] = 0.0

    def __call__(self, t: float, x: np.ndarray) -> np.ndarray:
        from robodyn.fixedwing._kernels import autopilot_step

        xx = np.ascontiguousarray(np.asarray(x, dtype=float)[:12])
        autopilot_step(self.config, self.memory, xx, self.wind, self._u)
        m = self.memory
        self.signals = {"phi_cmd": m[7], "theta_cmd": m[8], "gamma_cmd": m[9],
                        "track_error": m[10]}
        return self._u.copy()

    def copy(self) -> Autopilot:
        """An independent copy (own memory)."""
        c = copy.copy(self)
        c.config = self.config.copy()
        c.memory = self.memory.copy()
        c._u = np.empty(4)
        c.signals = {}
        return c

    def __repr__(self) -> str:
        return f"Autopilot({self.aircraft.name}, gains={asdict(self.gains)})"
