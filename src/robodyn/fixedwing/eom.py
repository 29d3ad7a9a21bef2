"""Equations of motion: the 12-state rigid-body model with wind, and a quaternion variant.

State x = (u, v, w, p, q, r, φ, θ, ψ, n, e, d): inertial velocity and angular
velocity in body axes (x forward, y right, z down), ZYX Euler angles of the
body in the local NED frame I (C_IB = C_z(ψ) C_y(θ) C_x(φ)) and NED position.
Inputs u = (δt, δa, δe, δr), normalized. With the air-relative velocity
v_r = v − C_IBᵀ w_I − g_B (steady wind w_I in NED, gust g_B in body axes),
V = |v_r|, α = atan2(w_r, u_r), β = asin(v_r/V):

    v̇ = F/m + C_IBᵀ (0, 0, g) − ω × v
    ω̇ = J⁻¹ (M − ω × J ω)
    (φ̇, θ̇, ψ̇) = E⁻¹(φ, θ) ω,   ṙ_I = C_IB v

F and M are aerodynamics (:mod:`.aero`) plus thrust along body x. The
quaternion variant replaces the Euler angles by ξ_IB (w, x, y, z); its tangent
is (v̇, ω̇, ω, ṙ_I) and it integrates on the group, ξ ⊕ δ = ξ ⊗ exp(δ).

>>> import numpy as np
>>> from robodyn.fixedwing import techpod
>>> x = np.array([13.0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, -100.0])
>>> dynamics(techpod(), x, [0.4, 0, 0, 0])[9:]   # flying north at 13 m/s
array([13.,  0.,  0.])
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg

from robodyn._typing import ArrayLike, FloatArray
from robodyn.errors import InputError
from robodyn.fixedwing.atmosphere import isa

if TYPE_CHECKING:
    from robodyn.fixedwing.aircraft import Aircraft

__all__ = [
    "ConstantWind",
    "DrydenTurbulence",
    "FixedWing",
    "Wind",
    "WindShear",
    "aero_forces",
    "air_data",
    "dynamics",
    "dynamics_quat",
    "euler_to_quat_state",
    "rotation_ned_body",
]


# ------------------------------------------------------------------ wind


class Wind:
    """Wind model: ``wind(t, r_I) -> (w_I (3,) NED [m/s], g_B (3,) body-axis gust [m/s])``."""

    def __call__(self, t: float, position: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError  # pragma: no cover

    def __add__(self, other: Wind) -> Wind:
        return _SumWind((self, other))


@dataclass(frozen=True)
class _SumWind(Wind):
    parts: tuple

    def __call__(self, t, position):
        w = np.zeros(3)
        g = np.zeros(3)
        for p in self.parts:
            a, b = p(t, position)
            w = w + a
            g = g + b
        return w, g


@dataclass(frozen=True, eq=False)
class ConstantWind(Wind):
    """Steady uniform wind: ``velocity`` [m/s] of the air mass in NED (the way it blows).

    >>> ConstantWind([0.0, 3.0, 0.0])(0.0, np.zeros(3))[0]
    array([0., 3., 0.])
    """

    velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self):
        object.__setattr__(self, "velocity", np.asarray(self.velocity, dtype=float).reshape(3))

    def __call__(self, t, position):
        return self.velocity, np.zeros(3)


@dataclass(frozen=True)
class WindShear(Wind):
    """Power-law boundary layer: |w|(h) = w_ref (h/h_ref)^a, horizontal, blowing toward ``heading``.

    ``speed`` w_ref [m/s] at ``height`` h_ref [m] above ground, ``heading`` [rad] from
    north, ``exponent`` a [-] (1/7 over open terrain); below ``floor`` [m] it is zero.

    >>> round(float(WindShear(5.0, 10.0, 0.0)(0.0, np.array([0, 0, -40.0]))[0][0]), 4)
    6.0951
    """

    speed: float
    height: float = 10.0
    heading: float = 0.0
    exponent: float = 1.0 / 7.0
    floor: float = 0.1

    def __call__(self, t, position):
        h = -float(np.real(position[2]))
        s = 0.0 if h <= self.floor else self.speed * (h / self.height) ** self.exponent
        return np.array([s * np.cos(self.heading), s * np.sin(self.heading), 0.0]), np.zeros(3)


# MIL-F-8785C parameters as tabulated by Beard & McLain (2012), table 4.1:
# (sigma_u, sigma_v, sigma_w) [m/s], (L_u, L_v, L_w) [m]
DRYDEN_PRESETS = {
    "low_light": ((1.06, 1.06, 0.7), (200.0, 200.0, 50.0)),
    "low_moderate": ((2.12, 2.12, 1.4), (200.0, 200.0, 50.0)),
    "medium_light": ((1.5, 1.5, 1.5), (533.0, 533.0, 533.0)),
    "medium_moderate": ((3.0, 3.0, 3.0), (533.0, 533.0, 533.0)),
}


def _dryden_filters(V, sigma, L):
    """State-space (A, B, C) of the three Dryden shaping filters (unit-intensity white noise)."""
    out = []
    su, sv, sw = sigma
    Lu, Lv, Lw = L
    a = V / Lu
    out.append((np.array([[-a]]), np.array([[1.0]]), np.array([[su * np.sqrt(2 * a)]])))
    for s, Ln in ((sv, Lv), (sw, Lw)):
        a = V / Ln
        k = s * np.sqrt(3 * a)
        # H(s) = k (s + a/√3) / (s + a)²  in controllable canonical form
        A = np.array([[0.0, 1.0], [-a * a, -2 * a]])
        B = np.array([[0.0], [1.0]])
        C = np.array([[k * a / np.sqrt(3.0), k]])
        out.append((A, B, C))
    return out


@dataclass(frozen=True, eq=False)
class DrydenTurbulence(Wind):
    """Dryden gusts in body axes, generated once on a time grid and interpolated in t.

    H_u(s) = σ_u √(2V/L_u) / (s + V/L_u),
    H_v,w(s) = σ √(3V/L) (s + V/(√3 L)) / (s + V/L)², driven by unit white noise and
    discretized exactly (Van Loan); each filter starts in its stationary
    distribution, so the gusts have variance σ² and the u-gust autocorrelation
    σ_u² exp(−V τ / L_u). ``airspeed`` V [m/s] (frozen turbulence), ``sigma``
    [m/s], ``lengths`` [m], ``duration`` and ``dt`` [s], ``seed`` for the RNG, or
    ``preset`` one of ``DRYDEN_PRESETS``. Outside [0, duration] the gust is held.

    >>> g = DrydenTurbulence(airspeed=13.0, duration=10.0, seed=1)
    >>> g(2.5, np.zeros(3))[1].shape
    (3,)
    """

    airspeed: float
    sigma: tuple[float, float, float] = (1.06, 1.06, 0.7)
    lengths: tuple[float, float, float] = (200.0, 200.0, 50.0)
    duration: float = 60.0
    dt: float = 0.01
    seed: int | None = None
    preset: str | None = None
    times: np.ndarray = field(init=False, repr=False)
    gusts: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        if self.preset is not None:
            if self.preset not in DRYDEN_PRESETS:
                raise InputError(f"preset {self.preset!r} unknown; choose from "
                                 f"{sorted(DRYDEN_PRESETS)}")
            s, L = DRYDEN_PRESETS[self.preset]
            object.__setattr__(self, "sigma", s)
            object.__setattr__(self, "lengths", L)
        if self.airspeed <= 0 or self.dt <= 0 or self.duration <= 0:
            raise InputError("airspeed, dt and duration must be positive")
        rng = np.random.default_rng(self.seed)
        n = int(np.ceil(self.duration / self.dt)) + 1
        times = np.arange(n) * self.dt
        gusts = np.empty((n, 3))
        for j, (A, B, C) in enumerate(_dryden_filters(self.airspeed, self.sigma, self.lengths)):
            k = A.shape[0]
            # Van Loan: Φ = e^{A dt}, Q_d = ∫ e^{As} B Bᵀ e^{Aᵀs} ds
            M = np.zeros((2 * k, 2 * k))
            M[:k, :k] = -A
            M[:k, k:] = B @ B.T
            M[k:, k:] = A.T
            E = scipy.linalg.expm(M * self.dt)
            Phi = E[k:, k:].T
            Qd = Phi @ E[:k, k:]
            Qd = 0.5 * (Qd + Qd.T)
            P = scipy.linalg.solve_continuous_lyapunov(A, -B @ B.T)
            Lq = np.linalg.cholesky(Qd + 1e-300 * np.eye(k))
            s = np.linalg.cholesky(P) @ rng.standard_normal(k)
            noise = rng.standard_normal((n, k))
            for i in range(n):
                gusts[i, j] = (C @ s)[0]
                s = Phi @ s + Lq @ noise[i]
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "gusts", gusts)

    def __call__(self, t, position):
        tt = float(np.real(t))
        g = np.array([np.interp(tt, self.times, self.gusts[:, j]) for j in range(3)])
        return np.zeros(3), g


# --------------------------------------------------------------- dynamics


def rotation_ned_body(phi, theta, psi) -> np.ndarray:
    """C_IB = C_z(ψ) C_y(θ) C_x(φ) (body to NED), written out (works for complex arguments).

    >>> bool(np.allclose(rotation_ned_body(0.1, 0.2, 0.3),
    ...      __import__("robodyn").spatial.euler_to_rotmat([0.3, 0.2, 0.1], "zyx")))
    True
    """
    cf, sf = np.cos(phi), np.sin(phi)
    ct, st = np.cos(theta), np.sin(theta)
    cp, sp = np.cos(psi), np.sin(psi)
    return np.array([
        [ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp],
        [ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp],
        [-st, sf * ct, cf * ct],
    ])


def _density(ac, down) -> float:
    if ac.rho is not None:
        return ac.rho
    return float(isa(-float(np.real(down))).density)


def aero_forces(ac: Aircraft, v_air: ArrayLike, omega: ArrayLike, u: ArrayLike,
                rho: float) -> tuple[FloatArray, FloatArray, tuple[float, float, float]]:
    """Aerodynamic + thrust force F_B [N] and moment M_B [N m] in body axes.

    ``v_air`` (3,) air-relative velocity in body axes [m/s], ``omega`` (3,) body
    rates [rad/s], ``u`` normalized inputs, ``rho`` [kg/m³]. Returns
    (F_B, M_B, (V, α, β)). Drag, side force and lift are rotated from stability
    to body axes, F = q̄S H_S2B (−C_D, C_Y, −C_L) + thrust; the moments
    q̄S (b C_l, c C_m, b C_n) and the rates p̂, r̂ are body-axis ones unless the
    aero model's ``axes`` is ``"stability"`` (then both are rotated by α).

    >>> from robodyn.fixedwing import techpod
    >>> F, M, (V, a, b) = aero_forces(techpod(), [13.0, 0, 0], [0, 0, 0], [0, 0, 0, 0], 1.225)
    >>> round(float(-F[2]), 3)   # lift at α = 0: q̄ S c_L0
    10.346
    """
    ur, vr, wr = v_air[0], v_air[1], v_air[2]
    p, q, r = omega[0], omega[1], omega[2]
    V = np.sqrt(ur * ur + vr * vr + wr * wr)
    if np.iscomplexobj(ur) or np.iscomplexobj(wr):  # complex step: atan2 by its branches
        alpha = np.arctan(wr / ur)
        if np.real(ur) < 0:
            alpha = alpha + np.copysign(np.pi, np.real(wr))
    else:
        alpha = np.arctan2(wr, ur)
    beta = np.arcsin(vr / V)
    ca, sa = np.cos(alpha), np.sin(alpha)
    stab = getattr(ac.aero, "axes", "body") == "stability"
    if stab:
        p, r = ca * p + sa * r, -sa * p + ca * r
    Vref = ac.rate_reference_speed if ac.rate_reference_speed else V
    b, c, S = ac.span, ac.chord, ac.wing_area
    ph, qh, rh = b * p / (2 * Vref), c * q / (2 * Vref), b * r / (2 * Vref)
    mda, mde, mdr = ac.max_deflection
    CD, CY, CL, Cl, Cm, Cn = ac.aero(alpha, beta, ph, qh, rh, u[1] * mda, u[2] * mde, u[3] * mdr)
    qS = 0.5 * rho * V * V * S
    fxs, fy, fzs = -qS * CD, qS * CY, -qS * CL
    ml, mm, mn = qS * b * Cl, qS * c * Cm, qS * b * Cn
    if stab:
        ml, mn = ca * ml - sa * mn, sa * ml + ca * mn
    T = ac.propulsion(u[0], V, rho)
    F = np.array([ca * fxs - sa * fzs + T, fy, sa * fxs + ca * fzs])
    M = np.array([ml, mm, mn])
    return F, M, (V, alpha, beta)


def _rigid_body(ac, v, omega, F, M, C_IB):
    m, g = ac.mass, ac.gravity
    p, q, r = omega[0], omega[1], omega[2]
    Ixx, Iyy, Izz, Ixz = ac.Ixx, ac.Iyy, ac.Izz, ac.Ixz
    grav = g * C_IB[2]  # C_IBᵀ (0, 0, g) = g × (third row of C_IB)
    vdot = np.array([r * v[1] - q * v[2], p * v[2] - r * v[0], q * v[0] - p * v[1]]) + F / m + grav
    # M − ω × Jω, then J⁻¹ in closed form (Γ = Ixx Izz − Ixz²)
    hx, hy, hz = Ixx * p - Ixz * r, Iyy * q, -Ixz * p + Izz * r
    tx = M[0] - (q * hz - r * hy)
    ty = M[1] - (r * hx - p * hz)
    tz = M[2] - (p * hy - q * hx)
    G = Ixx * Izz - Ixz * Ixz
    wdot = np.array([(Izz * tx + Ixz * tz) / G, ty / Iyy, (Ixz * tx + Ixx * tz) / G])
    return vdot, wdot


def _wind_terms(wind, t, pos):
    if wind is None:
        return np.zeros(3), np.zeros(3)
    if callable(wind):
        w, gst = wind(t, pos)
        return np.asarray(w), np.asarray(gst)
    return np.asarray(wind, dtype=float).reshape(3), np.zeros(3)


def dynamics(ac: Aircraft, x: ArrayLike, u: ArrayLike, wind: Wind | ArrayLike | None = None,
             t: float = 0.0) -> np.ndarray:
    """ẋ (12,) of the Euler-angle model; ``wind`` None, a NED vector or a :class:`Wind`.

    Pure function of (aircraft, x, u); accepts complex x for complex-step derivatives.
    """
    x = np.asarray(x)
    u = np.asarray(u)
    v, omega = x[0:3], x[3:6]
    phi, theta = x[6], x[7]
    C = rotation_ned_body(phi, theta, x[8])
    w_I, g_B = _wind_terms(wind, t, x[9:12])
    v_air = v - C.T @ w_I - g_B
    F, M, _ = aero_forces(ac, v_air, omega, u, _density(ac, x[11]))
    vdot, wdot = _rigid_body(ac, v, omega, F, M, C)
    p, q, r = omega[0], omega[1], omega[2]
    sf, cf = np.sin(phi), np.cos(phi)
    tt, ct = np.tan(theta), np.cos(theta)
    eul = np.array([p + tt * (q * sf + r * cf), q * cf - r * sf, (q * sf + r * cf) / ct])
    return np.concatenate([vdot, wdot, eul, C @ v])


def _quat_rotmat(xi):
    w, a, b, c = xi[0], xi[1], xi[2], xi[3]
    s = 2.0 / (w * w + a * a + b * b + c * c)
    return np.array([
        [1 - s * (b * b + c * c), s * (a * b - w * c), s * (a * c + w * b)],
        [s * (a * b + w * c), 1 - s * (a * a + c * c), s * (b * c - w * a)],
        [s * (a * c - w * b), s * (b * c + w * a), 1 - s * (a * a + b * b)],
    ])


def dynamics_quat(ac: Aircraft, x: ArrayLike, u: ArrayLike, wind: Wind | ArrayLike | None = None,
                  t: float = 0.0) -> np.ndarray:
    """Tangent (12,) = (v̇, ω̇, ω, ṙ_I) of the quaternion state (v, ω, ξ_IB, r_I) (13,).

    >>> from robodyn.fixedwing import techpod
    >>> x = np.array([13.0, 0, 0, 0, 0, 0.1, 1, 0, 0, 0, 0, 0, -100.0])
    >>> dynamics_quat(techpod(), x, [0.4, 0, 0, 0])[6:9]
    array([0. , 0. , 0.1])
    """
    x = np.asarray(x)
    u = np.asarray(u)
    v, omega = x[0:3], x[3:6]
    C = _quat_rotmat(x[6:10])
    w_I, g_B = _wind_terms(wind, t, x[10:13])
    v_air = v - C.T @ w_I - g_B
    F, M, _ = aero_forces(ac, v_air, omega, u, _density(ac, x[12]))
    vdot, wdot = _rigid_body(ac, v, omega, F, M, C)
    return np.concatenate([vdot, wdot, omega, C @ v])


def euler_to_quat_state(x: ArrayLike) -> np.ndarray:
    """The 13-entry quaternion state of a 12-entry Euler state.

    >>> euler_to_quat_state(np.zeros(12))[6:10]
    array([1., 0., 0., 0.])
    """
    from robodyn.spatial import euler_to_rotmat, rotmat_to_quat

    x = np.asarray(x, dtype=float)
    xi = rotmat_to_quat(euler_to_rotmat(x[[8, 7, 6]], "zyx"))
    return np.concatenate([x[:6], xi, x[9:12]])


def air_data(ac: Aircraft, x: ArrayLike, wind: Wind | ArrayLike | None = None,
             t: float = 0.0) -> tuple[float, float, float]:
    """(V [m/s], α [rad], β [rad]) of a 12-state x.

    >>> from robodyn.fixedwing import techpod
    >>> V, a, b = air_data(techpod(), [10.0, 0, 1.0, 0, 0, 0, 0, 0, 0, 0, 0, 0])
    >>> round(float(V), 4), round(float(a), 4)
    (10.0499, 0.0997)
    """
    x = np.asarray(x, dtype=float)
    C = rotation_ned_body(x[6], x[7], x[8])
    w_I, g_B = _wind_terms(wind, t, x[9:12])
    vr = x[0:3] - C.T @ w_I - g_B
    V = float(np.linalg.norm(vr))
    return V, float(np.arctan2(vr[2], vr[0])), float(np.arcsin(vr[1] / V))


@dataclass(eq=False)
class FixedWing:
    """The aircraft in a wind field as a :class:`robodyn.sim.System`.

    ``attitude="euler"``: x (12,) as in :func:`dynamics`; ``"quaternion"``: x (13,)
    with ξ_IB, integrated on the group (``integrate``/``difference``). ``wind``:
    None, a NED vector or a :class:`Wind`.

    >>> from robodyn.fixedwing import techpod
    >>> sys = FixedWing(techpod(), attitude="quaternion")
    >>> sys.nx, sys.ndx, sys.nu
    (13, 12, 4)
    """

    aircraft: object
    wind: object = None
    attitude: str = "euler"

    def __post_init__(self):
        if self.attitude not in ("euler", "quaternion"):
            raise InputError(f"attitude must be 'euler' or 'quaternion', got {self.attitude!r}")

    @property
    def nx(self) -> int:
        return 12 if self.attitude == "euler" else 13

    nu = 4
    ndx = 12

    def f(self, t: float, x: ArrayLike, u: ArrayLike) -> FloatArray:
        if self.attitude == "euler":
            if self.wind is None or not callable(self.wind):
                from robodyn.fixedwing.aircraft import compiled_f

                k = compiled_f(self.aircraft)
                if k is not None:
                    return k(x, u, self.wind)
            return dynamics(self.aircraft, x, u, self.wind, t)
        return dynamics_quat(self.aircraft, x, u, self.wind, t)

    def integrate(self, x: ArrayLike, dx: ArrayLike) -> FloatArray:
        """x ⊕ dx (vector addition; ξ ⊗ exp(δφ) for the quaternion)."""
        x = np.asarray(x, dtype=float)
        if self.attitude == "euler":
            return x + dx
        from robodyn.spatial import quat_exp, quat_multiply

        xi = quat_multiply(x[6:10], quat_exp(dx[6:9]))
        xi = xi / np.linalg.norm(xi)
        return np.concatenate([x[:6] + dx[:6], xi, x[10:13] + dx[9:12]])

    def difference(self, x0: ArrayLike, x1: ArrayLike) -> FloatArray:
        """x1 ⊖ x0 (the tangent dx with x0 ⊕ dx = x1)."""
        x0 = np.asarray(x0, dtype=float)
        x1 = np.asarray(x1, dtype=float)
        if self.attitude == "euler":
            return x1 - x0
        from robodyn.spatial import quat_conjugate, quat_log, quat_multiply

        d = quat_log(quat_multiply(quat_conjugate(x0[6:10]), x1[6:10]))
        return np.concatenate([x1[:6] - x0[:6], d, x1[10:13] - x0[10:13]])
