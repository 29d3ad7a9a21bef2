"""simulate under bad arguments, diverging runs and failing controllers (issue 19: findings
3 and 4 and the controller exception)."""

from __future__ import annotations

import time

import numpy as np
import pytest

from robodyn.errors import InputError, SimulationError
from robodyn.sim import simulate
from robodyn.sim.integrators import DormandPrince, ScipyIVP


class _Blowup:
    """ẋ = x²: from x0 = 1 it reaches infinity at t = 1 (finite-time blow-up)."""

    nx, nu = 1, 0

    def f(self, t, x, u):
        return x * x


class _Stiff:
    """ẋ = −10⁹ x: explicit adaptive methods need h ≈ 3·10⁻⁹ (10⁷ sub-steps per 10 ms)."""

    nx, nu = 1, 0

    def f(self, t, x, u):
        return -1e9 * x


class _Drift:
    nx, nu = 1, 1

    def f(self, t, x, u):
        return u.copy()


@pytest.mark.parametrize("t_final", [float("inf"), float("nan"), -float("inf")])
def test_non_finite_t_final(t_final):
    with pytest.raises(InputError, match="t_final"):
        simulate(_Drift(), [0.0], t_final, 1e-3, progress=False)


def test_non_finite_t0():
    with pytest.raises(InputError, match="t0"):
        simulate(_Drift(), [0.0], 1.0, 1e-3, t0=float("nan"), progress=False)


def test_absurd_number_of_steps_is_refused_before_allocation():
    with pytest.raises(InputError, match="steps"):
        simulate(_Drift(), [0.0], 1e13, 1e-3, progress=False)


def test_log_too_large_is_refused_before_allocation():
    with pytest.raises(InputError, match="log_every"):
        simulate(_Drift(), [0.0], 1e9, 1e-3, progress=False)


@pytest.mark.parametrize("integrator", ["dopri5", "rk4-adaptive", "adaptive", "scipy:RK45"])
def test_adaptive_integrators_report_divergence_inside_the_step(integrator):
    t = time.perf_counter()
    with pytest.raises(SimulationError, match="diverged") as e:
        simulate(_Blowup(), [1.0], 2.0, 0.5, integrator=integrator, progress=False)
    assert time.perf_counter() - t < 10.0
    err = e.value
    assert err.trajectory is not None and len(err.trajectory) >= 1
    assert np.isfinite(err.trajectory.x).all()
    assert err.t is not None and err.t <= 1.0  # the blow-up is at t = 1


@pytest.mark.parametrize("integrator", [DormandPrince(max_substeps=2000),
                                        ScipyIVP(max_substeps=500)])
def test_adaptive_integrators_give_up_on_stiff_systems(integrator):
    t = time.perf_counter()
    with pytest.raises(SimulationError, match="max_substeps"):
        simulate(_Stiff(), [1.0], 0.02, 0.01, integrator=integrator, progress=False)
    assert time.perf_counter() - t < 10.0


def test_default_substep_budget_is_bounded():
    assert DormandPrince().max_substeps <= 10_000
    assert ScipyIVP().max_substeps <= 10_000


def test_user_divergence_bound_is_used_inside_adaptive_steps():
    with pytest.raises(SimulationError, match="diverged"):
        simulate(_Blowup(), [1.0], 0.5, 0.5, integrator="dopri5", divergence_bound=1.5,
                 progress=False)  # x(t) = 1/(1−t) passes 1.5 at t = 1/3, inside the step
    tr = simulate(_Blowup(), [1.0], 0.5, 0.5, integrator="dopri5", progress=False)
    assert tr.x[-1, 0] == pytest.approx(2.0, rel=1e-5)


class _Boom(RuntimeError):
    pass


def test_controller_exception_mid_run_keeps_the_log():
    def controller(t, x):
        if t >= 0.05 - 1e-12:
            raise _Boom("sensor cable cut")
        return np.ones(1)

    with pytest.raises(SimulationError, match="controller raised _Boom") as e:
        simulate(_Drift(), [0.0], 0.1, 0.01, controller, progress=False)
    err = e.value
    assert isinstance(err.__cause__, _Boom)
    tr = err.trajectory
    assert tr is not None and len(tr) == 5  # t = 0, ..., 0.04 were logged
    assert np.allclose(tr.t, np.arange(5) * 0.01)
    assert np.allclose(tr.x[:, 0], tr.t)  # ẋ = u = 1
    assert err.t == pytest.approx(0.05)


def test_controller_exception_inside_a_split_step_keeps_the_log():
    class Ctrl:
        rate = 300.0  # 1/rate does not divide dt: ticks fall inside steps
        n = 0

        def __call__(self, t, x):
            self.n += 1
            if self.n == 4:
                raise KeyError("lost")
            return np.zeros(1)

    with pytest.raises(SimulationError, match="KeyError") as e:
        simulate(_Drift(), [0.0], 0.1, 0.01, Ctrl(), progress=False)
    assert isinstance(e.value.__cause__, KeyError)
    assert e.value.trajectory is not None and len(e.value.trajectory) >= 1


def test_complex_and_text_initial_state_refused():
    with pytest.raises(InputError, match="x0 must be real"):
        simulate(_Drift(), [1j], 0.1, 0.01, progress=False)
    with pytest.raises(InputError, match="x0"):
        simulate(_Drift(), ["zero"], 0.1, 0.01, progress=False)
    with pytest.raises(InputError, match="u must be real"):
        simulate(_Drift(), [0.0], 0.1, 0.01, u=[1j], progress=False)
