"""The simulation loop: integrate a system under a controller, log a :class:`Trajectory`.

Time runs on a fixed grid t_k = t0 + k dt. A controller with a ``rate`` [Hz]
is called at t0 + i/rate and its output is held in between (zero-order hold);
when 1/rate is not a multiple of dt (the course's 400 Hz controller with
dt = 1 ms) the step is split at the controller's tick, so the hold is exact.
Without a rate the controller runs at every step. A :class:`Sensor` between
the state and the controller adds noise and a delay. After every step the
system's ``discrete_update`` (impacts, contact switching) is applied and the
state is checked: a NaN/∞ or a state beyond ``divergence_bound`` raises
:class:`~robodyn.errors.SimulationError` naming the time and the state — the
log is never silently garbage.

>>> import numpy as np
>>> class Oscillator:                    # q̈ = −q + u
...     nx, nu, split = 2, 1, 1
...     def f(self, t, x, u):
...         return np.array([x[1], -x[0] + u[0]])
>>> tr = simulate(Oscillator(), [1.0, 0.0], 1.0, 1e-3, progress=False)
>>> bool(np.allclose(tr.x[-1], [np.cos(1.0), -np.sin(1.0)], atol=1e-12))
True
"""

from __future__ import annotations

import dataclasses
import math
import sys
import time
from collections import deque
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from robodyn._checks import to_float
from robodyn._typing import ArrayLike, FloatArray, Seed
from robodyn.errors import InputError, RobodynError, ShapeError, SimulationError
from robodyn.sim.integrators import Integrator, bind_bounded, get_integrator
from robodyn.sim.system import System, is_manifold, tangent_size
from robodyn.sim.trajectory import Trajectory

if TYPE_CHECKING:
    from robodyn.sim.system import Controller

__all__ = ["Sensor", "simulate"]

MAX_LOG_BYTES = 16 << 30  # a log larger than this is refused before it is allocated
PROGRESS_MIN_STEPS = 20_000  # progress=None shows a bar on a TTY from this many steps on


class Sensor:
    """y = measure(x(t − delay)) + noise: what the controller sees.

    ``noise_std`` (scalar or per-entry array) is Gaussian white noise, added to
    ``measure(x)`` when ``measure`` is given, else to the state in its tangent
    space (x ⊕ n for manifold states, n of size ndx); ``delay`` [s] returns the
    state recorded at the latest step time ≤ t − delay (the initial state
    before that). ``rng``: a seed or numpy Generator.

    >>> import numpy as np
    >>> s = Sensor(delay=0.002)
    >>> s.reset(None, dt=0.001)
    >>> for k in range(4):
    ...     s.record(k * 0.001, np.array([float(k)]))
    >>> s(0.003, np.array([3.0]))
    array([1.])
    """

    def __init__(self, noise_std: ArrayLike = 0.0, delay: float = 0.0,
                 measure: Callable[[np.ndarray], np.ndarray] | None = None,
                 rng: Seed | None = None) -> None:
        self.noise_std = np.asarray(noise_std, dtype=float)
        if (self.noise_std < 0).any():
            raise InputError(f"noise_std must be non-negative, got {noise_std!r}")
        self.delay = float(delay)
        if self.delay < 0:
            raise InputError(f"delay must be non-negative, got {delay!r}")
        self.measure = measure
        self._seed = rng
        self.reset()

    def reset(self, system: System | None = None, dt: float | None = None) -> None:
        """Clear the delay buffer; bind the system (for manifold noise) and the step dt."""
        self.rng = np.random.default_rng(self._seed)
        self._system = system
        n = 2 if not dt else math.ceil(self.delay / dt + 1e-9) + 2
        self._buf: deque = deque(maxlen=max(n, 2))

    def record(self, t: float, x: np.ndarray) -> None:
        """Store the true state of step time t (the simulation calls this every step)."""
        self._buf.append((t, x.copy()))

    def __call__(self, t: float, x: np.ndarray) -> np.ndarray:
        if self.delay > 0 and self._buf:
            xs = self._buf[0][1]
            for tk, xk in self._buf:
                if tk <= t - self.delay + 1e-12:
                    xs = xk
                else:
                    break
            x = xs
        y = self.measure(x) if self.measure is not None else x
        if not self.noise_std.any():
            return np.array(y, dtype=float)
        if self.measure is None and self._system is not None and is_manifold(self._system):
            n = self.rng.normal(size=(*x.shape[:-1], tangent_size(self._system)))
            return self._system.integrate(x, n * self.noise_std)
        return y + self.rng.normal(size=np.shape(y)) * self.noise_std


