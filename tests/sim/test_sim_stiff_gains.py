"""Simulation safety (issue 21, finding 3): stiff joint gains at a coarse dt.

The Panda under JointPD(kp=200, kd=2√kp) at dt = 1 ms: joint 7 (M₇₇ ≈ 0.0067 kg m²) has
K_d dt / M₇₇ ≈ 4.2, outside RK4's region for a torque held over the step (≤ 2), and
limit-cycles at its 12 N m limit. The loop warns (StiffGainWarning, naming the joint, the
numbers and the fixes), ``integrator="implicitfast"`` converges at the same dt, and the log
has the applied (clipped) torque next to the command.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import robodyn as rd
from robodyn import sim
from robodyn.sim.controllers import (
    StiffGainWarning,
    _Joint,
    _radius,
    gain_stability,
)

KP = 200.0
KD = 2.0 * np.sqrt(KP)


@pytest.fixture(scope="module")
def panda():
    m = rd.models.panda()
    return m, sim.RobotSystem(m)


def _pd(arm, q_des, **kw):
    return sim.JointPD(arm, kp=KP, kd=KD, q_des=q_des, gravity_compensation=True, **kw)


@pytest.fixture(scope="module")
def panda_explicit(panda):
    m, arm = panda
    q0 = m.neutral()
    qd = q0 + 0.3
    with pytest.warns(StiffGainWarning) as rec:
        tr = sim.simulate(arm, arm.state(q0), 2.0, 1e-3, _pd(arm, qd), engine="python")
    return tr, qd, rec


def test_panda_1ms_limit_cycles_and_warns(panda, panda_explicit):
    m, _ = panda
    tr, qd, rec = panda_explicit
    err = np.abs(tr.x[-1, :7] - qd)
    assert err[6] > 0.05  # the finding: joint 7 stays ~0.1 rad off
    assert err[:6].max() < 1e-4
    v7 = tr.x[-200:, m.nq + 6]
    assert np.all(np.sign(v7[1:]) != np.sign(v7[:-1]))  # flips every step
    assert abs(v7).min() > 0.5
    (w,) = [r for r in rec if r.category is StiffGainWarning]
    msg = str(w.message)
    assert "joint 7 (panda_joint7)" in msg and "M_77 = 0.00668" in msg
    assert "K_d·h/M_ii = 4.23" in msg and "'rk4'" in msg
    assert "dt ≤ 0.473 ms" in msg and "implicitfast" in msg
    assert "joint 6" not in msg  # only the joint that fails
    assert w.filename == __file__  # points at the caller of simulate


def test_no_warning_at_small_dt(panda):
    m, arm = panda
    x0 = arm.state(m.neutral())
    assert gain_stability(arm, _pd(arm, m.neutral() + 0.3), 1e-4, "rk4", x0) == []
    with warnings.catch_warnings():
        warnings.simplefilter("error", StiffGainWarning)
        sim.simulate(arm, x0, 0.01, 1e-4, _pd(arm, m.neutral() + 0.3), engine="python")


def test_every_fixed_step_integrator_flags_the_panda(panda):
    m, arm = panda
    x0 = arm.state(m.neutral())
    pd = _pd(arm, m.neutral())
    for name in ("euler", "semi-implicit", "rk4", "dopri5", "rk4-adaptive"):
        bad = gain_stability(arm, pd, 1e-3, name, x0)
        assert [r["name"] for r in bad] == ["panda_joint7"], name
        assert 4e-4 < bad[0]["dt_max"] < 5e-4
    assert gain_stability(arm, pd, 1e-3, "implicitfast", x0) == []


@pytest.mark.parametrize("name, region", [
    ("euler", lambda a, b: b <= a <= 2 + b / 2),
    ("semi-implicit", lambda a, b: 2 * a + b <= 4),
    ("rk4", lambda a, b: a <= 2 and b <= 2 * a),
    ("implicitfast", lambda a, b: b <= 4 + 2 * a),
])
def test_stability_regions_closed_form(name, region):
    """The regions derived by Jury's test (d = 0, a = K_d h/M, b = K_p h²/M) against the
    spectral radius of the integrator's own step map on one joint."""
    rng = np.random.default_rng(0)
    a = rng.uniform(0.0, 6.0, 400)
    b = rng.uniform(0.0, 8.0, 400) * rng.choice([1.0, 0.05], 400)
    n = a.size
    integ = sim.get_integrator(name)
    rho = _radius(integ, np.ones(n), np.zeros(n), b, a, 1.0, 1)
    inside = np.array([region(ai, bi) for ai, bi in zip(a, b, strict=True)])
    margin = np.array([min(abs(ai - 2), abs(bi - ai), abs(bi - 2 * ai), abs(2 * ai + bi - 4),
                           abs(ai - 2 - bi / 2), abs(bi - 4 - 2 * ai)) for ai, bi in
                       zip(a, b, strict=True)]) > 1e-6
    assert np.array_equal((rho <= 1 + 1e-9)[margin], inside[margin])
    assert inside.any() and (~inside).any()


