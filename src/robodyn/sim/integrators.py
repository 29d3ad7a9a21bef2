"""Time integrators: explicit Euler, semi-implicit Euler, RK4 and adaptive ones.

Every integrator advances a :class:`~robodyn.sim.system.System` over one
interval [t, t + h] with the input u held (zero-order hold), and puts every
stage state on the manifold through ``system.integrate`` (x ⊕ δ):

- ``"euler"``: x⁺ = x ⊕ h f(t, x) — order 1;
- ``"semi-implicit"`` (symplectic Euler, for x = (q, v), ``system.split``):
  v⁺ = v + h v̇(q, v),  q⁺ = q ⊕ h q̇(q, v⁺) — order 1, bounded energy error
  for Hamiltonian systems;
- ``"rk4"``: the classical Runge–Kutta method; on a manifold its
  commutator-free Lie-group form (Celledoni, Marthinsen & Owren 2003), which
  is order 4 on the group and equals classical RK4 on a vector space:

      Y₂ = x ⊕ h/2 k₁,  Y₃ = x ⊕ h/2 k₂,  Y₄ = Y₂ ⊕ h (k₃ − k₁/2),
      x⁺ = (x ⊕ h (3k₁ + 2k₂ + 2k₃ − k₄)/12) ⊕ h (−k₁ + 2k₂ + 2k₃ + 3k₄)/12;

- ``"implicitfast"`` (as MuJoCo's): semi-implicit Euler with the velocity-dependent
  forces taken at v⁺ — (M + h (K_v + D)) v̇ = τ(u) − b − g − D v, v⁺ = v + h v̇,
  q⁺ = q ⊕ h v⁺, K_v the controller's velocity gain, D the joint damping (needs
  ``system.implicit_acceleration``, e.g. RobotSystem) — order 1, stable for stiff
  joint dampers at any dt;
- ``"dopri5"``: Dormand–Prince 5(4), embedded error estimate, vector spaces;
- ``"rk4-adaptive"``: RK4 with step doubling (error = (x_{h/2,h/2} ⊖ x_h)/15,
  Richardson-extrapolated), manifold-correct, needs ``system.difference``;
- ``"adaptive"``: dopri5 on vector spaces, rk4-adaptive on manifolds;
- ``"scipy"`` / ``"scipy:<method>"``: :func:`scipy.integrate.solve_ivp` per
  interval (e.g. ``"scipy:Radau"`` for stiff vector-space systems).

Adaptive methods keep their own sub-steps inside [t, t + h] and accept when
the RMS of e / (atol + rtol |x|) is at most 1, and give up (SimulationError)
after ``max_substeps`` sub-steps in one interval. Their ``divergence_bound``
(simulate's, unless set) is checked after every accepted sub-step, so a
diverging run stops at once instead of shrinking its steps towards underflow.

>>> import numpy as np
>>> class Decay:
...     nx, nu = 1, 0
...     def f(self, t, x, u):
...         return -x
>>> x1 = step(Decay(), 0.0, np.array([1.0]), np.zeros(0), 0.1, "rk4")
>>> bool(abs(x1[0] - np.exp(-0.1)) < 1e-7)
True
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from robodyn._typing import ArrayLike
from robodyn.errors import InputError, SimulationError
from robodyn.sim.system import System, is_manifold

__all__ = [
    "RK4",
    "AdaptiveRK4",
    "DormandPrince",
    "ExplicitEuler",
    "ImplicitFast",
    "Integrator",
    "ScipyIVP",
    "SemiImplicitEuler",
    "bind_bounded",
    "get_integrator",
    "step",
]

Stepper = Callable[[float, np.ndarray, np.ndarray, float], np.ndarray]


def _plus(system: System):
    integ = getattr(system, "integrate", None)
    if integ is None:
        return None
    return integ


@dataclass
class Integrator:
    """Base class: ``bind(system)`` returns ``step(t, x, u, h) -> x⁺`` for that system.

    ``stats`` counts function evaluations (``nfev``) and, for adaptive methods,
    accepted and rejected sub-steps.
    """

    name: str = "integrator"
    adaptive: bool = False
    stats: dict = field(default_factory=dict)

    def bind(self, system: System) -> Stepper:  # pragma: no cover - abstract
        raise NotImplementedError

    def _count(self, key: str, n: int = 1) -> None:
        self.stats[key] = self.stats.get(key, 0) + n


@dataclass
class ExplicitEuler(Integrator):
    """x⁺ = x ⊕ h f(t, x, u) (order 1)."""

    name: str = "euler"

    def bind(self, system: System) -> Stepper:
        f, plus = system.f, _plus(system)
        if plus is None:
            def stepper(t, x, u, h):
                return x + h * f(t, x, u)
        else:
            def stepper(t, x, u, h):
                return plus(x, h * f(t, x, u))
        return stepper


@dataclass
class SemiImplicitEuler(Integrator):
    """v⁺ = v + h v̇(t, q, v), q⁺ = q ⊕ h q̇(q, v⁺) (symplectic Euler; needs ``system.split``).

    The configuration rate at the new velocity comes from
    ``system.configuration_rate(t, x)`` when the system has it, else from a
    second call of f.
    """

    name: str = "semi-implicit"

    def bind(self, system: System) -> Stepper:
        sp = getattr(system, "split", None)
        if sp is None:
            raise InputError(f"semi-implicit Euler needs a second-order system: "
                             f"{type(system).__name__} has no 'split' (index of the velocity "
                             "rates in dx); use 'euler' or 'rk4'")
        sp = int(sp)
        f = system.f
        plus = _plus(system) or (lambda x, d: x + d)
        rate = getattr(system, "configuration_rate", None)

        def stepper(t, x, u, h):
            k = f(t, x, u)
            d = np.zeros_like(k)
            d[..., sp:] = h * k[..., sp:]
            xv = plus(x, d)
            qd = rate(t, xv) if rate is not None else f(t, xv, u)[..., :sp]
            d[..., :sp] = h * qd
            return plus(x, d)

        return stepper


@dataclass
class RK4(Integrator):
    """Classical RK4; on manifolds its commutator-free Lie-group form (order 4 on the group)."""

    name: str = "rk4"

    def bind(self, system: System) -> Stepper:
        f, plus = system.f, _plus(system)
        if plus is None:
            def stepper(t, x, u, h):
                h2 = 0.5 * h
                k1 = f(t, x, u)
                k2 = f(t + h2, x + h2 * k1, u)
                k3 = f(t + h2, x + h2 * k2, u)
                k4 = f(t + h, x + h * k3, u)
                return x + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)
            return stepper

        def stepper(t, x, u, h):
            h2 = 0.5 * h
            k1 = f(t, x, u)
            y2 = plus(x, h2 * k1)
            k2 = f(t + h2, y2, u)
            k3 = f(t + h2, plus(x, h2 * k2), u)
            k4 = f(t + h, plus(y2, h * (k3 - 0.5 * k1)), u)
            s = 2.0 * (k2 + k3)
            a = (3.0 * k1 + s - k4) * (h / 12.0)
            b = (s + 3.0 * k4 - k1) * (h / 12.0)
            return plus(plus(x, a), b)

        return stepper


@dataclass
class ImplicitFast(Integrator):
    """v̇ from (M + h (K_v + D)) v̇ = τ(u) − b − g − D v, v⁺ = v + h v̇, q⁺ = q ⊕ h v⁺ (order 1).

    MuJoCo's ``implicitfast``: the velocity derivative of the forces — the joint-space
    controller's K_v = −∂u/∂v (``velocity_gain``, (nu,) or (nu, nu); ``simulate`` fills it
    from a controller with ``joint_gains()``), the joint damping and friction — is taken
    implicitly, so stiff joint dampers (K_d h / M_ii ≫ 1) stay stable. Needs
    ``system.implicit_acceleration(t, x, u, h, velocity_gain)`` (RobotSystem has it).
    """

    name: str = "implicitfast"
    velocity_gain: object = None

    def bind(self, system: System) -> Stepper:
        acc = getattr(system, "implicit_acceleration", None)
        sp = getattr(system, "split", None)
        if acc is None or sp is None:
            raise InputError(f"'implicitfast' needs a second-order system with "
                             f"implicit_acceleration (a RobotSystem); {type(system).__name__} "
                             "has none: use 'semi-implicit' or 'rk4'")
        sp = int(sp)
        f, gain = system.f, self.velocity_gain
        plus = _plus(system) or (lambda x, d: x + d)
        rate = getattr(system, "configuration_rate", None)

        def stepper(t, x, u, h):
            a = acc(t, x, u, h, gain)
            d = np.zeros((*np.shape(a)[:-1], sp + np.shape(a)[-1]))
            d[..., sp:] = h * a
            xv = plus(x, d)
            d[..., :sp] = h * (rate(t, xv) if rate is not None else f(t, xv, u)[..., :sp])
            return plus(x, d)

        return stepper


def _rms(e: np.ndarray, sc) -> float:
    r = e / sc
    return math.sqrt(float(np.mean(r * r))) if r.size else 0.0


@dataclass
class _AdaptiveBase(Integrator):
    rtol: float = 1e-6
    atol: float = 1e-9
    h0: float | None = None  # first trial sub-step (default: the whole interval)
    max_substeps: int = 10_000  # per interval [t, t + h]; more raises SimulationError
    adaptive: bool = True
    divergence_bound: float | None = None  # max |x| of an accepted sub-step (None: no check)

    def __post_init__(self):
        if not (self.rtol > 0 and self.atol > 0):
            raise InputError(f"rtol and atol must be positive, got {self.rtol}, {self.atol}")

    def _drive(self, attempt, order: int) -> Stepper:
        """Sub-step [t, t + h] with attempt(t, x, u, hs) -> (x_new, err_norm)."""
        state = {"h": self.h0}
        bound2 = math.inf if self.divergence_bound is None else float(self.divergence_bound) ** 2

        def stepper(t, x, u, h):
            t_end = t + h
            hs = state["h"] or h
            n = 0
            while True:
                last = hs >= t_end - t
                ht = t_end - t if last else hs
                x_new, err = attempt(t, x, u, ht)
                n += 1
                if err <= 1.0:  # False for NaN
                    self._count("accepted")
                    if not float(np.vdot(x_new, x_new)) <= bound2:
                        raise SimulationError(
                            f"{self.name}: the state diverged inside the step, at t = "
                            f"{t + ht:.6g} (max |x| = {float(np.max(np.abs(x_new))):.3g} > "
                            f"divergence bound {self.divergence_bound:.3g})")
                    t, x = t + ht, x_new
                    h_next = ht * (5.0 if err == 0.0 else min(5.0, 0.9 * err ** (-1.0 / order)))
                    if last:
                        state["h"] = max(hs, h_next) if ht < hs else h_next
                        return x
                    hs = h_next
                else:
                    self._count("rejected")
                    hs = ht * (max(0.2, 0.9 * err ** (-1.0 / order)) if math.isfinite(err)
                               else 0.2)
                if n > self.max_substeps or hs < 1e-14 * max(1.0, abs(t)):
                    why = (f"more than max_substeps = {self.max_substeps} sub-steps in one "
                           "interval" if n > self.max_substeps else "step size underflow")
                    raise SimulationError(f"{self.name}: {why} at t = {t:.6g} (h = {hs:.3g}); "
                                          "the system may be stiff or diverging — try "
                                          "'scipy:Radau', looser tolerances or a smaller dt")

        return stepper


# Dormand–Prince 5(4) tableau
_DP_C = (0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0)
_DP_A = ((),
         (1 / 5,),
         (3 / 40, 9 / 40),
         (44 / 45, -56 / 15, 32 / 9),
         (19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729),
         (9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656),
         (35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84))
_DP_B = _DP_A[6]
_DP_E = tuple(b - bh for b, bh in zip((*_DP_B, 0.0), (5179 / 57600, 0.0, 7571 / 16695,
                                                     393 / 640, -92097 / 339200,
                                                     187 / 2100, 1 / 40)))


@dataclass
class DormandPrince(_AdaptiveBase):
    """Dormand–Prince 5(4) with error control (vector-space states)."""

    name: str = "dopri5"

    def bind(self, system: System) -> Stepper:
        if is_manifold(system):
            raise InputError(f"dopri5 works on vector-space states; {type(system).__name__} "
                             "has a manifold state (integrate): use 'rk4-adaptive' or 'adaptive'")
        f = system.f
        rtol, atol = self.rtol, self.atol

        def attempt(t, x, u, h):
            k = [f(t, x, u)]
            for i in range(1, 7):
                xi = x.copy()
                for a, kj in zip(_DP_A[i], k):
                    if a:
                        xi += (h * a) * kj
                if i == 6:
                    x_new = xi
                k.append(f(t + _DP_C[i] * h, xi, u))
            self._count("nfev", 7)
            e = np.zeros_like(x)
            for c, kj in zip(_DP_E, k):
                e += (h * c) * kj
            sc = atol + rtol * np.maximum(np.abs(x), np.abs(x_new))
            return x_new, _rms(e, sc)

        return self._drive(attempt, 5)


@dataclass
class AdaptiveRK4(_AdaptiveBase):
    """RK4 (commutator-free on manifolds) with step doubling and Richardson extrapolation.

    err = (x_{h/2,h/2} ⊖ x_h) / 15, accepted x = x_{h/2,h/2} ⊕ err. On manifolds the
    error scale is atol + rtol ‖x‖∞.
    """

    name: str = "rk4-adaptive"

    def bind(self, system: System) -> Stepper:
        rk = RK4().bind(system)
        man = is_manifold(system)
        if man and getattr(system, "difference", None) is None:
            raise InputError(f"rk4-adaptive needs {type(system).__name__}.difference(x0, x1) "
                             "for its error estimate on the manifold")
        diff = system.difference if man else (lambda a, b: b - a)
        plus = system.integrate if man else (lambda a, d: a + d)
        rtol, atol = self.rtol, self.atol

        def attempt(t, x, u, h):
            xf = rk(t, x, u, h)
            xh = rk(t + 0.5 * h, rk(t, x, u, 0.5 * h), u, 0.5 * h)
            self._count("nfev", 12)
            e = diff(xf, xh) / 15.0
            if man:
                sc = atol + rtol * float(np.max(np.abs(x)))
            else:
                sc = atol + rtol * np.maximum(np.abs(x), np.abs(xh))
            return plus(xh, e), _rms(e, sc)

        return self._drive(attempt, 5)


class _TooManySteps(Exception):
    """Raised inside solve_ivp's right-hand side when an interval exceeds its budget."""


