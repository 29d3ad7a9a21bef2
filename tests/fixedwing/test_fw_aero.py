"""Aerodynamic models: the exercise's formulas, the plug-in interface, options, files."""

from __future__ import annotations

import math

import numpy as np
import pytest

import robodyn.fixedwing as fw
from robodyn.errors import InputError, ModelFileError


def _exercise_coefficients(alpha, beta, ph, qh, rh, da, de, dr):
    """The exercise-5 sheet, typed in independently of techpod()."""
    daR, daL = da, -da
    cD = 0.136022 - 0.673703 * alpha + 5.454566 * alpha**2
    cL = 0.212658 + 10.806029 * alpha - 46.832356 * alpha**2 + 60.601712 * alpha**3
    cm = 0.043501 - 2.969031 * alpha - 106.154115 * qh + 6.130783 * de
    cl = -0.015419 * beta - 0.164692 * ph + 0.011685 * rh + 0.0285 * (daR - daL)
    cn = 0.042987 * beta - 0.083853 * ph - 0.082678 * rh + 0.06 * dr
    return cD, 0.0, cL, cl, cm, cn


def test_techpod_coefficients_match_the_exercise():
    m = fw.techpod().aero
    rng = np.random.default_rng(1)
    for _ in range(50):
        args = rng.uniform(-0.3, 0.3, 8)
        assert np.allclose(m(*args), _exercise_coefficients(*args), atol=1e-14)


def test_techpod_forces_by_hand():
    """Straight flight at α, no rates: lift and drag rotated from stability to body axes."""
    ac = fw.techpod()
    V, a = 13.0, 0.05
    v = np.array([V * math.cos(a), 0.0, V * math.sin(a)])
    u = np.array([0.4, 0.0, 0.1, 0.0])
    F, M, (V_, a_, b_) = fw.aero_forces(ac, v, np.zeros(3), u, 1.225)
    qS = 0.5 * 1.225 * V**2 * 0.47
    cD, _, cL, _, cm, _ = _exercise_coefficients(a, 0, 0, 0, 0, 0, 0.1 * math.radians(20), 0)
    D, L = qS * cD, qS * cL
    assert F[0] == pytest.approx(-D * math.cos(a) + L * math.sin(a) + 0.4 * 14.721734, rel=1e-12)
    assert F[2] == pytest.approx(-D * math.sin(a) - L * math.cos(a), rel=1e-12)
    assert M[1] == pytest.approx(qS * 0.18 * cm, rel=1e-12)
    assert (V_, a_, b_) == pytest.approx((V, a, 0.0))


def test_aileron_sign_convention():
    """Positive normalized aileron = right aileron +δa, left −δa: a positive rolling moment."""
    ac = fw.techpod()
    _, M, _ = fw.aero_forces(ac, [13.0, 0, 0], [0, 0, 0], [0, 1.0, 0, 0], 1.225)
    qS = 0.5 * 1.225 * 169 * 0.47
    assert M[0] == pytest.approx(qS * 2.59 * 0.0285 * 2 * math.radians(20), rel=1e-12)


def _exercise_forces_moments(v_air, omega, u, rho=1.225):
    """Exercise 5's F_A + thrust and M_A in body axes, written out from the course notes
    (shared/course/exercises.md), without robodyn's aerodynamics."""
    S, b, c, Vref, dmax = 0.47, 2.59, 0.180, 14.0, np.radians(20.0)
    ur, vr, wr = v_air
    p, q, r = omega
    V = np.sqrt(ur**2 + vr**2 + wr**2)
    alpha, beta = np.arctan2(wr, ur), np.arcsin(vr / V)
    ph, qh, rh = p * b / (2 * Vref), q * c / (2 * Vref), r * b / (2 * Vref)  # body rates
    da, de, dr = u[1] * dmax, u[2] * dmax, u[3] * dmax
    cD, cY, cL, cl, cm, cn = _exercise_coefficients(alpha, beta, ph, qh, rh, da, de, dr)
    qbar_S = 0.5 * rho * V**2 * S
    ca, sa = np.cos(alpha), np.sin(alpha)
    H_S2B = np.array([[ca, 0.0, -sa], [0.0, 1.0, 0.0], [sa, 0.0, ca]])
    F = qbar_S * H_S2B @ np.array([-cD, cY, -cL]) + np.array([14.721734 * u[0], 0.0, 0.0])
    M = qbar_S * np.array([b * cl, c * cm, b * cn])  # body axes, no rotation
    return F, M, (V, alpha, beta)