def _slider(mass=2.0):
    b = rd.ModelBuilder("slider")
    b.add_body("cart", joint="prismatic", axis="x", inertia=rd.Inertia.from_diag(mass))
    return b.build()


@pytest.mark.parametrize("a, grows", [(1.9, False), (2.1, True), (2.5, True)])
def test_rk4_bound_is_the_held_input_one(a, grows):
    """K_d dt/M ≤ 2, not RK4's continuous |R(z)| ≤ 1 (z down to −2.785): the torque is
    held over the step, so even a = 2.5 (|R(−2.5)| = 0.65) grows."""
    m = _slider()
    arm = sim.RobotSystem(m, torque_limit=False)
    M = float(rd.mass_matrix(m, [0.0])[0, 0])
    dt = 1e-3
    kd = a * M / dt
    pd = sim.JointPD(arm, kp=1.0, kd=kd, q_des=[0.0])
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        if grows:
            with pytest.raises(rd.errors.SimulationError):
                sim.simulate(arm, [0.0, 1.0], 2.0, dt, pd, engine="python")
        else:
            tr = sim.simulate(arm, [0.0, 1.0], 2.0, dt, pd, engine="python")
            assert abs(tr.x[-1, 1]) < 1e-3
    assert any(r.category is StiffGainWarning for r in rec) == grows


def test_controller_rate_holds_longer(panda):
    """With a rate the torque is held over 1/rate: dt = 0.1 ms does not help at 250 Hz."""
    m, arm = panda
    x0 = arm.state(m.neutral())
    bad = gain_stability(arm, _pd(arm, m.neutral(), rate=250.0), 1e-4, "rk4", x0)
    assert [r["name"] for r in bad] == ["panda_joint7", "panda_joint5", "panda_joint6"]
    assert all(r["dt_max"] is None for r in bad)
    with pytest.warns(StiffGainWarning, match="higher controller rate"):
        sim.simulate(arm, x0, 0.002, 1e-4, _pd(arm, m.neutral(), rate=250.0),
                     engine="python")
    assert gain_stability(arm, _pd(arm, m.neutral(), rate=5000.0), 1e-4, "rk4", x0) == []


def test_course_irb120_examples_are_quiet():
    """docs/sim.md's IRB 120 PD (500 Hz, dt = 1 ms) and the tour's exercise-2b gains
    (JointImpedance, dt = 0.1 ms) are inside the region; 2b at 1 ms is not (joint 1)."""
    from robodyn.cli.tour.control import KD_PD, KP_PD, Q_START, Q_TARGET
    from robodyn.control.dynamic import JointImpedance

    m = rd.models.irb120()
    arm = sim.RobotSystem(m)
    gains = np.array([500, 300, 50, 10, 5, 0.1])
    pd = sim.JointPD(arm, kp=gains, kd=0.2 * gains, q_des=np.full(6, 0.2),
                     gravity_compensation=True, rate=500.0)
    assert gain_stability(arm, pd, 1e-3, "rk4", arm.state(np.zeros(6))) == []
    ctrl = JointImpedance(m, KP_PD, KD_PD, Q_TARGET)
    x0 = np.r_[Q_START, np.zeros(6)]
    assert gain_stability(arm, ctrl, 1e-4, "rk4", x0) == []
    bad = gain_stability(arm, ctrl, 1e-3, "rk4", x0)
    assert [r["index"] for r in bad] == [0, 1]


