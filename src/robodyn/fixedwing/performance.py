"""Flight performance from the aerodynamic model (quasi-steady, small flight-path angles).

In level flight L = W: C_L = 2W/(ρ V² S) gives α(V) on the unstalled branch,
D = ½ρV²S C_D(α), P_req = D V; with full-throttle thrust T(V):
climb rate ḣ_max = (T V − D V)/W, glide sink rate v_s = D V / W (engine off),
glide ratio L/D. Surfaces are neutral (the clean polar), thrust acts along the
flight path. Classic results: max endurance at min power, max range at min
drag (propeller aircraft), best glide at (L/D)_max, turn radius
R = V²/(g tan φ) with load factor n = 1/cos φ.

>>> from robodyn.fixedwing import techpod
>>> p = performance(techpod())
>>> round(p.stall_speed, 2), round(p.best_glide_ratio, 2)
(9.53, 7.19)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq, minimize_scalar

from robodyn.errors import InputError

if TYPE_CHECKING:
    from robodyn.fixedwing.aircraft import Aircraft

__all__ = [
    "Performance",
    "level_flight",
    "performance",
    "polar",
    "stall_angle",
    "stall_speed",
    "turn_performance",
]


def stall_angle(model) -> float:
    """The aero model's stall angle [rad] (cached per model object)."""
    from robodyn.fixedwing.trim import _stall_of

    return _stall_of(model)


def _rho(ac, altitude):
    from robodyn.fixedwing.trim import _rho as r

    return r(ac, altitude)


