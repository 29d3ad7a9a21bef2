"""Wind fields I_w(t, I_r) [m/s]: constant, discrete 1 − cos gusts, Dryden turbulence.

Each field is callable, ``wind(t, r) -> (3,)``, and can be tabulated for the compiled
rollouts, ``wind.sample(t_final, dt) -> (K, 3)`` (row k holds from k dt on). Fields add:
``ConstantWind(...) + DrydenWind(...)``.

Dryden turbulence (MIL-F-8785C) is generated here as exact discretizations of its shaping
filters, convected with the mean wind (Taylor's frozen turbulence) at speed V:

    H_u(s) = σ_u √(2L_u/(πV)) / (1 + (L_u/V) s),
    H_v,w(s) = σ √(L/(πV)) (1 + √3 (L/V) s) / (1 + (L/V) s)²,

so that u has the autocorrelation σ_u² e^{−Vτ/L_u} and v, w σ² e^{−Vτ/L}(1 − Vτ/(2L)).

>>> w = ConstantWind((2.0, 0, 0)) + Gust((0, 1.0, 0), start=1.0, duration=2.0)
>>> w(2.0, None).tolist()
[2.0, 1.0, 0.0]
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike

from robodyn._checks import as_array
from robodyn.errors import InputError

__all__ = ["ConstantWind", "DrydenWind", "Gust", "NoWind", "Wind"]


class Wind:
    """Base class: ``wind(t, r)`` and ``sample(t_final, dt)``; ``+`` sums fields."""

    def __call__(self, t: float, r: ArrayLike | None = None) -> np.ndarray:
        raise NotImplementedError

    def sample(self, t_final: float, dt: float) -> np.ndarray:
        """(K, 3) table of the wind at t = k dt, k = 0 … K−1, K = ⌈t_final/dt⌉ + 1."""
        if not (dt > 0 and t_final >= 0):
            raise InputError(f"need dt > 0 and t_final >= 0, got {dt}, {t_final}")
        K = math.ceil(t_final / dt) + 1
        return np.array([self(k * dt, None) for k in range(K)])

    def __add__(self, other: Wind) -> Wind:
        if not isinstance(other, Wind):
            return NotImplemented
        return _Sum(self, other)


class _Sum(Wind):
    def __init__(self, a: Wind, b: Wind) -> None:
        self.a, self.b = a, b

    def __call__(self, t, r=None):
        return self.a(t, r) + self.b(t, r)

    def sample(self, t_final, dt):
        return self.a.sample(t_final, dt) + self.b.sample(t_final, dt)


class NoWind(Wind):
    """Still air."""

    def __call__(self, t, r=None):
        return np.zeros(3)


class ConstantWind(Wind):
    """A uniform, steady wind I_w [m/s]."""

    def __init__(self, velocity: ArrayLike) -> None:
        self.velocity = as_array(velocity, "velocity", (3,)).copy()

    def __call__(self, t, r=None):
        return self.velocity.copy()


class Gust(Wind):
    """A discrete 1 − cos gust: w = (w_m/2)(1 − cos(2π (t − t0)/T)) for t0 ≤ t ≤ t0 + T, else 0
    (peak ``amplitude`` w_m [m/s] at mid-gust)."""

    def __init__(self, amplitude: ArrayLike, start: float = 1.0, duration: float = 1.0) -> None:
        self.amplitude = as_array(amplitude, "amplitude", (3,)).copy()
        if not duration > 0:
            raise InputError(f"duration must be positive [s], got {duration}")
        self.start, self.duration = float(start), float(duration)

    def __call__(self, t, r=None):
        s = (t - self.start) / self.duration
        if s < 0 or s > 1:
            return np.zeros(3)
        return 0.5 * self.amplitude * (1 - math.cos(2 * math.pi * s))


def _second_order(T: float, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(Φ, chol(Q_d), C, P) of (1 + √3 T s)/(1 + T s)² driven by unit white noise."""
    A = np.array([[0.0, 1.0], [-1.0 / T**2, -2.0 / T]])
    Bm = np.array([[0.0], [1.0]])
    C = np.array([1.0 / T**2, math.sqrt(3) / T])
    P = scipy.linalg.solve_continuous_lyapunov(A, -Bm @ Bm.T)
    Phi = scipy.linalg.expm(A * dt)
    Qd = P - Phi @ P @ Phi.T
    Qd = 0.5 * (Qd + Qd.T) + 1e-300 * np.eye(2)
    return Phi, np.linalg.cholesky(Qd), C, P