def test_planar_legged_docs_example_is_quiet():
    legged = rd.models.planar_legged()
    q0 = np.array(rd.models.PLANAR_LEGGED_START)
    feet = ["foot_hind", "foot_front"]
    robot = sim.RobotSystem(legged, actuated=legged.joint_names[3:],
                            hard_contacts=sim.HardContacts(feet, axes="xz",
                                                           initially_active=feet))
    kp = np.array([200.0, 200, 200, 200, 20, 10, 1])
    pd = sim.JointPD(robot, kp=kp, kd=0.1 * kp, q_des=q0[3:], rate=400.0)
    assert gain_stability(robot, pd, 1e-3, "rk4", robot.state(q0)) == []


def test_tour_control_chapter_runs_quietly(tmp_path):
    from robodyn.cli.tour import run_tour

    with warnings.catch_warnings():
        warnings.simplefilter("error", StiffGainWarning)
        run_tour(["control"], tmp_path, quick=True)


# -- implicitfast ---------------------------------------------------------------------


def test_implicitfast_converges_at_1ms(panda):
    m, arm = panda
    q0 = m.neutral()
    qd = q0 + 0.3
    with warnings.catch_warnings():
        warnings.simplefilter("error", StiffGainWarning)
        tr = sim.simulate(arm, arm.state(q0), 2.0, 1e-3, _pd(arm, qd),
                          integrator="implicitfast", log_every=10)
    assert tr.info["engine"] == "python" and tr.info["integrator"] == "implicitfast"
    err = np.abs(tr.x[-1, :7] - qd)
    assert err[6] < 1e-3
    assert err.max() < 1e-3


def test_implicitfast_agrees_with_rk4_at_small_dt(panda):
    """Order 1: the distance to RK4 halves with dt."""
    m, arm = panda
    q0 = m.neutral()
    qd = q0 + 0.3
    ref = sim.simulate(arm, arm.state(q0), 0.05, 2.5e-5, _pd(arm, qd), engine="python")
    errs = []
    for dt in (2e-4, 1e-4):
        tr = sim.simulate(arm, arm.state(q0), 0.05, dt, _pd(arm, qd),
                          integrator="implicitfast")
        errs.append(np.abs(tr.x[-1] - ref.x[-1]).max())
    assert errs[1] < 2e-3
    assert 1.6 < errs[0] / errs[1] < 2.5


def test_implicitfast_velocity_gain_from_controller_and_options():
    m = _slider()
    arm = sim.RobotSystem(m, torque_limit=False)
    M = float(rd.mass_matrix(m, [0.0])[0, 0])
    kd = 5.0 * M / 1e-3  # a = 5: explicit methods blow up
    pd = sim.JointPD(arm, kp=1.0, kd=kd, q_des=[0.0])
    tr = sim.simulate(arm, [0.0, 1.0], 1.0, 1e-3, pd, integrator="implicitfast")
    # the implicit step is v⁺ = v (1 − a/(1 + a)) when kp is negligible
    assert tr.x[1, 1] == pytest.approx(1.0 - 5.0 / 6.0, rel=1e-3)
    assert abs(tr.x[-1, 1]) < 1e-6
    # an explicit gain through integrator_options
    integ = sim.get_integrator("implicitfast", velocity_gain=[kd])
    x1 = integ.bind(arm)(0.0, np.array([0.0, 1.0]), np.array([-kd]), 1e-3)
    assert x1[1] == pytest.approx(1.0 / 6.0, rel=1e-9)
    assert x1[0] == pytest.approx(1e-3 * x1[1], rel=1e-12)


def test_implicitfast_drops_saturated_inputs():
    m = _slider()
    arm = sim.RobotSystem(m, torque_limit=1.0)
    x = np.array([0.0, 1.0])
    a_sat = arm.implicit_acceleration(0.0, x, np.array([-5.0]), 1e-3, [1e3])
    assert a_sat == pytest.approx(arm.f(0.0, x, np.array([-5.0]))[1:])
    a_lin = arm.implicit_acceleration(0.0, x, np.array([-0.5]), 1e-3, [1e3])
    M = float(rd.mass_matrix(m, [0.0])[0, 0])
    assert a_lin[0] == pytest.approx(-0.5 / (M + 1.0))