@dataclass
class ScipyIVP(Integrator):
    """:func:`scipy.integrate.solve_ivp` over each interval (vector-space states)."""

    name: str = "scipy"
    method: str = "RK45"
    rtol: float = 1e-6
    atol: float = 1e-9
    adaptive: bool = True
    divergence_bound: float | None = None  # max |x| inside a step (None: no check)
    max_substeps: int = 10_000  # solver steps per interval; more raises SimulationError

    def bind(self, system: System) -> Stepper:
        from scipy.integrate import solve_ivp

        if is_manifold(system):
            raise InputError("scipy's solve_ivp integrates vector-space states only; "
                             f"{type(system).__name__} has a manifold state: use 'rk4-adaptive'")
        f = system.f
        shape = None
        bound2 = math.inf if self.divergence_bound is None else float(self.divergence_bound) ** 2
        budget = 8 * self.max_substeps  # right-hand-side calls per interval
        calls = 0

        def diverged(tt, y):  # a terminal event: |x|² crosses the bound (continuous in y)
            s = float(np.dot(y, y))
            return 1.0 - min(s / bound2, 2.0) if s == s else -1.0

        diverged.terminal = True

        def rhs(tt, y):
            nonlocal calls
            calls += 1
            if calls > budget:
                raise _TooManySteps
            return f(tt, y.reshape(shape), u_held).reshape(-1)

        u_held = None

        def stepper(t, x, u, h):
            nonlocal shape, calls, u_held
            shape, calls, u_held = x.shape, 0, u
            try:
                sol = solve_ivp(rhs, (t, t + h), x.reshape(-1), method=self.method,
                                rtol=self.rtol, atol=self.atol, events=diverged)
            except _TooManySteps:
                self._count("nfev", calls)
                raise SimulationError(
                    f"solve_ivp ({self.method}): more than {budget} evaluations (max_substeps "
                    f"= {self.max_substeps}) in the interval from t = {t:.6g}; the system may "
                    "be stiff or diverging — try 'scipy:Radau' or a smaller dt") from None
            self._count("nfev", int(sol.nfev))
            if sol.status == 1:
                raise SimulationError(f"solve_ivp ({self.method}): the state diverged inside "
                                      f"the step, at t = {sol.t[-1]:.6g} (max |x| beyond the "
                                      f"divergence bound {self.divergence_bound:.3g})")
            if not sol.success:
                raise SimulationError(f"solve_ivp ({self.method}) failed at t = {t:.6g}: "
                                      f"{sol.message}")
            return sol.y[:, -1].reshape(shape)

        return stepper