MAX_STEPS = 1 << 40  # more steps than any run can take: t_final / dt is surely a mistake


def _grid(t0: float, t_final: float, dt: float) -> int:
    if not (dt > 0 and math.isfinite(dt)):
        raise InputError(f"dt must be positive and finite, got {dt!r}")
    if not (math.isfinite(t0) and math.isfinite(t_final)):
        raise InputError(f"t0 and t_final must be finite, got t0 = {t0}, t_final = {t_final}")
    span = t_final - t0
    if not span >= 0:
        raise InputError(f"t_final must be ≥ t0, got t0 = {t0}, t_final = {t_final}")
    if span / dt > MAX_STEPS:
        raise InputError(f"(t_final − t0) / dt = {span / dt:.3g} steps is more than "
                         f"{MAX_STEPS:.3g}; check t_final = {t_final} and dt = {dt}")
    n = round(span / dt)
    if abs(n * dt - span) > 1e-9 * max(1.0, abs(span)):
        raise InputError(f"t_final − t0 = {span} is not a multiple of dt = {dt}")
    return n


def _controller_period(controller) -> float | None:
    rate = getattr(controller, "rate", None)
    if rate is None:
        return None
    rate = float(rate)
    if not (rate > 0 and math.isfinite(rate)):
        raise InputError(f"controller rate must be positive and finite [Hz], got {rate!r}")
    return 1.0 / rate


def _describe(x: np.ndarray) -> str:
    bad = np.flatnonzero(~np.isfinite(x.reshape(-1)))
    where = f"non-finite entries at flat indices {bad[:10].tolist()}" if bad.size else \
        f"max |x| = {np.max(np.abs(x)):.3g}"
    return f"{where}; x = {np.array2string(x, precision=5, threshold=40)}"


class _Signals:
    """Collects dict snapshots on the log grid; missing entries become NaN."""

    def __init__(self, n: int):
        self.n = n
        self.data: dict[str, list] = {}

    def put(self, j: int, sig: dict | None) -> None:
        if not sig:
            return
        for k, v in sig.items():
            col = self.data.get(k)
            if col is None:
                col = self.data[k] = [None] * self.n
            col[j] = np.array(v, dtype=float) if not isinstance(v, np.ndarray) else v.copy()

    def arrays(self, upto: int) -> dict[str, np.ndarray]:
        out = {}
        for k, col in self.data.items():
            col = col[:upto]
            proto = next(c for c in col if c is not None)
            fill = np.full(np.shape(proto), np.nan)
            try:
                out[k] = np.stack([fill if c is None else c for c in col])
            except ValueError as exc:
                raise InputError(f"signal {k!r} changed shape during the run") from exc
        return out