def test_implicitfast_is_python_only_and_refuses_others():
    m = _slider()
    arm = sim.RobotSystem(m)
    pd = sim.JointPD(arm, kp=1.0, kd=1.0, q_des=[0.0])
    with pytest.raises(rd.errors.InputError, match="RK4"):
        sim.simulate(arm, [0.0, 0.0], 0.01, 1e-3, pd, integrator="implicitfast",
                     engine="compiled")

    class Osc:
        nx, nu, split = 2, 1, 1

        def f(self, t, x, u):
            return np.array([x[1], -x[0]])

    with pytest.raises(rd.errors.InputError, match="implicit_acceleration"):
        sim.simulate(Osc(), [1.0, 0.0], 0.01, 1e-3, integrator="implicitfast")


def test_joint_system_matches_robot_system():
    """The one-joint model the check uses steps like the slider RobotSystem."""
    m = _slider(3.0)
    arm = sim.RobotSystem(m, torque_limit=False, damping=False)
    M = float(rd.mass_matrix(m, [0.0])[0, 0])
    j = _Joint(np.array([M]), np.array([0.0]))
    x = np.array([0.2, -0.4])
    u = np.array([1.5])
    for name in ("euler", "semi-implicit", "rk4", "implicitfast"):
        a = sim.get_integrator(name, velocity_gain=[7.0]) if name == "implicitfast" else \
            sim.get_integrator(name)
        assert np.allclose(a.bind(j)(0.0, x[None], u[None], 1e-2)[0],
                           a.bind(arm)(0.0, x, u, 1e-2), rtol=1e-12, atol=1e-15)


# -- the applied torque -----------------------------------------------------------------


def test_tau_applied_logged_next_to_the_command(panda, panda_explicit):
    _, arm = panda
    tr, _, _ = panda_explicit
    lim = arm.torque_limit
    assert np.abs(tr.u[:, 6]).max() > 40.0  # the command (unclipped), as before
    assert np.abs(tr["tau_applied"]).max(axis=0) == pytest.approx(
        np.minimum(np.abs(tr.u).max(axis=0), lim))
    assert np.array_equal(tr["tau_applied"], np.clip(tr.u, -lim, lim))
    assert tr["tau_applied"].shape == tr.u.shape


def test_tau_applied_compiled_equals_python():
    m = rd.models.irb120()
    arm = sim.RobotSystem(m, torque_limit=5.0)
    gains = np.array([500, 300, 50, 10, 5, 0.1])
    x0 = arm.state(np.zeros(6))
    runs = {}
    for engine in ("python", "compiled"):
        pd = sim.JointPD(arm, kp=gains, kd=0.2 * gains, q_des=np.full(6, 0.2),
                         gravity_compensation=True, rate=500.0)
        runs[engine] = sim.simulate(arm, x0, 0.1, 1e-3, pd, engine=engine)
    py, co = runs["python"], runs["compiled"]
    assert co.info["engine"] == "compiled"
    assert sorted(py.signals) == sorted(co.signals)
    assert np.abs(py.u).max() > 5.0  # saturated at the start
    assert np.allclose(py["tau_applied"], co["tau_applied"], rtol=0, atol=1e-9)
    assert np.abs(co["tau_applied"]).max() <= 5.0
    assert np.allclose(py.x, co.x, rtol=0, atol=1e-9)


def test_tau_applied_batched():
    m = _slider()
    arm = sim.RobotSystem(m, torque_limit=1.0)
    pd = sim.JointPD(arm, kp=10.0, kd=1.0, q_des=[0.0])
    tr = sim.simulate(arm, np.array([[0.5, 0.0], [0.01, 0.0]]), 0.01, 1e-3, pd,
                      engine="python")
    assert tr["tau_applied"].shape == tr.u.shape == (11, 2, 1)
    assert tr["tau_applied"][0, 0, 0] == -1.0 and tr.u[0, 0, 0] == pytest.approx(-5.0)
