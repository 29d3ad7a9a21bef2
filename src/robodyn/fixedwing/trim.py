"""Trim: steady level flight, climbs and descents at γ, and coordinated turns of radius R.

Unknowns z = (α, φ, θ, δt, δa, δe, δr) with β = 0 (coordinated flight) and
V given; the body velocity is v = V (cos α, 0, sin α), the rates those of a
steady turn at ψ̇ = V cos γ / R, ω = ψ̇ (−sin θ, sin φ cos θ, cos φ cos θ)
(ω = 0 without a turn). The residual is

    r(z) = (u̇, v̇, ẇ, ṗ, q̇, ṙ, ḋ + V sin γ)

solved by ``scipy.optimize.root`` (MINPACK hybrid Powell), falling back to
``scipy.optimize.least_squares`` with α bounded by the stall angle, then polished
by Newton steps to |r| < 1e-9. A trim that needs α beyond the
stall, throttle outside [0, 1] or a surface beyond full deflection raises
:class:`ConvergenceError` naming the reason.

>>> from robodyn.fixedwing import techpod
>>> res = trim(techpod(), 13.0)
>>> round(res.alpha, 4), round(res.throttle, 4), res.residual < 1e-9
(0.0342, 0.3946, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from scipy.optimize import least_squares, root

from robodyn.errors import ConvergenceError, InputError
from robodyn.fixedwing.aero import stall_angle

if TYPE_CHECKING:
    from robodyn.fixedwing.aircraft import Aircraft

__all__ = ["TrimResult", "trim"]


@dataclass(frozen=True, eq=False)
class TrimResult:
    """A trimmed flight condition. Angles [rad], speeds [m/s], rates [rad/s].

    ``state`` (12,) as in :mod:`.eom`, ``inputs`` (4,) normalized (δt, δa, δe, δr),
    ``deflections`` (δa, δe, δr) [rad], ``bank_angle`` μ of the wind axes
    (tan μ = V² cos γ/(g R) for a side-force-free coordinated turn; the Euler φ
    satisfies tan φ = tan μ / cos α in level turns), ``residual`` max |r(z)|.
    """

    aircraft: object = field(repr=False)
    airspeed: float
    flight_path_angle: float
    turn_radius: float | None
    alpha: float
    beta: float
    phi: float
    theta: float
    state: np.ndarray = field(repr=False)
    inputs: np.ndarray
    residual: float
    bank_angle: float
    turn_rate: float
    load_factor: float
    nfev: int = field(repr=False, default=0)

    @property
    def throttle(self) -> float:
        return float(self.inputs[0])

    @property
    def aileron(self) -> float:
        return float(self.inputs[1])

    @property
    def elevator(self) -> float:
        return float(self.inputs[2])

    @property
    def rudder(self) -> float:
        return float(self.inputs[3])

    @property
    def deflections(self) -> np.ndarray:
        return self.aircraft.deflections(self.inputs)

    @property
    def named_inputs(self) -> dict[str, float]:
        return dict(zip(self.aircraft.input_names, (float(v) for v in self.inputs)))

    @property
    def rates(self) -> np.ndarray:
        return self.state[3:6].copy()

    @property
    def vertical_speed(self) -> float:
        """ḣ = −ḋ [m/s]."""
        from robodyn.fixedwing.eom import rotation_ned_body

        C = rotation_ned_body(*self.state[6:9])
        return float(-(C @ self.state[0:3])[2])


_STALL_CACHE: dict[int, tuple[object, float]] = {}


def _stall_of(model) -> float:
    """Stall angle of an aero model, cached per object (the object is kept alive)."""
    hit = _STALL_CACHE.get(id(model))
    if hit is None or hit[0] is not model:
        if len(_STALL_CACHE) > 64:
            _STALL_CACHE.clear()
        hit = (model, stall_angle(model))
        _STALL_CACHE[id(model)] = hit
    return hit[1]


def _stall(ac) -> float:
    return _stall_of(ac.aero)


def _build(ac, V, gamma, turn_rate, z, heading, altitude):
    a, phi, th = z[0], z[1], z[2]
    x = np.zeros(12)
    x[0], x[2] = V * math.cos(a), V * math.sin(a)
    x[3] = -turn_rate * math.sin(th)
    x[4] = turn_rate * math.sin(phi) * math.cos(th)
    x[5] = turn_rate * math.cos(phi) * math.cos(th)
    x[6], x[7], x[8] = phi, th, heading
    x[11] = -altitude
    return x, np.array([z[3], z[4], z[5], z[6]])


def _make_f(ac):
    try:
        from robodyn.fixedwing._kernels import f_euler, pack

        P, AP, TP = pack(ac)
        out = np.empty(12)
        co = np.empty(6)
        zero = np.zeros(3)

        def f(x, u):
            f_euler(P, AP, TP, x, u, zero, out, co)
            return out
    except Exception:  # plug-ins without a kernel use the Python reference
        from robodyn.fixedwing.eom import dynamics

        def f(x, u):
            return dynamics(ac, x, u)
    return f


def trim(
    aircraft: Aircraft,
    airspeed: float,
    flight_path_angle: float = 0.0,
    turn_radius: float | None = None,
    *,
    altitude: float = 0.0,
    heading: float = 0.0,
    tol: float = 1e-10,
) -> TrimResult:
    """Trim ``aircraft`` at ``airspeed`` [m/s], flight-path angle γ [rad] and turn radius R [m].

    R > 0 turns right (clockwise seen from above), R < 0 left, None flies
    straight. ``altitude`` [m] sets the density of an ISA aircraft.

    >>> from robodyn.fixedwing import techpod
    >>> res = trim(techpod(), 13.0, turn_radius=80.0)
    >>> mu = math.atan(13.0**2 / (9.81 * 80.0))   # tan μ = V²/(g R)
    >>> round(math.degrees(res.bank_angle), 3), round(math.degrees(mu), 3)
    (12.153, 12.153)
    """
    V = float(airspeed)
    gamma = float(flight_path_angle)
    if not (math.isfinite(V) and V > 0):
        raise InputError(f"airspeed must be positive, got {airspeed!r}")
    if not abs(gamma) < math.pi / 2:
        raise InputError(f"flight_path_angle must lie in (-pi/2, pi/2), got {gamma!r}")
    if turn_radius is not None and (not math.isfinite(turn_radius) or turn_radius == 0):
        raise InputError(f"turn_radius must be a nonzero finite radius or None, got {turn_radius}")
    wdot = 0.0 if turn_radius is None else V * math.cos(gamma) / float(turn_radius)
    f = _make_f(aircraft)
    a_stall = _stall(aircraft)

    def res(z):
        x, u = _build(aircraft, V, gamma, wdot, z, heading, altitude)
        d = f(x, u)
        r = np.empty(7)
        r[:6] = d[:6]
        r[6] = d[11] + V * math.sin(gamma)
        return r

    g = aircraft.gravity
    phi0 = math.atan(V * wdot / g) if turn_radius is not None else 0.0
    z0 = np.array([0.05, phi0, 0.05 + gamma, 0.5, 0.0, 0.0, 0.0])
    lo = np.full(7, -np.inf)
    hi = np.full(7, np.inf)
    lo[0], hi[0] = -0.5 * a_stall - 0.2, a_stall
    lo[1], hi[1] = -1.55, 1.55
    z0[0] = min(max(z0[0], lo[0] + 1e-3), hi[0] - 1e-3)
    # fast path: MINPACK's hybrid Powell method on the square system; accepted only when it
    # converges inside the unstalled α range, else the bounded least-squares solve decides
    sol = root(res, z0, method="hybr", options={"xtol": 1e-13})
    z = sol.x.copy()
    nfev = int(sol.nfev)
    r = res(z)
    if not (np.abs(r).max() < 1e-8 and lo[0] <= z[0] <= hi[0] and abs(z[1]) <= hi[1]):
        sol = least_squares(res, z0, bounds=(lo, hi), method="trf", x_scale="jac",
                            xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=400)
        z = sol.x.copy()
        nfev += int(sol.nfev)
        r = res(z)
    # Newton polish (central-difference Jacobian), staying inside the α bound
    for _ in range(6):
        if np.abs(r).max() < tol:
            break
        J = np.empty((7, 7))
        for j in range(7):
            h = 1e-7 * max(1.0, abs(z[j]))
            zp, zm = z.copy(), z.copy()
            zp[j] += h
            zm[j] -= h
            J[:, j] = (res(zp) - res(zm)) / (2 * h)
        nfev += 14
        try:
            step = np.linalg.solve(J, -r)
        except np.linalg.LinAlgError:
            break
        zn = z + step
        zn[0] = min(zn[0], a_stall)
        rn = res(zn)
        if np.abs(rn).max() >= np.abs(r).max():
            break
        z, r = zn, rn
    resid = float(np.abs(r).max())
    x, u = _build(aircraft, V, gamma, wdot, z, heading, altitude)

    problems = []
    if resid > 1e-6 and z[0] >= a_stall - 1e-6:
        qS = 0.5 * _rho(aircraft, altitude) * aircraft.wing_area
        clmax = float(np.real(aircraft.aero(a_stall, 0, 0, 0, 0, 0, 0, 0)[2]))
        n = 1.0 / math.cos(phi0)
        vs = math.sqrt(n * aircraft.weight * math.cos(gamma) / (qS * clmax))
        problems.append(
            f"below stall: at V = {V:g} m/s the lift needs α beyond the stall angle "
            f"{math.degrees(a_stall):.2f}° (C_L,max = {clmax:.3f}); "
            f"stall speed ≈ {vs:.2f} m/s at this load factor")
    names = ("throttle", "aileron", "elevator", "rudder")
    if resid < 1e-6:
        if u[0] > 1.0 + 1e-9:
            problems.append(f"beyond full throttle: needs throttle {u[0]:.3f} > 1")
        if u[0] < -1e-9:
            problems.append(f"needs negative throttle {u[0]:.3f} < 0 (descent too steep "
                            "or speed too high to hold with the engine at idle)")
        for i in (1, 2, 3):
            if abs(u[i]) > 1.0 + 1e-9:
                deg = math.degrees(u[i] * aircraft.max_deflection[i - 1])
                problems.append(f"surface saturation: {names[i]} needs {u[i]:.3f} "
                                f"({deg:.1f}°) beyond full deflection ±1")
    if not problems and resid > tol:
        problems.append(f"the solver stopped at residual {resid:.2e} > {tol:.0e} "
                        f"({getattr(sol, 'message', '')})")
    if problems:
        cond = f"V = {V:g} m/s, γ = {math.degrees(gamma):.2f}°" + (
            f", R = {turn_radius:g} m" if turn_radius is not None else "")
        raise ConvergenceError(f"no trim for {aircraft.name} at {cond}: " + "; ".join(problems))

    from robodyn.fixedwing.eom import aero_forces

    F, _, _ = aero_forces(aircraft, x[0:3], x[3:6], u, _rho(aircraft, altitude))
    load = float(np.linalg.norm(F) / aircraft.weight)
    mu = 0.0
    if turn_radius is not None:
        # wind-axis bank from the attitude: the body y axis seen in the wind frame
        from robodyn.fixedwing.eom import rotation_ned_body

        C = rotation_ned_body(z[1], z[2], heading)
        xw = C @ (x[0:3] / V)  # velocity direction in NED (β = 0)
        yb = C[:, 1]
        horiz = np.array([-xw[1], xw[0], 0.0])
        horiz /= np.linalg.norm(horiz)
        zw = np.cross(xw, horiz)
        mu = math.atan2(float(yb @ zw), float(yb @ horiz))
    return TrimResult(
        aircraft=aircraft, airspeed=V, flight_path_angle=gamma, turn_radius=turn_radius,
        alpha=float(z[0]), beta=0.0, phi=float(z[1]), theta=float(z[2]), state=x, inputs=u,
        residual=resid, bank_angle=float(mu), turn_rate=wdot, load_factor=load, nfev=nfev,
    )


def _rho(ac, altitude):
    if ac.rho is not None:
        return ac.rho
    from robodyn.fixedwing.atmosphere import isa

    return float(isa(altitude).density)