_NAMES = {
    "euler": ExplicitEuler, "explicit-euler": ExplicitEuler,
    "semi-implicit": SemiImplicitEuler, "semi-implicit-euler": SemiImplicitEuler,
    "symplectic-euler": SemiImplicitEuler,
    "implicitfast": ImplicitFast, "implicit-fast": ImplicitFast,
    "implicit-damping": ImplicitFast,
    "rk4": RK4, "dopri5": DormandPrince, "rk45": DormandPrince, "rk4-adaptive": AdaptiveRK4,
}


def get_integrator(spec: str | Integrator = "rk4", system: System | None = None,
                   **options: Any) -> Integrator:
    """An :class:`Integrator` from a name (or the instance itself).

    Names: "euler", "semi-implicit", "rk4", "implicitfast", "dopri5", "rk4-adaptive", "adaptive"
    (dopri5 or rk4-adaptive, by ``system``'s state), "scipy" or "scipy:<method>".
    ``options`` (rtol, atol, ...) go to the constructor.

    >>> get_integrator("rk4").name
    'rk4'
    >>> get_integrator("scipy:Radau", rtol=1e-8).method
    'Radau'
    """
    if isinstance(spec, Integrator):
        return spec
    if not isinstance(spec, str):
        raise InputError(f"integrator must be a name or an Integrator, got {type(spec).__name__}")
    key = spec.strip().lower().replace("_", "-")
    if key == "adaptive":
        cls = AdaptiveRK4 if system is not None and is_manifold(system) else DormandPrince
        return cls(**options)
    if key == "scipy" or key.startswith("scipy:"):
        method = spec.split(":", 1)[1] if ":" in spec else "RK45"
        return ScipyIVP(method=method, **options)
    if key not in _NAMES:
        raise InputError(f"unknown integrator {spec!r}; choose one of "
                         f"{sorted({*_NAMES, 'adaptive', 'scipy', 'scipy:<method>'})}")
    return _NAMES[key](**options)


def bind_bounded(integ: Integrator, system: System, bound: float) -> Stepper:
    """``integ.bind(system)``; an adaptive integrator without a ``divergence_bound`` of its
    own gets ``bound`` (a copy that shares ``integ.stats``), so it checks every sub-step."""
    if getattr(integ, "divergence_bound", False) is None:
        integ = dataclasses.replace(integ, divergence_bound=float(bound))
    return integ.bind(system)


def step(system: System, t: float, x: ArrayLike, u: ArrayLike, h: float,
         integrator: str | Integrator = "rk4",
         **options: Any) -> np.ndarray:
    """One step x(t) → x(t + h) with u held: a convenience around :func:`get_integrator`.

    >>> import numpy as np
    >>> class Drift:
    ...     nx, nu = 1, 1
    ...     def f(self, t, x, u):
    ...         return u.copy()
    >>> step(Drift(), 0.0, np.zeros(1), np.array([2.0]), 0.5, "euler")
    array([1.])
    """
    x = np.asarray(x, dtype=float)
    u = np.asarray(u, dtype=float)
    return get_integrator(integrator, system, **options).bind(system)(float(t), x, u, float(h))
