"""The compiled rollout kernel against the reference path (Python controller objects and
``Multirotor.step`` per control period), over seconds of flight; batched == looped; the
allocation fast path against the general redistributed pseudo-inverse."""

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
from robodyn.rotorcraft.allocation import _ALL4, _bounded, allocate

QUADM = quadrotor(motor_time_constant=0.03, omega_max=2300.0)
HEXA = hexacopter()


def _reference(v, ctrl, x0, T, substeps):
    """Python-level loop: controller(t, x) at its rate, then the vehicle's own step."""
    dt = 1.0 / ctrl.rate
    x, xs, us = np.array(x0, float), [np.array(x0, float)], []
    for k in range(round(T / dt)):
        u = ctrl(k * dt, x)
        x = v.step(x, u, dt, substeps=substeps, t=k * dt)
        xs.append(x)
        us.append(u)
    return np.array(xs), np.array(us)


@pytest.mark.parametrize("make, v, x0", [
    (lambda v: GeometricController(v, Circle(radius=0.8, period=3.0, center=(0, 0, 1))),
     QUADM, (0.8, 0.0, 1.0)),
    (lambda v: CourseCascade(v, Step((0, 0, 1), (1.0, -0.5, 1.5), 0.5)), HEXA, (0, 0, 1)),
    (lambda v: ThrustVectorController(v, Circle(radius=1.0, period=4.0, center=(0, 0, 1),
                                                yaw="tangent")), HEXA, (1.0, 0, 1.0)),
])
def test_compiled_rollout_equals_reference_loop(make, v, x0):
    ctrl = make(v)
    xs0 = v.hover_state(x0)
    res = rollout(v, ctrl, xs0, 3.0, substeps=2)
    xr, ur = _reference(v, ctrl, xs0, 3.0, 2)
    assert res.x.shape == xr.shape
    np.testing.assert_allclose(res.x, xr, rtol=0, atol=1e-9)
    np.testing.assert_allclose(res.u, ur, rtol=1e-12, atol=1e-9)
    # it flew somewhere (not a trivially constant state)
    assert np.ptp(res.x[:, 0]) > 0.3


def test_batched_equals_looped_serial_and_parallel():
    ctrl = GeometricController(QUADM, Circle(radius=0.8, period=3.0, center=(0, 0, 1)))
    rng = np.random.default_rng(5)
    X0 = np.array([QUADM.hover_state((0.8, 0, 1) + 0.1 * rng.normal(size=3)) for _ in range(5)])
    par = rollout(QUADM, ctrl, X0, 2.0, log_every=5, parallel=True)
    ser = rollout(QUADM, ctrl, X0, 2.0, log_every=5, parallel=False)
    assert np.array_equal(par.x, ser.x) and np.array_equal(par.u, ser.u)
    for i in range(5):
        one = rollout(QUADM, ctrl, X0[i], 2.0, log_every=5)
        assert np.array_equal(par.x[:, i], one.x)
    fin = rollout(QUADM, ctrl, X0, 2.0, log_every=0)
    assert np.array_equal(fin.x[-1], par.x[-1])
    # runs longer than one reference table chunk (512 steps) stay identical to the loop
    long = rollout(QUADM, ctrl, X0[:2], 6.0, log_every=0)
    xr, _ = _reference(QUADM, ctrl, X0[1], 6.0, 2)
    np.testing.assert_allclose(long.x[-1, 1], xr[-1], rtol=0, atol=1e-9)


def test_allocation_fast_path_equals_redistributed_pseudo_inverse():
    rng = np.random.default_rng(3)
    for v in (QUADM, HEXA):
        ctrl = GeometricController(v, Circle(radius=1.0, period=4.0))
        a = ctrl.allocator
        w0 = v.hover_rotor_speeds()
        for _ in range(50):
            w2 = (w0 * rng.uniform(0.7, 1.2, v.n_rotors)) ** 2
            U = a.A @ w2
            fast, tmp = np.empty(v.n_rotors), np.zeros((2, max(v.n_rotors, 4)))
            allocate(a.A, a.P, U, a.lo, a.hi, a.mode, fast, tmp)
            slow, fixed = np.empty(v.n_rotors), np.zeros(v.n_rotors, bool)
            assert _bounded(a.A, U, _ALL4, a.lo, a.hi, slow, fixed)
            np.testing.assert_allclose(fast, slow, rtol=1e-9)
            np.testing.assert_allclose(a.A @ fast, U, rtol=1e-10, atol=1e-12)


def test_rollout_rejects_bad_wind_step_and_wind_enters():
    ctrl = GeometricController(HEXA, Circle(radius=1.0, period=4.0, center=(0, 0, 1)))
    with pytest.raises(InputError, match="wind_dt"):
        rollout(HEXA, ctrl, HEXA.hover_state((1, 0, 1)), 1.0, wind_dt=0.0)
    hd = hexacopter(frame_drag=(0.1, 0.1, 0.1))
    c2 = GeometricController(hd, Circle(radius=1.0, period=4.0, center=(0, 0, 1)))
    calm = rollout(hd, c2, hd.hover_state((1, 0, 1)), 1.0)
    windy = rollout(hd, c2, hd.hover_state((1, 0, 1)), 1.0, wind=ConstantWind((3.0, 0, 0)))
    assert np.abs(windy.x[-1, :3] - calm.x[-1, :3]).max() > 1e-3