def simulate(system: System, x0: ArrayLike, t_final: float, dt: float,
             controller: Controller | Callable[[float, FloatArray], ArrayLike] | None = None,
             integrator: str | Integrator = "rk4", *, t0: float = 0.0, u: ArrayLike | None = None,
             sensor: Sensor | None = None, log_every: int = 1, progress: bool | None = None,
             divergence_bound: float = 1e8, integrator_options: dict | None = None,
             engine: str = "auto") -> Trajectory:
    """Simulate ``system`` from x0 over [t0, t_final] with steps dt; returns the log.

    - ``controller``: a :class:`~robodyn.sim.system.Controller` (or any callable
      ``(t, x) -> u``), at its ``rate`` [Hz] with zero-order hold, fed through
      ``sensor``; without one, the constant input ``u`` (default zeros);
    - ``integrator``: a name ("rk4", "euler", "semi-implicit", "dopri5",
      "rk4-adaptive", "adaptive", "scipy:<method>") or an Integrator;
      ``integrator_options`` go to its constructor (rtol, atol, ...);
    - ``log_every``: keep every k-th step (t0 and t_final are always logged);
    - ``progress``: a tqdm bar; None shows it on a TTY for runs of at least
      20,000 steps, False never;
    - ``divergence_bound``: raise :class:`~robodyn.errors.SimulationError` when
      max |x| exceeds it (and on any NaN/∞), naming the time and the state.
      The error carries ``t``, ``x``, ``x_prev`` and the log so far (``trajectory``);
    - ``engine``: "auto" runs the compiled loop (:mod:`robodyn.sim._compiled`: a
      RobotSystem, fixed or floating base, with soft or hard contacts (not
      both), under a JointPD or a constant u, with RK4; no external wrenches
      or sensor) when the run is eligible and either long (≥ 100,000 steps in
      all) or its kernel is compiled already (compiling takes 10–30 s once per
      kernel; numba caches it on disk); else the Python loop. "python" or "compiled" force one
      (``compiled`` raises InputError when the run is not eligible).

    States of a ``batched`` system may carry a leading batch dimension
    (x0 (B, nx)); the log then has x (N, B, nx). ``trajectory.info`` holds
    the steps, wall time and ``real_time_factor``.
    """
    x = np.array(to_float(x0, "x0"))
    nx, nu = int(system.nx), int(system.nu)
    if x.shape[-1:] != (nx,) or (x.ndim > 1 and not getattr(system, "batched", False)):
        raise InputError(f"x0 must have shape ({nx},)"
                         + (" or (B, nx) for a batched system" if nx else "")
                         + f", got {x.shape}")
    if not np.isfinite(x).all():
        raise InputError("x0 contains NaN or infinity")
    bshape = x.shape[:-1]
    dt, t0, t_final = float(dt), float(t0), float(t_final)
    n = _grid(t0, t_final, dt)
    log_every = int(log_every)
    if log_every < 1:
        raise InputError(f"log_every must be ≥ 1, got {log_every}")
    log_bytes = 8 * (n // log_every + 2) * (1 + x.size + x.size // max(nx, 1) * nu)
    if log_bytes > MAX_LOG_BYTES:
        raise InputError(f"the log of {n} steps (t_final = {t_final}, dt = {dt}, log_every = "
                         f"{log_every}) would take {log_bytes / 2**30:.3g} GiB, more than "
                         f"{MAX_LOG_BYTES / 2**30:.3g} GiB: raise log_every or shorten the run")
    if engine not in ("auto", "python", "compiled"):
        raise InputError(f"engine must be 'auto', 'python' or 'compiled', got {engine!r}")
    from robodyn.sim.controllers import joint_gains, warn_unstable_gains

    warn_unstable_gains(system, controller, dt, integrator, x)
    inputs = getattr(system, "input_signals", None)  # e.g. the applied (clipped) torques
    if engine != "python" and not integrator_options:
        from robodyn.sim import _compiled

        if _compiled.eligible(system, controller, integrator, sensor, x) and (
                engine == "compiled"
                or _compiled.worth_it(n * max(1, x.size // nx), system, controller)):
            res = _compiled.run(system, x, t0, n, dt, controller, log_every, divergence_bound,
                                u)
            if res is not None:
                T, X, U, sig, extra = res
                if inputs is not None:
                    sig = {**sig, **inputs(U)}
                wall = extra["wall_time"]
                info = {"dt": dt, "t0": t0, "t_final": t_final, "steps": n,
                        "integrator": "rk4", "integrator_stats": {}, "log_every": log_every,
                        "steps_per_second": n / wall if wall > 0 else math.inf,
                        "real_time_factor": (t_final - t0) / wall if wall > 0 else math.inf,
                        "system": type(system).__name__, **extra}
                return Trajectory(T, X, U, sig, info)
        if engine == "compiled":
            raise InputError("engine='compiled' needs a RobotSystem without external "
                             "wrenches (and not soft and hard contacts together), a JointPD "
                             "whose period is a multiple of dt "
                             "(or no controller and a constant u), RK4 and no sensor"
                             + ("" if _compiled.available else
                                                    " (and the dynamics core's aba1 kernel)"))
    integ = get_integrator(integrator, system, **(integrator_options or {}))
    if getattr(integ, "velocity_gain", False) is None and controller is not None:
        gains = joint_gains(controller, system)  # implicitfast: the controller's K_d
        if gains is not None:
            integ = dataclasses.replace(integ, velocity_gain=gains[1])
    integ.stats = {}
    stepper = bind_bounded(integ, system, divergence_bound)
    if hasattr(system, "reset"):
        system.reset()
    jump = getattr(system, "discrete_update", None)
    sys_signals = hasattr(system, "signals")

    period = None
    if controller is not None:
        if hasattr(controller, "reset"):
            controller.reset()
        period = _controller_period(controller)
        uk = np.zeros((*bshape, nu))
    elif u is None:
        uk = np.zeros((*bshape, nu))
    else:
        ua = to_float(u, "u")
        try:
            uk = np.array(np.broadcast_to(ua, (*bshape, nu)))
        except ValueError:
            raise ShapeError(f"u must broadcast to {(*bshape, nu)} (batch shape and nu = {nu}), "
                             f"got shape {ua.shape}") from None
    if sensor is not None:
        sensor.reset(system, dt)
    record = sensor is not None and sensor.delay > 0

    n_log = n // log_every + 1 + (1 if n % log_every else 0)
    T = np.empty(n_log)
    X = np.empty((n_log, *bshape, nx))
    U = np.empty((n_log, *bshape, nu))
    sig = _Signals(n_log)
    bound2 = float(divergence_bound) ** 2

    show = progress if progress is not None else (n >= PROGRESS_MIN_STEPS
                                                  and sys.stderr.isatty())
    bar = None
    if show:
        try:
            from tqdm.auto import tqdm

            bar = tqdm(total=n, unit="step", desc="simulate", leave=False,
                       disable=progress is None and not sys.stderr.isatty())
        except ImportError:  # pragma: no cover
            bar = None
    chunk = max(1, n // 200)
    j = 0
    t = t0
    wall0 = time.perf_counter()
    ctrl_sig: dict | None = None
    eps = 1e-9 * dt
    tick, next_tick = 0, t0
    ncalls = 0

    def control(tc, xc):
        nonlocal ctrl_sig, ncalls
        y = sensor(tc, xc) if sensor is not None else xc
        try:
            raw = controller(tc, y)
        except Exception as exc:
            raise _diverged(f"the controller raised {type(exc).__name__} at t = {tc:.6g} s: "
                            f"{exc}", tc, xc, xc, T, X, U, sig, j) from exc
        try:
            uc = np.asarray(raw, dtype=float).reshape(*bshape, nu)
        except ValueError as exc:
            raise InputError(f"the controller returned an input of the wrong shape at "
                             f"t = {tc:.6g} (nu = {nu}): {exc}") from exc
        ctrl_sig = getattr(controller, "signals", None)
        ncalls += 1
        return uc

    try:
        for k in range(n):
            t = t0 + k * dt
            t_end = t + dt
            if record:
                sensor.record(t, x)
            if controller is not None and (period is None or t >= next_tick - eps):
                uk = control(t, x)
                if period is not None:
                    tick += 1
                    next_tick = t0 + tick * period
            if k == 0 and jump is not None:  # make x0 consistent (contact modes, signals)
                x = jump(t, x, uk)
            if k % log_every == 0:
                T[j], X[j], U[j] = t, x, uk
                sig.put(j, ctrl_sig)
                if sys_signals:
                    sig.put(j, system.signals)
                if inputs is not None:
                    sig.put(j, inputs(uk))
                j += 1
            x_prev = x
            tc = t
            try:
                # controller ticks inside the step (a rate that does not divide 1/dt)
                while period is not None and next_tick < t_end - eps:
                    x = stepper(tc, x, uk, next_tick - tc)
                    tc = next_tick
                    uk = control(tc, x)
                    tick += 1
                    next_tick = t0 + tick * period
                x = stepper(tc, x, uk, t_end - tc)
                if jump is not None:
                    x = jump(t_end, x, uk)
            except (RobodynError, FloatingPointError, np.linalg.LinAlgError) as exc:
                if isinstance(exc, SimulationError) and exc.trajectory is not None:
                    raise
                raise _diverged(f"the step from t = {t:.6g} s failed ({exc})", t, x_prev,
                                x_prev, T, X, U, sig, j) from exc
            s = float(np.vdot(x, x))
            if not s <= bound2:
                raise _diverged(f"the state diverged at t = {t + dt:.6g} s (step {k + 1}): "
                                f"{_describe(x)}", t + dt, x, x_prev, T, X, U, sig, j)
            if bar is not None and (k + 1) % chunk == 0:
                bar.update(chunk)
        t = t0 + n * dt
        T[j], X[j], U[j] = t, x, uk
        sig.put(j, ctrl_sig)
        if sys_signals:
            sig.put(j, system.signals)
        if inputs is not None:
            sig.put(j, inputs(uk))
        j += 1
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - wall0
    info = {"dt": dt, "t0": t0, "t_final": t_final, "steps": n, "integrator": integ.name,
            "integrator_stats": dict(integ.stats), "controller_calls": ncalls,
            "log_every": log_every, "wall_time": wall,
            "steps_per_second": n / wall if wall > 0 else math.inf,
            "real_time_factor": (t_final - t0) / wall if wall > 0 else math.inf,
            "system": type(system).__name__, "engine": "python",
            "controller": type(controller).__name__ if controller is not None else None}
    return Trajectory(T[:j], X[:j], U[:j], sig.arrays(j), info)


def _diverged(msg, t, x, x_prev, T, X, U, sig, j) -> SimulationError:
    err = SimulationError(msg)
    err.t = t
    err.x = np.array(x)
    err.x_prev = np.array(x_prev)
    try:
        err.trajectory = Trajectory(T[:j], X[:j], U[:j], sig.arrays(j), {"diverged_at": t})
    except Exception:  # pragma: no cover - the log itself is broken
        err.trajectory = None
    return err
