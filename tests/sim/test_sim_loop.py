"""The loop: controller rates and zero-order hold, sensors, errors, progress, logs."""

from __future__ import annotations

import numpy as np
import pytest
from _sim_helpers import Oscillator

from robodyn.errors import InputError, SimulationError
from robodyn.sim import Sensor, Trajectory, simulate


class Integrator1D:
    """ẋ = u: x(T) is the integral of the held input, exactly (Euler is exact here)."""

    nx, nu = 1, 1

    def f(self, t, x, u):
        return u.copy()


class TickController:
    """u = the tick time; records when it was called."""

    def __init__(self, rate=None):
        self.rate = rate
        self.reset()

    def reset(self):
        self.calls = []
        self.signals = {}

    def __call__(self, t, x):
        self.calls.append(t)
        self.signals = {"tick": t, "x_seen": x.copy()}
        return np.array([t])


@pytest.mark.parametrize(("rate", "dt"), [(100.0, 1e-3), (400.0, 1e-3), (None, 1e-2),
                                          (300.0, 1e-3)])
def test_controller_rate_and_exact_zero_order_hold(rate, dt):
    ctrl = TickController(rate)
    tr = simulate(Integrator1D(), [0.0], 0.1, dt, ctrl, integrator="euler", progress=False)
    period = dt if rate is None else 1.0 / rate
    ticks = np.arange(0.0, 0.1 - 1e-12, period)
    assert np.allclose(ctrl.calls, ticks, atol=1e-12)
    # ∫ u dt with u = the last tick time, held until the next tick
    assert tr.x[-1, 0] == pytest.approx(np.sum(ticks * np.diff(np.r_[ticks, 0.1])), abs=1e-12)
    # the log holds the input applied over [t_k, t_k+1) and the controller's signals
    held = ticks[np.searchsorted(ticks, tr.t[:-1] + 1e-12, side="right") - 1]
    assert np.allclose(tr.u[:-1, 0], held)
    assert tr.signals["tick"].shape == (len(tr),)


def test_course_rates_400hz_at_1ms_need_no_rounding():
    ctrl = TickController(400.0)
    simulate(Integrator1D(), [0.0], 1.0, 1e-3, ctrl, integrator="rk4", progress=False)
    assert len(ctrl.calls) == 400


def test_sensor_delay_and_noise():
    osc = Oscillator()
    seen = []

    def ctrl(t, y):
        seen.append((t, y.copy()))
        return np.zeros(1)

    tr = simulate(osc, [1.0, 0.0], 0.5, 1e-3, ctrl, sensor=Sensor(delay=0.01), progress=False)
    for t, y in seen[20:]:
        assert np.allclose(y, tr.x[round((t - 0.01) / 1e-3)])
    seen.clear()
    sensor = Sensor(noise_std=[0.1, 0.0], rng=1)
    simulate(osc, [1.0, 0.0], 2.0, 1e-3, ctrl, sensor=sensor, progress=False)
    ys = np.array([y for _, y in seen])
    exact = np.array([osc.exact(t) for t, _ in seen])
    noise = ys - exact
    assert abs(noise[:, 0].std() - 0.1) < 0.01 and abs(noise[:, 0].mean()) < 0.01
    assert np.abs(noise[:, 1]).max() < 1e-9


def test_nan_injection_raises_with_time_and_state():
    class Poisoned(Oscillator):
        def f(self, t, x, u):
            out = super().f(t, x, u)
            if t >= 0.25:
                out[1] = np.nan
            return out

    with pytest.raises(SimulationError, match=r"t = 0\.25.*non-finite.*\[1\]") as info:
        simulate(Poisoned(), [1.0, 0.0], 1.0, 0.01, progress=False)
    err = info.value  # RK4's midpoint stage of the step from 0.24 s reaches t = 0.25 s
    assert err.t == pytest.approx(0.25)
    assert np.isnan(err.x[1]) and np.isfinite(err.x_prev).all()
    assert err.trajectory.t[-1] == pytest.approx(0.24)
    assert np.isfinite(err.trajectory.x).all()