class DrydenWind(Wind):
    """Mean wind plus Dryden turbulence, tabulated on [0, ``duration``] with step ``dt``.

    ``sigma`` (σ_u, σ_v, σ_w) [m/s] and ``length_scale`` (L_u, L_v, L_w) [m] in the
    (along-wind, cross-wind, vertical) axes; ``mean`` the mean wind [m/s], whose speed
    convects the turbulence (``airspeed`` overrides it; needed when the mean is zero).
    Reproducible by ``seed``; after ``duration`` the last value holds.
    """

    def __init__(self, sigma: ArrayLike, length_scale: ArrayLike, mean: ArrayLike = (0, 0, 0),
                 airspeed: float | None = None, duration: float = 60.0, dt: float = 0.01,
                 seed: int | None = 0) -> None:
        sig = np.broadcast_to(as_array(sigma, "sigma"), (3,)).astype(float)
        L = np.broadcast_to(as_array(length_scale, "length_scale"), (3,)).astype(float)
        mean = as_array(mean, "mean", (3,)).copy()
        V = float(np.linalg.norm(mean)) if airspeed is None else float(airspeed)
        if np.any(sig < 0) or np.any(L <= 0):
            raise InputError("sigma must be non-negative and length_scale positive")
        if not V > 0:
            raise InputError("the convection speed is zero: give a mean wind or an airspeed")
        if not (duration > 0 and dt > 0):
            raise InputError(f"need duration > 0 and dt > 0, got {duration}, {dt}")
        self.sigma, self.length_scale, self.mean, self.airspeed = sig, L, mean, V
        self.dt = float(dt)
        n = math.ceil(duration / dt) + 1
        rng = np.random.default_rng(seed)
        turb = np.zeros((n, 3))
        # u: exact first-order Gauss-Markov
        a = math.exp(-V * dt / L[0])
        e = rng.standard_normal(n)
        u = sig[0] * e[0]
        for k in range(n):
            turb[k, 0] = u
            u = a * u + sig[0] * math.sqrt(1 - a * a) * e[(k + 1) % n]
        for j in (1, 2):
            Phi, Lq, C, P = _second_order(L[j] / V, dt)
            gain = sig[j] / math.sqrt(C @ P @ C)
            x = np.linalg.cholesky(P + 1e-300 * np.eye(2)) @ rng.standard_normal(2)
            noise = rng.standard_normal((n, 2))
            for k in range(n):
                turb[k, j] = gain * (C @ x)
                x = Phi @ x + Lq @ noise[k]
        # (along, cross, vertical) → world axes
        d = mean[:2] / np.linalg.norm(mean[:2]) if np.linalg.norm(mean[:2]) > 0 else np.array(
            [1.0, 0.0])
        R = np.array([[d[0], -d[1], 0.0], [d[1], d[0], 0.0], [0.0, 0.0, 1.0]])
        self.turbulence = turb @ R.T

    @classmethod
    def low_altitude(cls, height: float, wind_speed_20ft: float, mean_direction: float = 0.0,
                     **kw: Any) -> DrydenWind:
        """MIL-F-8785C below 1000 ft: L_w = h, L_u = L_v = h/(0.177 + 0.000823 h)^1.2,
        σ_w = 0.1 W_20, σ_u = σ_v = σ_w/(0.177 + 0.000823 h)^0.4 (h, L in ft; given here in
        m), with the mean wind W_20 [m/s] at 20 ft blowing toward ``mean_direction`` [rad]."""
        h = max(height / 0.3048, 10.0)
        if h > 1000:
            raise InputError(f"low-altitude Dryden model needs height <= 304.8 m, got {height}")
        k = 0.177 + 0.000823 * h
        Lu = h / k**1.2 * 0.3048
        Lw = h * 0.3048
        sw = 0.1 * wind_speed_20ft
        su = sw / k**0.4
        mean = wind_speed_20ft * np.array([math.cos(mean_direction), math.sin(mean_direction), 0])
        return cls((su, su, sw), (Lu, Lu, Lw), mean=mean, **kw)

    def __call__(self, t, r=None):
        k = min(max(int(t / self.dt + 1e-9), 0), self.turbulence.shape[0] - 1)
        return self.mean + self.turbulence[k]
