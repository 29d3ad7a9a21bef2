"""The structure-of-arrays lane kernel (batches of quadrotors) against the row kernel and the
Python reference loop (controller objects, ``Multirotor.step``), over 3 s of flight: every
controller, with and without motor dynamics, ground effect, rotor and frame drag, wind,
saturated allocations, and the fallback beyond the attitude series."""

from __future__ import annotations

import numpy as np
import pytest

from robodyn.errors import InputError
from robodyn.rotorcraft import (
    Circle,
    ConstantWind,
    CourseCascade,
    GeometricController,
    Step,
    ThrustVectorController,
    hexacopter,
    quadrotor,
    rollout,
)
from robodyn.rotorcraft._lanes import L


def _reference(v, ctrl, x0, T, substeps, wind=None):
    """Python-level loop: controller(t, x) at its rate, then the vehicle's own step."""
    v = v if wind is None else v.with_wind(wind)
    dt = 1.0 / ctrl.rate
    x, xs = np.array(x0, float), [np.array(x0, float)]
    for k in range(round(T / dt)):
        x = v.step(x, ctrl(k * dt, x), dt, substeps=substeps, t=k * dt)
        xs.append(x)
    return np.array(xs)


def _starts(v, center, n, seed=0, spread=0.05):
    rng = np.random.default_rng(seed)
    return np.array([v.hover_state(np.asarray(center) + spread * rng.normal(size=3))
                     for _ in range(n)])


QUADM = quadrotor(motor_time_constant=0.03, omega_max=2300.0)
QUADG = quadrotor(ground_effect=True, rotor_drag=1e-6, frame_drag=(0.02, 0.02, 0.04))


@pytest.mark.parametrize("v, make, center, wind", [
    (QUADM, lambda v: GeometricController(v, Circle(radius=0.8, period=3.0,
                                                    center=(0, 0, 1))), (0.8, 0, 1), None),
    (QUADG, lambda v: CourseCascade(v, Step((0, 0, 0.1), (0.6, -0.4, 0.6), 0.5),
                                    allocation="clip"), (0, 0, 0.1), None),
    (QUADG, lambda v: ThrustVectorController(v, Circle(radius=0.5, period=6.0,
                                                       center=(0, 0, 1), yaw="tangent")),
     (0.5, 0, 1), ConstantWind((0.5, -0.2, 0.0))),
])
def test_lanes_equal_rows_and_reference(v, make, center, wind):
    ctrl = make(v)
    N = L + 3  # two blocks, the second padded
    X0 = _starts(v, center, N)
    kw = dict(substeps=2, wind=wind, log_every=10)
    lanes = rollout(v, ctrl, X0, 3.0, kernel="lanes", **kw)
    rows = rollout(v, ctrl, X0, 3.0, kernel="rows", **kw)
    assert lanes.x.shape == rows.x.shape == (31, N, v.nx)
    np.testing.assert_allclose(lanes.x, rows.x, rtol=0, atol=1e-9)
    np.testing.assert_allclose(lanes.u, rows.u, rtol=1e-12, atol=1e-9)
    for i in (0, N - 1):  # an independent route: the Python objects step by step
        xr = _reference(v, ctrl, X0[i], 3.0, 2, wind)
        np.testing.assert_allclose(lanes.x[:, i], xr[::10], rtol=0, atol=1e-9)
    assert np.ptp(lanes.x[:, :, 0]) > 0.3  # it flew


def test_lanes_saturated_allocation_and_parallel():
    v = quadrotor(motor_time_constant=0.02, omega_max=1.25 * quadrotor().hover_rotor_speeds()[0])
    ctrl = GeometricController(v, Step((0, 0, 1), (2.0, 1.0, 2.0), 0.2))
    X0 = _starts(v, (0, 0, 1), 40, seed=1)
    lanes = rollout(v, ctrl, X0, 3.0, kernel="lanes", parallel=True)
    rows = rollout(v, ctrl, X0, 3.0, kernel="rows", parallel=False)
    # the prioritized allocation saturated (rotors at ω_max) during the manoeuvre
    assert np.isclose(lanes.u, v.params.omega_max).any()
    np.testing.assert_allclose(lanes.x, rows.x, rtol=0, atol=1e-9)
    np.testing.assert_allclose(lanes.u, rows.u, rtol=1e-12, atol=1e-9)
    serial = rollout(v, ctrl, X0, 3.0, kernel="lanes", parallel=False, log_every=0)
    assert np.array_equal(serial.x[-1], lanes.x[-1])
    # "auto" takes the lane kernel for this batch: the same numbers
    assert np.array_equal(rollout(v, ctrl, X0, 3.0, log_every=0).x[-1], lanes.x[-1])


def test_lanes_fast_spin_falls_back_to_rows():
    # 700 rad/s body rate: 3.5 rad per 5 ms sub-step, beyond the attitude series
    v = quadrotor()
    ctrl = GeometricController(v, Circle(radius=0.5, period=4.0, center=(0, 0, 1)))
    X0 = _starts(v, (0.5, 0, 1), 20, seed=2)
    X0[3, 10] = 700.0
    lanes = rollout(v, ctrl, X0, 1.0, kernel="lanes")
    rows = rollout(v, ctrl, X0, 1.0, kernel="rows")
    assert np.isfinite(lanes.x).all()
    assert np.array_equal(lanes.x[:, 3], rows.x[:, 3])  # that vehicle ran on the row kernel
    np.testing.assert_allclose(lanes.x, rows.x, rtol=0, atol=1e-9)
    assert np.array_equal(rollout(v, ctrl, X0, 1.0, kernel="lanes", log_every=0).x[-1],
                          lanes.x[-1])


def test_lanes_kernel_choice_is_checked():
    hexa = hexacopter()
    ctrl = GeometricController(hexa, Circle(radius=1.0, period=4.0))
    with pytest.raises(InputError, match="4 rotors"):
        rollout(hexa, ctrl, hexa.hover_state(), 1.0, kernel="lanes")
    with pytest.raises(InputError, match="kernel"):
        rollout(hexa, ctrl, hexa.hover_state(), 1.0, kernel="simd")
