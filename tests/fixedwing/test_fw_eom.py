"""Equations of motion: compiled = reference, Euler = quaternion, wind models, rigid-body facts."""

from __future__ import annotations

import math

import numpy as np
import pytest

import robodyn.fixedwing as fw
from robodyn.errors import InputError
from robodyn.fixedwing._kernels import f_euler, pack
from robodyn.sim.system import System

AIRCRAFT = [fw.techpod(), fw.techpod(moment_axes="stability"), fw.aerosonde()]
IDS = ["techpod", "techpod-stability-axes", "aerosonde"]


def _random_state(rng, V=15.0):
    x = rng.normal(0, 0.3, 12)
    x[0] = V + rng.normal()
    x[9:12] = rng.normal(0, 50, 3)
    x[11] = -abs(x[11]) - 100
    return x


@pytest.mark.parametrize("ac", AIRCRAFT, ids=IDS)
def test_compiled_dynamics_equal_reference(ac):
    P, AP, TP = pack(ac)
    rng = np.random.default_rng(0)
    out, co = np.empty(12), np.empty(6)
    for i in range(60):
        x = _random_state(rng)
        if i >= 50:  # air from behind (u < 0): both take α = atan2(w, u)
            x[0] = -x[0]
        u = rng.uniform(-1, 1, 4)
        u[0] = abs(u[0])
        w = rng.normal(0, 3, 3)
        f_euler(P, AP, TP, x, u, w, out, co)
        assert np.allclose(out, fw.dynamics(ac, x, u, w), rtol=1e-12, atol=1e-12)


def test_alpha_is_atan2_also_for_complex_steps():
    """α = atan2(w, u) in the reference; its complex-step branch agrees with the real one."""
    ac = fw.techpod()
    for v in ([-12.0, 0.5, 2.0], [-12.0, 0.5, -2.0], [12.0, 0.5, -2.0]):
        a = fw.aero_forces(ac, v, [0.1, 0.2, 0.3], [0.5, 0, 0, 0], 1.225)[2][1]
        assert a == pytest.approx(math.atan2(v[2], v[0]), abs=1e-15)
        vc = np.array(v, dtype=complex)
        vc[2] += 1e-30j
        ac_ = fw.aero_forces(ac, vc, [0.1, 0.2, 0.3], [0.5, 0, 0, 0], 1.225)[2][1]
        assert ac_.real == pytest.approx(a, abs=1e-15)
        assert ac_.imag / 1e-30 == pytest.approx(v[0] / (v[0] ** 2 + v[2] ** 2), rel=1e-12)


def test_isa_density_aircraft_compiled_equals_reference():
    ac = fw.techpod().replace(rho=None)
    P, AP, TP = pack(ac)
    x = _random_state(np.random.default_rng(1))
    x[11] = -2500.0
    out, co = np.empty(12), np.empty(6)
    f_euler(P, AP, TP, x, np.array([0.5, 0.1, 0.0, 0.0]), np.zeros(3), out, co)
    assert np.allclose(out, fw.dynamics(ac, x, [0.5, 0.1, 0.0, 0.0]), rtol=1e-6)


def test_aircraft_is_a_system():
    ac = fw.techpod()
    assert isinstance(ac, System) and isinstance(fw.FixedWing(ac), System)
    assert ac.f(0.0, np.r_[13.0, np.zeros(11)], np.zeros(4)).shape == (12,)


def test_free_fall_and_rigid_body_without_aerodynamics():
    """No aero and no thrust: v̇ = g_B − ω × v, Euler's equations J ω̇ = −ω × J ω."""
    zero = lambda *a: (0.0,) * 6  # noqa: E731
    ac = fw.aerosonde().replace(aero=zero, propulsion=lambda d, V, r: 0.0)
    x = np.array([10.0, 1.0, -2.0, 0.3, -0.2, 0.5, 0.2, 0.3, 0.4, 0, 0, -50])
    d = fw.dynamics(ac, x, np.zeros(4))
    C = fw.eom.rotation_ned_body(*x[6:9])
    v, w = x[0:3], x[3:6]
    assert np.allclose(d[0:3], C.T @ [0, 0, 9.81] - np.cross(w, v))
    J = ac.inertia
    assert np.allclose(J @ d[3:6], -np.cross(w, J @ w))
    # E⁻¹: the Euler rates reproduce ω through E(φ, θ)
    phi, th = x[6], x[7]
    E = np.array([[1, 0, -math.sin(th)], [0, math.cos(phi), math.sin(phi) * math.cos(th)],
                  [0, -math.sin(phi), math.cos(phi) * math.cos(th)]])
    assert np.allclose(E @ d[6:9], w)
    assert np.allclose(d[9:12], C @ v)