def _random_flight(rng, any_direction=False):
    if any_direction:  # air from any direction, α over the full circle
        v = rng.normal(0.0, 10.0, 3)
    else:
        V, a, b = rng.uniform(8.0, 25.0), rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3)
        v = V * np.array([np.cos(a) * np.cos(b), np.sin(b), np.sin(a) * np.cos(b)])
    omega = rng.uniform(-2.0, 2.0, 3)
    u = np.r_[rng.uniform(0.0, 1.0), rng.uniform(-1.0, 1.0, 3)]
    return v, omega, u


@pytest.mark.parametrize("any_direction", [False, True], ids=["flight", "any-direction"])
def test_techpod_forces_and_moments_are_exercise_5(any_direction):
    """techpod() is exercise 5's model: forces from stability axes through H_S2B, moment
    coefficients in body axes, p̂ q̂ r̂ from the body rates over 14 m/s (1e-12)."""
    ac = fw.techpod()
    rng = np.random.default_rng(5 + any_direction)
    for _ in range(200):
        v, omega, u = _random_flight(rng, any_direction)
        F, M, (V, a, b) = fw.aero_forces(ac, v, omega, u, 1.225)
        F_ex, M_ex, (V_ex, a_ex, b_ex) = _exercise_forces_moments(v, omega, u)
        np.testing.assert_allclose(F, F_ex, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(M, M_ex, rtol=1e-12, atol=1e-12)
        assert (V, a, b) == pytest.approx((V_ex, a_ex, b_ex), rel=1e-14, abs=1e-15)


def test_techpod_dynamics_python_and_compiled_are_exercise_5():
    """The whole ẋ, Python reference and compiled kernel, against the exercise's model with
    the rigid-body equations written out (no wind: body velocity = air velocity)."""
    from robodyn.fixedwing._kernels import f_euler, pack

    ac = fw.techpod()
    P, AP, TP = pack(ac)
    J = np.diag([0.1512 * 1.1, 0.2785 * 1.4, 0.3745 * 1.4])
    rng = np.random.default_rng(7)
    out, co = np.empty(12), np.empty(6)
    for _ in range(100):
        v, omega, u = _random_flight(rng)
        phi, th, psi = rng.uniform(-0.5, 0.5, 3)
        x = np.r_[v, omega, phi, th, psi, rng.normal(0, 50, 2), -100.0]
        F, M, _ = _exercise_forces_moments(v, omega, u)
        C = fw.eom.rotation_ned_body(phi, th, psi)
        vdot = F / 2.65 + C.T @ [0.0, 0.0, 9.81] - np.cross(omega, v)
        wdot = np.linalg.solve(J, M - np.cross(omega, J @ omega))
        f_euler(P, AP, TP, x, u, np.zeros(3), out, co)
        for got in (fw.dynamics(ac, x, u), out):
            np.testing.assert_allclose(got[0:3], vdot, rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(got[3:6], wdot, rtol=1e-12, atol=1e-12)


def test_body_axis_moments_and_rates():
    """At α ≠ 0 a pure body roll rate gives the p̂ terms of c_l and c_n, unrotated."""
    ac = fw.techpod()
    a, p = 0.1, 0.5
    _, M, _ = fw.aero_forces(ac, [13 * math.cos(a), 0, 13 * math.sin(a)], [p, 0.0, 0.0],
                             [0, 0, 0, 0], 1.225)
    qSb = 0.5 * 1.225 * 169 * 0.47 * 2.59
    ph = 2.59 * p / (2 * 14.0)
    assert M[0] == pytest.approx(qSb * -0.164692 * ph, rel=1e-12)
    assert M[2] == pytest.approx(qSb * -0.083853 * ph, rel=1e-12)


def test_stability_axis_variant_rotates_moments_and_rates():
    """moment_axes="stability": at α ≠ 0 a pure stability-axis roll rate gives only the p̂
    terms of c_l and c_n, rotated to body axes; the forces are the exercise's."""
    ac = fw.techpod(moment_axes="stability")
    a = 0.1
    ps = 0.5
    omega = np.array([ps * math.cos(a), 0.0, ps * math.sin(a)])  # p_s = 0.5, r_s = 0
    v = [13 * math.cos(a), 0, 13 * math.sin(a)]
    F, M, _ = fw.aero_forces(ac, v, omega, [0, 0, 0, 0], 1.225)
    qSb = 0.5 * 1.225 * 169 * 0.47 * 2.59
    ph = 2.59 * ps / (2 * 14.0)
    ls, ns = qSb * -0.164692 * ph, qSb * -0.083853 * ph
    assert M[0] == pytest.approx(math.cos(a) * ls - math.sin(a) * ns, rel=1e-12)
    assert M[2] == pytest.approx(math.sin(a) * ls + math.cos(a) * ns, rel=1e-12)
    np.testing.assert_allclose(F, _exercise_forces_moments(v, omega, [0, 0, 0, 0])[0],
                               rtol=1e-12, atol=1e-12)
    with pytest.raises(InputError, match="moment_axes"):
        fw.techpod(moment_axes="wind")


def test_beard_plugin_equals_coefficient_model_with_options():
    plug = fw.BeardMcLainAero()
    cm = plug.as_coefficient_model()
    rng = np.random.default_rng(2)
    for _ in range(100):
        args = rng.uniform(-0.8, 0.8, 8)
        assert np.allclose(plug(*args), cm(*args), atol=1e-13)
    # the stall blend tends to the flat plate well past α0
    CL = plug(1.2, 0, 0, 0, 0, 0, 0, 0)[2]
    assert CL == pytest.approx(2 * math.sin(1.2) ** 2 * math.cos(1.2), rel=1e-6)


def test_alpha_table_option_interpolates():
    grid = np.array([-0.2, 0.0, 0.2])
    vals = np.full((6, 3), np.nan)
    vals[2] = [-1.0, 0.2, 1.4]
    m = fw.CoefficientModel.from_dict({"CL": {"alpha": [5.0]}, "CD": {"alpha": [0.05]}},
                                      alpha_table=(grid, vals))
    c = m(0.1, 0, 0, 0, 0, 0, 0, 0)
    assert c[2] == pytest.approx(0.8) and c[0] == pytest.approx(0.05)
    # the compiled kernel reads the same table
    from robodyn.fixedwing._kernels import aero_coeffs

    out = np.empty(6)
    aero_coeffs(m.kernel_params(), 0.1, 0, 0, 0, 0, 0, 0, 0, out)
    assert np.allclose(out, c)


def test_any_callable_is_a_plugin_and_trims():
    """A user function through the plug-in interface runs in the dynamics and the trim."""
    base = fw.techpod()

    def my_model(alpha, beta, ph, qh, rh, da, de, dr):
        cL = 0.3 + 5.5 * alpha
        cD = 0.03 + cL**2 / (math.pi * 0.8 * base.aspect_ratio)
        return (cD, -0.3 * beta, cL, -0.05 * beta - 0.4 * ph + 0.1 * da,
                0.02 - 1.0 * alpha - 10.0 * qh + 1.2 * de, 0.05 * beta - 0.1 * rh + 0.05 * dr)

    ac = base.replace(aero=my_model, name="custom")
    r = fw.trim(ac, 13.0)
    assert r.residual < 1e-9
    assert np.abs(fw.dynamics(ac, r.state, r.inputs)[:6]).max() < 1e-9
    with pytest.raises(InputError, match="kernel_params"):
        fw.rollout(ac, r.state, 1.0, inputs=r.inputs)


def test_stall_angle_of_the_techpod():
    # dc_L/dα = 10.806029 − 93.664712 α + 181.805136 α² = 0, smaller root
    a = (93.664712 - math.sqrt(93.664712**2 - 4 * 181.805136 * 10.806029)) / (2 * 181.805136)
    assert fw.stall_angle(fw.techpod().aero) == pytest.approx(a, abs=1e-7)


def test_toml_round_trip(tmp_path):
    for ac in (fw.techpod(), fw.techpod(moment_axes="stability"), fw.aerosonde()):
        p = tmp_path / f"{ac.name}.toml"
        p.write_text(fw.aircraft_to_toml(ac))
        back = fw.load_aircraft(p)
        rng = np.random.default_rng(3)
        for _ in range(5):
            x = np.concatenate([[15.0], rng.normal(0, 0.3, 11)])
            u = rng.uniform(0, 1, 4)
            assert np.allclose(fw.dynamics(ac, x, u), fw.dynamics(back, x, u), atol=1e-12)


def test_file_errors(tmp_path):
    with pytest.raises(ModelFileError):
        fw.load_aircraft(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\nmass = 1.0\n')
    with pytest.raises(ModelFileError, match="aero"):
        fw.load_aircraft(bad)
    bad.write_text("mass = [")
    with pytest.raises(ModelFileError, match="TOML"):
        fw.load_aircraft(bad)
    with pytest.raises(InputError, match="unknown coefficient"):
        fw.CoefficientModel.from_dict({"CZ": {"alpha": [1.0]}})


def test_yaml_when_available(tmp_path):
    yaml = pytest.importorskip("yaml")
    p = tmp_path / "techpod.yaml"
    p.write_text(yaml.safe_dump(fw.aircraft_to_dict(fw.techpod())))
    assert fw.load_aircraft(p).mass == 2.65


def test_invalid_aircraft_parameters():
    with pytest.raises(InputError, match="mass"):
        fw.techpod().replace(mass=-1.0)
    with pytest.raises(InputError, match="positive definite"):
        fw.techpod().replace(Ixz=1.0)