def test_divergence_bound_and_errors_from_the_dynamics():
    class Unstable:
        nx, nu = 1, 0

        def f(self, t, x, u):
            return 50.0 * x

    with pytest.raises(SimulationError, match="diverged"):
        simulate(Unstable(), [1.0], 10.0, 0.01, divergence_bound=1e6, progress=False)

    import robodyn as rd
    from robodyn.sim import RobotSystem

    sys = RobotSystem(rd.models.pendulum(), torque_limit=False)

    def bad(t, x):
        return np.array([np.inf]) if t > 0.05 else np.zeros(1)

    with pytest.raises(SimulationError, match=r"t = 0\.06") as info:
        simulate(sys, [0.1, 0.0], 1.0, 0.01, bad, progress=False)
    assert isinstance(info.value.__cause__, rd.errors.NonFiniteError)


def test_bad_arguments():
    osc = Oscillator()
    with pytest.raises(InputError, match="multiple of dt"):
        simulate(osc, [1.0, 0.0], 1.0, 0.3)
    with pytest.raises(InputError, match="x0 must have shape"):
        simulate(osc, [1.0, 0.0, 0.0], 1.0, 0.1)
    with pytest.raises(InputError, match="NaN"):
        simulate(osc, [np.nan, 0.0], 1.0, 0.1)
    with pytest.raises(InputError, match="rate"):
        simulate(osc, [1.0, 0.0], 1.0, 0.1, TickController(rate=-1.0))
    with pytest.raises(InputError, match="wrong shape"):
        simulate(osc, [1.0, 0.0], 1.0, 0.1, lambda t, x: np.zeros(3))
    with pytest.raises(InputError, match=r"u must broadcast to \(1,\).*got shape \(3,\)"):
        simulate(Integrator1D(), [0.0], 1.0, 0.1, u=np.zeros(3))
    tr = simulate(Integrator1D(), [0.0], 1.0, 0.1, u=2.0)  # a scalar u broadcasts: x(1) = 2
    assert tr.x[-1, 0] == pytest.approx(2.0, abs=1e-12)


def test_progress_bar_and_real_time_factor(capsys):
    osc = Oscillator()
    tr = simulate(osc, [1.0, 0.0], 1.0, 1e-3, progress=True)
    assert "step" in capsys.readouterr().err  # tqdm writes to stderr
    assert tr.real_time_factor > 0 and tr.wall_time > 0
    assert tr.info["steps"] == 1000 and tr.info["integrator"] == "rk4"
    simulate(osc, [1.0, 0.0], 1.0, 1e-3, progress=False)
    assert capsys.readouterr().err == ""
    assert "real-time factor" in repr(tr)


def test_log_every_keeps_the_ends():
    tr = simulate(Oscillator(), [1.0, 0.0], 1.0, 0.01, log_every=30, progress=False)
    assert np.allclose(tr.t, [0.0, 0.3, 0.6, 0.9, 1.0])


def test_trajectory_round_trip(tmp_path):
    ctrl = TickController(100.0)
    tr = simulate(Oscillator(), [1.0, 0.0], 0.2, 1e-3, ctrl, progress=False)
    p = tr.save(tmp_path / "run.npz")
    back = Trajectory.load(p)
    for name in ("t", "x", "u"):
        assert np.array_equal(back[name], tr[name])
    assert set(back.signals) == {"tick", "x_seen"}
    assert np.array_equal(back["x_seen"], tr["x_seen"])
    assert back.info["steps"] == 200 and back.real_time_factor == tr.real_time_factor
    assert tr.save(tmp_path / "noext").suffix == ".npz"
    with pytest.raises(InputError, match="no signal"):
        tr["missing"]
    df = tr.to_pandas() if _has("pandas") else None
    if df is not None:
        assert list(df.columns[:3]) == ["x[0]", "x[1]", "u[0]"] and len(df) == len(tr)
        assert np.allclose(df["x_seen[1]"].to_numpy(), tr["x_seen"][:, 1])


def _has(mod):
    import importlib.util

    return importlib.util.find_spec(mod) is not None


def test_parquet_round_trip(tmp_path):
    pytest.importorskip("pyarrow")
    tr = simulate(Oscillator(), [1.0, 0.0], 0.1, 1e-3, TickController(), progress=False)
    back = Trajectory.load(tr.save(tmp_path / "run.parquet"))
    assert np.array_equal(back.x, tr.x) and np.array_equal(back["x_seen"], tr["x_seen"])


def test_trajectory_validates_shapes():
    with pytest.raises(InputError, match="rows"):
        Trajectory([0.0, 1.0], np.zeros((3, 1)), np.zeros((2, 1)))