def test_energy_is_conserved_without_aerodynamics():
    zero = lambda *a: (0.0,) * 6  # noqa: E731
    ac = fw.aerosonde().replace(aero=zero, propulsion=lambda d, V, r: 0.0)
    x0 = np.array([10.0, 1.0, -2.0, 0.3, -0.2, 0.5, 0.2, 0.3, 0.4, 0, 0, -50])
    tr = fw.simulate(ac, x0, 2.0, 0.002, u=np.zeros(4))

    def energy(x):
        J = ac.inertia
        return (0.5 * ac.mass * x[0:3] @ x[0:3] + 0.5 * x[3:6] @ J @ x[3:6]
                + ac.mass * 9.81 * -x[11])

    assert abs(energy(tr.x[-1]) - energy(x0)) < 1e-7 * abs(energy(x0))


def test_quaternion_variant_agrees_with_euler():
    ac = fw.techpod()
    r = fw.trim(ac, 13.0)
    x0 = r.state.copy()
    x0[3:6] += (0.3, -0.2, 0.4)
    x0[6:9] = (0.3, 0.1, 1.0)
    sys_e = fw.FixedWing(ac)
    sys_q = fw.FixedWing(ac, attitude="quaternion")
    te = fw.simulate(sys_e, x0, 3.0, 0.002, u=r.inputs)
    tq = fw.simulate(sys_q, fw.euler_to_quat_state(x0), 3.0, 0.002, u=r.inputs)
    xq = tq.x[-1]
    assert abs(np.linalg.norm(xq[6:10]) - 1) < 1e-12
    assert np.allclose(fw.euler_to_quat_state(te.x[-1])[6:10], xq[6:10], atol=1e-8)
    assert np.allclose(te.x[-1][:6], xq[:6], atol=1e-8)
    assert np.allclose(te.x[-1][9:], xq[10:], atol=1e-7)
    d = np.linspace(-0.05, 0.05, 12)
    assert np.allclose(sys_q.difference(xq, sys_q.integrate(xq, d)), d, atol=1e-12)


def test_constant_wind_drifts_the_trimmed_aircraft():
    """Trim in the air mass; with wind w the ground track moves at V + w, air data unchanged."""
    ac = fw.techpod()
    r = fw.trim(ac, 13.0)
    wind = np.array([2.0, -3.0, 0.0])
    x0 = r.state.copy()
    C = fw.eom.rotation_ned_body(*x0[6:9])
    x0[0:3] += C.T @ wind  # inertial velocity = air velocity + wind, in body axes
    tr = fw.rollout(ac, x0, 10.0, inputs=r.inputs, wind=wind)
    V, a, _ = fw.air_data(ac, tr.x[-1], wind)
    assert V == pytest.approx(13.0, abs=1e-9) and a == pytest.approx(r.alpha, abs=1e-9)
    assert np.allclose(tr.x[-1, 9:11], (10 * (13 * math.cos(r.theta - r.alpha) + 2.0), -30.0),
                       atol=1e-6)


def test_wind_shear_profile():
    s = fw.WindShear(5.0, 10.0, heading=math.pi / 2)
    w, g = s(0.0, np.array([0, 0, -80.0]))
    assert np.allclose(w, [0, 5.0 * 8 ** (1 / 7), 0], atol=1e-12) and not g.any()
    assert not s(0.0, np.array([0, 0, 0.0]))[0].any()
    both = s + fw.ConstantWind([1.0, 0, 0])
    assert np.allclose(both(0.0, np.array([0, 0, -10.0]))[0], [1.0, 5.0, 0], atol=1e-12)


def test_dryden_statistics():
    """Variance σ² on each axis, u-autocorrelation σ² exp(−Vτ/L), v-autocorrelation
    σ² (1 − Vτ/(2L)) exp(−Vτ/L) (MIL-F-8785C Dryden forms)."""
    V = 20.0
    g = fw.DrydenTurbulence(airspeed=V, sigma=(1.5, 1.0, 0.7), lengths=(100.0, 100.0, 50.0),
                            duration=4000.0, dt=0.05, seed=7)
    s = g.gusts
    assert s.std(axis=0) == pytest.approx([1.5, 1.0, 0.7], rel=0.06)
    for lag_s in (1.0, 5.0):
        k = int(lag_s / 0.05)
        ru = np.mean((s[:-k, 0]) * (s[k:, 0]))
        rv = np.mean((s[:-k, 1]) * (s[k:, 1]))
        assert ru == pytest.approx(1.5**2 * math.exp(-V * lag_s / 100.0), abs=0.12)
        x = V * lag_s / 100.0
        assert rv == pytest.approx(1.0 * (1 - x / 2) * math.exp(-x), abs=0.08)
    # deterministic for a seed, held outside the grid, used by the dynamics
    g2 = fw.DrydenTurbulence(airspeed=V, duration=10.0, seed=3)
    assert np.array_equal(g2(4.2, None)[1], fw.DrydenTurbulence(airspeed=V, duration=10.0,
                                                                 seed=3)(4.2, None)[1])
    sys = fw.FixedWing(fw.techpod(), wind=g2)
    r = fw.trim(fw.techpod(), 13.0)
    assert not np.allclose(sys.f(1.0, r.state, r.inputs), 0.0, atol=1e-6)
    with pytest.raises(InputError, match="preset"):
        fw.DrydenTurbulence(airspeed=10.0, preset="stormy")