def polar(aircraft: Aircraft, alpha: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """(C_L, C_D) of the clean aircraft at angles of attack ``alpha`` [rad].

    >>> from robodyn.fixedwing import techpod
    >>> CL, CD = polar(techpod(), [0.0])
    >>> float(CL[0]), float(CD[0])
    (0.212658, 0.136022)
    """
    a = np.atleast_1d(np.asarray(alpha, dtype=float))
    c = [aircraft.aero(ai, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0) for ai in a]
    return np.array([float(np.real(x[2])) for x in c]), np.array([float(np.real(x[0])) for x in c])


def _cl(ac, a):
    return float(np.real(ac.aero(a, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)[2]))


def _cd(ac, a):
    return float(np.real(ac.aero(a, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)[0]))


def stall_speed(aircraft: Aircraft, altitude: float = 0.0, load_factor: float = 1.0) -> float:
    """V_s = √(2 n W / (ρ S C_L,max)) [m/s].

    >>> from robodyn.fixedwing import techpod
    >>> round(stall_speed(techpod(), load_factor=2.0) / stall_speed(techpod()), 6)
    1.414214
    """
    clmax = _cl(aircraft, stall_angle(aircraft.aero))
    return math.sqrt(2 * load_factor * aircraft.weight
                     / (_rho(aircraft, altitude) * aircraft.wing_area * clmax))


def level_flight(aircraft: Aircraft, airspeeds: ArrayLike,
                 altitude: float = 0.0) -> dict[str, np.ndarray]:
    """Level-flight curves at ``airspeeds`` [m/s]: α [rad], C_L, C_D, drag [N],
    power_required [W], thrust_available [N], power_available [W], climb_rate [m/s],
    sink_rate [m/s] (gliding). NaN below the stall speed.

    >>> from robodyn.fixedwing import techpod
    >>> c = level_flight(techpod(), [8.0, 13.0])
    >>> bool(np.isnan(c["drag"][0])), round(float(c["drag"][1]), 3)
    (True, 5.799)
    """
    V = np.atleast_1d(np.asarray(airspeeds, dtype=float))
    if np.any(V <= 0):
        raise InputError("airspeeds must be positive")
    rho = _rho(aircraft, altitude)
    S, W = aircraft.wing_area, aircraft.weight
    a_st = stall_angle(aircraft.aero)
    a_lo = -0.5
    cl_lo = _cl(aircraft, a_lo)
    cl_hi = _cl(aircraft, a_st)
    out = {k: np.full(V.shape, np.nan) for k in ("alpha", "CL", "CD", "drag", "power_required",
                                                 "thrust_available", "power_available",
                                                 "climb_rate", "sink_rate")}
    for i, v in enumerate(V):
        cl = 2 * W / (rho * v * v * S)
        T = float(np.real(aircraft.propulsion(1.0, v, rho)))
        out["thrust_available"][i] = T
        out["power_available"][i] = T * v
        if not (cl_lo < cl <= cl_hi):
            continue
        a = a_st if cl == cl_hi else brentq(lambda x, cl=cl: _cl(aircraft, x) - cl, a_lo, a_st,
                                             xtol=1e-14)
        cd = _cd(aircraft, a)
        D = 0.5 * rho * v * v * S * cd
        out["alpha"][i], out["CL"][i], out["CD"][i], out["drag"][i] = a, cl, cd, D
        out["power_required"][i] = D * v
        out["climb_rate"][i] = min((T - D) / W, 1.0) * v  # sin γ = (T − D)/W
        out["sink_rate"][i] = D * v / W
    return out


@dataclass(frozen=True)
class Performance:
    """Key speeds [m/s], rates [m/s], ratios [-] and angles [rad] of an aircraft."""

    stall_angle: float
    CL_max: float
    stall_speed: float
    min_drag_speed: float
    min_drag: float
    min_power_speed: float
    min_power: float
    best_glide_ratio: float
    best_glide_speed: float
    min_sink_speed: float
    min_sink_rate: float
    max_climb_rate: float
    max_climb_speed: float
    max_level_speed: float
    endurance_speed: float
    range_speed: float


def performance(aircraft: Aircraft, altitude: float = 0.0,
                max_speed: float | None = None) -> Performance:
    """All the key numbers (see the module docstring); searches V in (V_s, ``max_speed``].

    >>> from robodyn.fixedwing import techpod
    >>> p = performance(techpod())
    >>> p.min_power_speed < p.min_drag_speed < p.max_level_speed
    True
    """
    a_st = stall_angle(aircraft.aero)
    clmax = _cl(aircraft, a_st)
    vs = stall_speed(aircraft, altitude)
    vmax = max_speed or 6.0 * vs
    lo = vs * (1 + 1e-9)

    def get(key):
        return lambda v: float(level_flight(aircraft, [v], altitude)[key][0])

    def argmin(fun, lo=lo, hi=vmax):
        grid = np.linspace(lo, hi, 200)
        vals = np.array([fun(v) for v in grid])
        k = int(np.nanargmin(vals))
        a, b = grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]
        r = minimize_scalar(fun, bounds=(a, b), method="bounded", options={"xatol": 1e-10})
        return (float(r.x), float(r.fun)) if r.fun <= vals[k] else (float(grid[k]), float(vals[k]))

    v_md, d_min = argmin(get("drag"))
    v_mp, p_min = argmin(get("power_required"))
    v_ms, s_min = argmin(get("sink_rate"))
    v_cl, c_neg = argmin(lambda v: -get("climb_rate")(v))
    # (L/D)max over the unstalled α range, and its speed
    r = minimize_scalar(lambda a: -_cl(aircraft, a) / _cd(aircraft, a) if _cl(aircraft, a) > 0
                        else 0.0, bounds=(-0.2, a_st), method="bounded",
                        options={"xatol": 1e-12})
    a_g = float(r.x)
    ld = _cl(aircraft, a_g) / _cd(aircraft, a_g)
    v_g = math.sqrt(2 * aircraft.weight / (_rho(aircraft, altitude) * aircraft.wing_area
                                           * _cl(aircraft, a_g)))
    # highest level speed: climb rate crosses zero above the best-climb speed
    cr = get("climb_rate")
    if cr(vmax) < 0 < cr(v_cl):
        v_top = brentq(cr, v_cl, vmax, xtol=1e-10)
    else:
        v_top = vmax if cr(vmax) >= 0 else math.nan
    return Performance(a_st, clmax, vs, v_md, d_min, v_mp, p_min, ld, v_g, v_ms, s_min, -c_neg,
                       v_cl, float(v_top), v_mp, v_md)


def turn_performance(aircraft: Aircraft, bank: ArrayLike, airspeed: float) -> dict[str, np.ndarray]:
    """Level turn at bank φ [rad]: radius R = V²/(g tan φ) [m], load factor n = 1/cos φ,
    turn rate ψ̇ = g tan φ / V [rad/s], stall speed in the turn V_s √n [m/s].

    >>> from robodyn.fixedwing import techpod
    >>> t = turn_performance(techpod(), [math.radians(30)], 13.0)
    >>> round(float(t["radius"][0]), 2), round(float(t["load_factor"][0]), 4)
    (29.84, 1.1547)
    """
    phi = np.atleast_1d(np.asarray(bank, dtype=float))
    if np.any(np.abs(phi) >= math.pi / 2):
        raise InputError("bank must lie in (-pi/2, pi/2)")
    g = aircraft.gravity
    t = np.tan(phi)
    with np.errstate(divide="ignore"):
        R = np.where(t != 0, airspeed**2 / (g * np.abs(t)), np.inf)
    n = 1.0 / np.cos(phi)
    return {"radius": R, "load_factor": n, "turn_rate": g * t / airspeed,
            "stall_speed": stall_speed(aircraft) * np.sqrt(n)}
