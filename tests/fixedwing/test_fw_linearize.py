"""Linear models and modes: Jacobians, textbook assembly, simulated responses, the Navion."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import curve_fit

import robodyn.fixedwing as fw

TP = fw.techpod()


@pytest.fixture(scope="module")
def lin13():
    r = fw.trim(TP, 13.0)
    return r, fw.linearize(TP, r)


def test_jacobians_match_complex_step_and_other_step(lin13):
    r, lin = lin13
    Ac, Bc = fw.jacobians(TP, r.state, r.inputs, method="complex")  # exact to rounding
    assert np.allclose(lin.full.A, Ac, rtol=1e-6, atol=1e-7)
    assert np.allclose(lin.full.B, Bc, rtol=1e-6, atol=1e-7)
    # a plain forward difference with a different step, by hand
    f0 = fw.dynamics(TP, r.state, r.inputs)
    h = 1e-5
    for j in (0, 2, 4, 7):
        x = r.state.copy()
        x[j] += h
        assert np.allclose((fw.dynamics(TP, x, r.inputs) - f0) / h, Ac[:, j], atol=3e-4)


def test_turning_trim_jacobians(lin13):
    r = fw.trim(TP, 13.0, turn_radius=80.0)
    lin = fw.linearize(TP, r, method="complex")
    A, B = fw.jacobians(TP, r.state, r.inputs, step=1e-5)
    assert np.allclose(lin.full.A, A, atol=1e-6) and np.allclose(lin.full.B, B, atol=1e-6)


def test_split_and_alpha_beta_forms(lin13):
    r, lin = lin13
    A = lin.full.A
    # straight flight: the longitudinal and lateral blocks decouple
    lon, lat = [0, 2, 4, 7], [1, 3, 5, 6]
    assert np.abs(A[np.ix_(lon, lat)]).max() < 1e-8 and np.abs(A[np.ix_(lat, lon)]).max() < 1e-8
    # (V, α) and (β) forms are similarity transforms: same eigenvalues
    assert np.allclose(np.sort_complex(np.linalg.eigvals(lin.longitudinal.A)),
                       np.sort_complex(np.linalg.eigvals(lin.longitudinal_alpha.A)))
    assert np.allclose(np.sort_complex(np.linalg.eigvals(lin.lateral.A)),
                       np.sort_complex(np.linalg.eigvals(lin.lateral_beta.A)))
    # and the (V, α) model predicts the actual V̇, α̇ of a small perturbation
    x = r.state.copy()
    dV, da = 1e-4, 1e-5
    V, a = 13.0 + dV, r.alpha + da
    x[0], x[2] = V * math.cos(a), V * math.sin(a)
    d = fw.dynamics(TP, x, r.inputs)
    Vdot = (x[0] * d[0] + x[2] * d[2]) / V
    adot = (x[0] * d[2] - x[2] * d[0]) / (x[0] ** 2 + x[2] ** 2)
    pred = lin.longitudinal_alpha.A @ [dV, da, 0, 0]
    assert Vdot == pytest.approx(pred[0], rel=1e-3) and adot == pytest.approx(pred[1], rel=1e-3)


@pytest.mark.parametrize("ac, V", [(TP, 13.0), (fw.aerosonde(), 25.0)],
                         ids=["techpod", "aerosonde"])
def test_assembly_from_dimensional_derivatives(ac, V):
    """Textbook route: derivatives of the forces alone + the kinematic terms = numerical A."""
    r = fw.trim(ac, V)
    lin = fw.linearize(ac, r, method="complex")
    d = fw.dimensional_derivatives(ac, r)
    x = r.state
    Al = fw.longitudinal_from_derivatives(d, x[0], r.theta, x[2], ac.gravity)
    At = fw.lateral_from_derivatives(d, x[0], r.theta, x[2], ac.gravity, ac.Ixx, ac.Izz, ac.Ixz)
    assert np.allclose(Al, lin.longitudinal.A, atol=1e-6)
    assert np.allclose(At, lin.lateral.A, atol=1e-6)


def test_mode_identification_and_metrics(lin13):
    r, lin = lin13
    m = fw.modes(lin)
    assert list(m) == ["short_period", "phugoid", "roll", "spiral", "dutch_roll"]
    sp, ph = m.short_period, m.phugoid
    assert sp.natural_frequency > 5 * ph.natural_frequency
    assert sp.oscillatory and ph.oscillatory and m.dutch_roll.oscillatory
    assert not m.roll.oscillatory and not m.spiral.oscillatory
    assert abs(m.roll.eigenvalue.real) > 10 * abs(m.spiral.eigenvalue.real)
    lam = ph.eigenvalue
    assert ph.natural_frequency == pytest.approx(abs(lam))
    assert ph.damping == pytest.approx(-lam.real / abs(lam))
    assert ph.period == pytest.approx(2 * math.pi / lam.imag)
    assert ph.time_to_half == pytest.approx(math.log(2) / -lam.real)
    assert math.isinf(ph.time_to_double)
    ev = np.linalg.eigvals(lin.longitudinal.A)
    assert np.min(np.abs(ev - lam)) < 1e-12
    assert "dutch_roll" in m.table()
    assert fw.modes(TP, r).phugoid.eigenvalue == pytest.approx(lam, rel=1e-6)


def _fit_damped(t, y, w0, s0):
    def model(t, A, s, w, ph, c0, c1):
        return A * np.exp(s * t) * np.cos(w * t + ph) + c0 + c1 * t

    p0 = [np.abs(y).max(), s0, w0, 0.0, 0.0, 0.0]
    p, _ = curve_fit(model, t, y, p0=p0, maxfev=20000)
    return p[1], abs(p[2])


def _zero_crossing_period(t, y):
    z = np.nonzero(np.diff(np.sign(y)) != 0)[0]
    tz = t[z] - y[z] * (t[z + 1] - t[z]) / (y[z + 1] - y[z])
    return 2 * np.mean(np.diff(tz))


def test_simulated_perturbations_follow_the_modes(lin13):
    """Excite each longitudinal mode along its eigenvector, simulate the *nonlinear* model,
    and measure frequency and damping from the time response (within 5 %)."""
    r, lin = lin13
    m = fw.modes(lin)
    for name, amp, T, dt in (("phugoid", 0.1, 30.0, 0.01), ("short_period", 0.02, 0.8, 0.0005)):
        mode = m[name]
        vec = np.real(mode.eigenvector / mode.eigenvector[np.argmax(np.abs(mode.eigenvector))])
        x0 = r.state.copy()
        x0[[0, 2, 4, 7]] += amp * vec
        tr = fw.rollout(TP, x0, T, dt=dt, inputs=r.inputs)
        k = int(np.argmax(np.abs(vec)))
        y = tr.x[:, [0, 2, 4, 7][k]] - r.state[[0, 2, 4, 7][k]]
        # initial guesses from the signal itself, not from the linear model
        if name == "phugoid":
            w_guess = 2 * math.pi / _zero_crossing_period(tr.t, y - y.mean())
        else:
            w_guess = 5.0
        s, w = _fit_damped(tr.t, y, w_guess, -1.0 if name == "phugoid" else -10.0)
        wn, zeta = math.hypot(s, w), -s / math.hypot(s, w)
        assert wn == pytest.approx(mode.natural_frequency, rel=0.05), name
        assert zeta == pytest.approx(mode.damping, rel=0.05), name


# Navion, Nelson, *Flight Stability and Automatic Control* (2nd ed., 1998), sea level,
# u0 = 176 ft/s (English units, g = 32.2 ft/s²). Longitudinal derivatives (Table/Example 4.x):
NAVION_LON = {"X_u": -0.045, "X_w": 0.036, "Z_u": -0.369, "Z_w": -2.02, "M_u": 0.0,
              "M_w": -0.05, "M_wdot": -0.0051, "M_q": -2.05}
# reported roots: short period -2.51 ± 2.59 i, phugoid -0.017 ± 0.213 i
NAVION_LON_ROOTS = {"short_period": complex(-2.51, 2.59), "phugoid": complex(-0.017, 0.213)}
# lateral (Example 5.x): Y_β = -45.72 ft/s², L_β = -15.982, L_p = -8.402, L_r = 2.193,
# N_β = 4.495, N_p = -0.35, N_r = -0.76 (1/s², 1/s); reported roots: spiral -0.0087,
# roll -8.433, Dutch roll -0.486 ± 2.334 i.
NAVION_LAT = {"Y_v": -45.72 / 176, "L_v": -15.982 / 176, "L_p": -8.402, "L_r": 2.193,
              "N_v": 4.495 / 176, "N_p": -0.35, "N_r": -0.76}
NAVION_LAT_ROOTS = {"spiral": -0.0087, "roll": -8.433, "dutch_roll": complex(-0.486, 2.334)}


def test_navion_textbook_modes():
    """Modes from the Navion's published derivatives match the roots Nelson reports.

    The numbers were transcribed from the textbook's worked examples (not re-checked
    against a copy in this environment); the lateral roots agree to 3 digits, the
    longitudinal short period to ~1 % (the book rounds through the quartic)."""
    lon = fw.classify_longitudinal(fw.longitudinal_from_derivatives(NAVION_LON, 176.0, g=32.2))
    for name, lam in NAVION_LON_ROOTS.items():
        got = lon[name].eigenvalue
        assert got.real == pytest.approx(lam.real, rel=0.02), name
        assert got.imag == pytest.approx(lam.imag, rel=0.02), name
    lat = fw.classify_lateral(fw.lateral_from_derivatives(NAVION_LAT, 176.0, g=32.2))
    assert lat["spiral"].eigenvalue.real == pytest.approx(NAVION_LAT_ROOTS["spiral"], rel=0.01)
    assert lat["roll"].eigenvalue.real == pytest.approx(NAVION_LAT_ROOTS["roll"], rel=0.01)
    dr = lat["dutch_roll"].eigenvalue
    assert dr.real == pytest.approx(-0.486, rel=0.01) and dr.imag == pytest.approx(2.334, rel=0.01)
    assert lat["dutch_roll"].natural_frequency == pytest.approx(math.hypot(0.486, 2.334), rel=0.01)


def test_static_stability_of_the_techpod(lin13):
    r, _ = lin13
    s = fw.static_stability(TP, r)
    a = r.alpha
    assert s.C_m_alpha == pytest.approx(-2.969031, abs=1e-6)
    assert s.C_L_alpha == pytest.approx(10.806029 - 2 * 46.832356 * a + 3 * 60.601712 * a * a,
                                        rel=1e-7)
    assert s.static_margin == pytest.approx(2.969031 / s.C_L_alpha, rel=1e-7)
    assert s.neutral_point == pytest.approx(-s.static_margin * 0.18)
    assert s.C_n_beta > 0 and s.C_l_beta < 0  # weathercock and dihedral stable


def test_overdamped_pairs_and_coupled_lateral():
    # an overdamped "short period" of two real roots
    A = np.diag([-0.01, -0.02, -3.0, -5.0]).astype(float)
    m = fw.classify_longitudinal(A)
    assert m["short_period"].natural_frequency == pytest.approx(math.sqrt(15.0))
    assert m["short_period"].damping == pytest.approx(8 / (2 * math.sqrt(15.0)))
    with pytest.raises(fw.modes.__globals__["InputError"]):
        fw.classify_lateral(np.eye(3))


def test_techpod_modes_exercise_model_and_stability_axis_variant(lin13):
    """Exercise 5's body-axis moments and rates against the stability-axis variant: the same
    level trim and longitudinal modes; the lateral modes move, the spiral most."""
    r, lin = lin13
    var = fw.techpod(moment_axes="stability")
    rv = fw.trim(var, 13.0)
    assert np.allclose(rv.state, r.state, atol=1e-12)
    assert np.allclose(rv.inputs, r.inputs, atol=1e-12)
    m, mv = fw.modes(lin), fw.modes(fw.linearize(var, rv))
    for name in ("short_period", "phugoid"):
        assert m[name].eigenvalue == pytest.approx(mv[name].eigenvalue, rel=1e-9)
    # all stable; the spiral slower in the exercise's model (−0.0415 vs −0.0662 1/s)
    assert all(mode.eigenvalue.real < 0 for mode in m.values())
    assert m.spiral.eigenvalue.real == pytest.approx(-0.04152, abs=5e-5)
    assert mv.spiral.eigenvalue.real == pytest.approx(-0.06623, abs=5e-5)
    assert m.roll.eigenvalue.real == pytest.approx(-11.605, abs=1e-3)
    assert m.dutch_roll.eigenvalue == pytest.approx(complex(-0.8664, 3.4713), abs=1e-4)
    moved = {n: abs(m[n].eigenvalue - mv[n].eigenvalue) / abs(mv[n].eigenvalue)
             for n in ("roll", "spiral", "dutch_roll")}
    assert max(moved, key=moved.get) == "spiral"
    # the lateral A of the exercise's model, rebuilt from its body-axis derivatives by hand:
    # L_p = q̄ S b · (−0.164692) · b / (2·14) / Ixx, unrotated
    qSb = 0.5 * 1.225 * 169.0 * 0.47 * 2.59
    d = fw.dimensional_derivatives(TP, r)
    assert d["L_p"] == pytest.approx(qSb * -0.164692 * 2.59 / 28.0 / TP.Ixx, rel=1e-6)
    assert d["N_r"] == pytest.approx(qSb * -0.082678 * 2.59 / 28.0 / TP.Izz, rel=1e-6)
