"""robodyn.viz.plots on real runs: the plotted data against the runs, computed again here."""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import robodyn as rd
from robodyn.errors import InputError, RobodynError, ShapeError

pytest.importorskip("matplotlib", reason="the plot extra (matplotlib) is not installed")
from robodyn.viz import plots as P

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def pendulum_run():
    s = rd.sim.RobotSystem(rd.models.pendulum())
    return s, rd.sim.simulate(s, s.state([0.8]), 0.5, 0.01)


@pytest.fixture(scope="module")
def ex3_run():
    from robodyn.sim.legged import exercise3

    return exercise3("circle", duration=0.2)


@pytest.fixture(scope="module")
def hexa_run():
    hexa = rd.rotorcraft.hexacopter()
    ctrl = rd.rotorcraft.CourseCascade(hexa, rd.rotorcraft.Step((0, 0, 1), (1, 0, 1.5),
                                                                t_step=0.3))
    return hexa, rd.sim.simulate(hexa, hexa.hover_state((0, 0, 1)), 1.0, 0.005, controller=ctrl)


@pytest.fixture(scope="module")
def techpod():
    ac = rd.fixedwing.techpod()
    lin = rd.fixedwing.linearize(ac, rd.fixedwing.trim(ac, 13.0))
    return ac, lin


def _data_lines(ax):
    return [ln for ln in ax.lines if not ln.get_label().startswith("_")]


# -- time histories -----------------------------------------------------------------------

def test_trajectory_lines_are_the_states_named_after_the_joints(pendulum_run):
    s, tr = pendulum_run
    fig = P.plot_trajectory(tr, "x", system=s)
    ax = fig.axes[0]
    assert len(ax.lines) == 2
    for i, ln in enumerate(ax.lines):
        np.testing.assert_array_equal(ln.get_xdata(), tr.t)
        np.testing.assert_array_equal(ln.get_ydata(), tr.x[:, i])
    assert [ln.get_label() for ln in ax.lines] == ["hinge [rad]", "dhinge/dt [rad/s]"]
    assert ax.get_xlabel() == "t [s]" and ax.get_ylabel() == "x [rad, rad/s]"
    q = P.plot_trajectory(tr, "q", system=s).axes[0]
    assert q.get_ylabel() == "q [rad]" and q.lines[0].get_label() == "hinge"
    u = P.plot_trajectory(tr, "u", system=s).axes[0]
    assert u.get_ylabel() == "u [N m]"


def test_mixed_units_and_selection_by_name_on_the_planar_robot(ex3_run):
    tr = ex3_run.trajectory
    m = ex3_run.system.model
    ax = P.plot_trajectory(ex3_run, "q", indices=["base_z", "shoulder"]).axes[0]
    np.testing.assert_array_equal(ax.lines[0].get_ydata(), tr.x[:, m.q_slice("base_z")][:, 0])
    np.testing.assert_array_equal(ax.lines[1].get_ydata(),
                                  tr.x[:, m.q_slice("shoulder")][:, 0])
    assert ax.get_ylabel() == "q [m, rad]"
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["base_z [m]", "shoulder [rad]"]
    # inputs are the actuated joints' torques
    ax = P.plot_trajectory(ex3_run, "u").axes[0]
    assert [ln.get_label() for ln in ax.lines] == list(m.joint_names[3:])
    # any logged signal, flattened: contact_force (N, 2 feet, 2 axes) gives 4 lines
    ax = P.plot_trajectory(tr, "contact_force", unit="N").axes[0]
    F = tr["contact_force"].reshape(len(tr), -1)
    assert len(ax.lines) == 4 and ax.get_ylabel() == "contact_force [N]"
    for i in range(4):
        np.testing.assert_array_equal(ax.lines[i].get_ydata(), F[:, i])


def test_multicopter_states_have_names_and_units(hexa_run):
    hexa, tr = hexa_run
    ax = P.plot_trajectory(tr, "x", indices=[0, 1, 2], system=hexa).axes[0]
    assert [ln.get_label() for ln in ax.lines] == ["x", "y", "z"]
    assert ax.get_ylabel() == "x [m]"
    np.testing.assert_array_equal(ax.lines[2].get_ydata(), tr.x[:, 2])


def test_aircraft_states_have_names_and_units(techpod):
    ac, _ = techpod
    tr = rd.fixedwing.rollout(ac, rd.fixedwing.trim(ac, 13.0).state, 0.5,
                              inputs=rd.fixedwing.trim(ac, 13.0).inputs)
    ax = P.plot_trajectory(tr, "x", indices=["theta", "q"], system=ac).axes[0]
    np.testing.assert_array_equal(ax.lines[0].get_ydata(), tr.x[:, 7])
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["theta [rad]", "q [rad/s]"]


def test_into_a_given_axes_and_no_pyplot_state(pendulum_run):
    import matplotlib
    import matplotlib.pyplot as plt

    s, tr = pendulum_run
    before = (plt.get_fignums(), dict(matplotlib.rcParams))
    fig = P.plot_trajectory(tr, "x", system=s)
    ax2 = fig.add_subplot(2, 1, 2)
    assert P.plot_trajectory(tr, "u", system=s, ax=ax2) is fig
    assert len(ax2.lines) == 1
    P.plot_poles(np.diag([-1.0, -0.01]))
    assert plt.get_fignums() == before[0]
    assert dict(matplotlib.rcParams) == before[1]


def test_bad_trajectory_requests_raise_robodyn_errors(pendulum_run):
    s, tr = pendulum_run
    with pytest.raises(InputError, match="no signal 'contact_force'"):
        P.plot_trajectory(tr, "contact_force")
    with pytest.raises(ShapeError, match="labels"):
        P.plot_trajectory(tr, "x", labels=["only one"])
    with pytest.raises(ShapeError, match="unit"):
        P.plot_trajectory(tr, "x", unit=["m", "m", "m"])
    with pytest.raises(InputError, match="out of range"):
        P.plot_trajectory(tr, "x", indices=[5])
    with pytest.raises(InputError, match="no column 'knee'"):
        P.plot_trajectory(tr, "q", system=s, indices=["knee"])
    with pytest.raises(InputError, match="RobotSystem"):
        P.plot_trajectory(tr, "q")
    with pytest.raises(InputError, match="Trajectory"):
        P.plot_trajectory(np.zeros((3, 2)))


# -- tracking -----------------------------------------------------------------------------

def test_tracking_components_and_error_norm(hexa_run):
    _, tr = hexa_run
    r, ref = tr.x[:, :3], tr["reference"]
    fig = P.plot_tracking(tr.t, r, ref)
    top, bottom = fig.axes
    for i in range(3):
        np.testing.assert_array_equal(top.lines[2 * i].get_ydata(), r[:, i])
        np.testing.assert_array_equal(top.lines[2 * i + 1].get_ydata(), ref[:, i])
    e = [math.sqrt(sum((a - b) ** 2 for a, b in zip(row, rrow))) for row, rrow in zip(r, ref)]
    np.testing.assert_allclose(bottom.lines[0].get_ydata(), e, rtol=1e-12, atol=1e-15)
    assert max(e) > 0.5       # the 1 m step shows as an error
    assert top.get_ylabel() == "r [m]" and bottom.get_ylabel() == "‖e‖ [m]"
    assert bottom.get_xlabel() == "t [s]"
    with pytest.raises(ShapeError):
        P.plot_tracking(tr.t, r, ref[:, :2])
    with pytest.raises(ShapeError):
        P.plot_tracking(tr.t[:-1], r, ref)
    with pytest.raises(ShapeError, match="names"):
        P.plot_tracking(tr.t, r, ref, names=["x"])
    with pytest.raises(RobodynError):
        P.plot_tracking(tr.t, r * np.nan, ref)


# -- contact forces -----------------------------------------------------------------------

def test_cone_margin_of_the_planar_robot_is_mu_fn_minus_ft(ex3_run):
    tr = ex3_run.trajectory
    F = tr["contact_force"]                           # (N, 2, 2): (F_x, F_z) per foot
    fig = P.plot_contact_forces(ex3_run, mu=0.5)
    top, bottom = fig.axes
    assert [ln.get_label() for ln in _data_lines(top)] == ["foot_hind", "foot_front"]
    for i in range(2):
        fn = F[:, i, 1]
        margin = np.array([0.5 * f[1] - abs(f[0]) for f in F[:, i]])
        np.testing.assert_allclose(top.lines[i].get_ydata(), fn, rtol=0, atol=1e-12)
        np.testing.assert_allclose(bottom.lines[i].get_ydata(), margin, rtol=0, atol=1e-12)
    # the scenario's own figure (computed by robodyn.sim.legged) is the curves' minimum
    low = min(np.nanmin(bottom.lines[i].get_ydata()) for i in range(2))
    assert low == pytest.approx(ex3_run.metrics["cone_margin"], abs=1e-9)
    assert bottom.get_ylabel() == "μ F_n − ‖F_t‖ [N]" and top.get_ylabel() == "F_n [N]"
    # without μ: the friction ratio
    ratio = P.plot_contact_forces(ex3_run).axes[1]
    np.testing.assert_allclose(ratio.lines[0].get_ydata(), np.abs(F[:, 0, 0]) / F[:, 0, 1],
                               rtol=1e-12)
    assert "[-]" in ratio.get_ylabel()
    # the bare trajectory needs the axes named
    with pytest.raises(InputError, match="axes"):
        P.plot_contact_forces(tr, mu=0.5)
    again = P.plot_contact_forces(tr, mu=0.5, axes="xz").axes[1]
    np.testing.assert_array_equal(again.lines[1].get_ydata(), bottom.lines[1].get_ydata())


def test_cone_margin_of_anymal_in_3d():
    from robodyn.sim.legged import ANYMAL_FEET, anymal

    run = anymal("stand", duration=0.05)
    F = run.trajectory["contact_force"]                # (N, 4, 3) in the world frame
    bottom = P.plot_contact_forces(run, mu=0.6).axes[1]
    assert [ln.get_label() for ln in _data_lines(bottom)] == list(ANYMAL_FEET)
    for i in range(4):
        want = 0.6 * F[:, i, 2] - np.hypot(F[:, i, 0], F[:, i, 1])
        np.testing.assert_allclose(bottom.lines[i].get_ydata(), want, rtol=0, atol=1e-12)
    low = min(np.nanmin(bottom.lines[i].get_ydata()) for i in range(4))
    assert low == pytest.approx(run.metrics["cone_margin"], abs=1e-9) and low > 0


def test_cone_margin_in_3d_on_a_tilted_plane_and_open_contacts():
    from robodyn.sim import Trajectory

    rng = np.random.default_rng(3)
    n = np.array([0.0, math.sin(0.2), math.cos(0.2)])
    F = rng.normal(size=(20, 2, 3)) + 5 * n
    active = np.ones((20, 2))
    active[5:8, 1] = 0.0
    tr = Trajectory(np.arange(20) * 0.01, np.zeros((20, 1)), np.zeros((20, 1)),
                    {"contact_force": F, "contact_active": active})
    fig = P.plot_contact_forces(tr, mu=0.8, frames=["LF", "RF"], normal=n)
    for i in range(2):
        fn = F[:, i] @ n
        ft = np.linalg.norm(np.cross(F[:, i], n), axis=1)     # |F × n| = ‖F_t‖
        want = 0.8 * fn - ft
        if i == 1:
            want[5:8] = np.nan
        np.testing.assert_allclose(fig.axes[1].lines[i].get_ydata(), want, atol=1e-12)
    with pytest.raises(ShapeError, match="frames"):
        P.plot_contact_forces(tr, mu=0.8, frames=["LF"])
    with pytest.raises(InputError, match="mu"):
        P.plot_contact_forces(tr, mu=-0.1)
    with pytest.raises(InputError, match="axes"):
        P.plot_contact_forces(tr, mu=0.8, axes="xx")


def test_contact_forces_need_the_signal(pendulum_run):
    _, tr = pendulum_run
    with pytest.raises(InputError, match="contact_force"):
        P.plot_contact_forces(tr, mu=0.5)


# -- rotor speeds -------------------------------------------------------------------------

def test_rotor_speeds_are_the_commands_and_hover_is_sqrt_mg_over_nb(hexa_run):
    hexa, tr = hexa_run
    p = hexa.params
    ax = P.plot_rotor_speeds(tr, hexa).axes[0]
    for i in range(6):
        np.testing.assert_array_equal(ax.lines[i].get_ydata(),
                                      np.clip(tr.u[:, i], p.omega_min, p.omega_max))
    hover = [ln for ln in ax.lines if ln.get_label() == "hover"]
    assert len(hover) == 1
    assert hover[0].get_ydata()[0] == pytest.approx(
        math.sqrt(p.mass * p.gravity / (6 * p.thrust_constant)), rel=1e-9)
    assert ax.get_ylabel() == "ω [rad/s]"


def test_rotor_speeds_with_motor_dynamics_are_states():
    hexa = rd.rotorcraft.hexacopter().with_params(motor_time_constant=0.03, omega_max=900.0)
    ctrl = rd.rotorcraft.CourseCascade(hexa, rd.rotorcraft.Step((0, 0, 1), (0, 0, 1.5), 0.1))
    tr = rd.sim.simulate(hexa, hexa.hover_state((0, 0, 1)), 0.4, 0.005, controller=ctrl)
    ax = P.plot_rotor_speeds(tr, hexa).axes[0]
    for i in range(6):
        np.testing.assert_array_equal(ax.lines[i].get_ydata(), tr.x[:, 13 + i])
        np.testing.assert_array_equal(ax.lines[6 + i].get_ydata(),
                                      np.clip(tr.u[:, i], 0.0, 900.0))
    assert any(ln.get_label() == "ω_max" and ln.get_ydata()[0] == 900.0 for ln in ax.lines)
    quad = rd.rotorcraft.quadrotor()
    with pytest.raises(ShapeError):
        P.plot_rotor_speeds(tr, quad)
    with pytest.raises(InputError, match="Multirotor"):
        P.plot_rotor_speeds(tr, "hexa")


# -- aircraft -----------------------------------------------------------------------------

def test_performance_curves_against_the_polar(techpod):
    ac, _ = techpod
    fig = P.plot_performance(ac, np.linspace(10.0, 20.0, 21))
    a0, a1, a2 = fig.axes
    V = a1.lines[0].get_xdata()
    D = a1.lines[0].get_ydata()
    # independently: C_L(α), C_D(α) of the aero model on a fine grid, then C_L = 2W/(ρV²S)
    alpha = np.linspace(-0.1, rd.fixedwing.aero.stall_angle(ac.aero), 4001)
    c = [ac.aero(a, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0) for a in alpha]
    CL = np.array([float(np.real(x[2])) for x in c])
    CD = np.array([float(np.real(x[0])) for x in c])
    q = 0.5 * ac.rho * V**2
    cd = np.interp(ac.weight / (q * ac.wing_area), CL, CD)
    np.testing.assert_allclose(D, q * ac.wing_area * cd, rtol=1e-4)
    np.testing.assert_allclose(a0.lines[0].get_ydata(), D * V, rtol=1e-12)    # P = D V
    T = a1.lines[1].get_ydata()
    np.testing.assert_allclose(a0.lines[1].get_ydata(), T * V, rtol=1e-12)
    np.testing.assert_allclose(a2.lines[1].get_ydata(), D * V / ac.weight, rtol=1e-12)
    # the stall line at V_s = sqrt(2W / (ρ S C_L,max))
    stall = next(ln for ln in a0.lines if ln.get_label().startswith("stall"))
    assert stall.get_xdata()[0] == pytest.approx(
        math.sqrt(2 * ac.weight / (ac.rho * ac.wing_area * CL.max())), rel=1e-4)
    assert a0.get_ylabel() == "P [W]" and a1.get_ylabel() == "F [N]"
    assert a2.get_xlabel() == "V [m/s]" and "[m/s]" in a2.get_ylabel()
    with pytest.raises(InputError):
        P.plot_performance(ac, [-1.0, 5.0])
    with pytest.raises(InputError, match="Aircraft"):
        P.plot_performance(rd.rotorcraft.hexacopter())


def test_poles_are_the_eigenvalues_of_the_linearization(techpod):
    _, lin = techpod
    fig = P.plot_poles(rd.fixedwing.modes(lin))
    ax = fig.axes[0]
    poles = [ln for ln in ax.lines if ln.get_marker() == "x"]
    assert [ln.get_label() for ln in poles] == ["short period", "phugoid", "roll", "spiral",
                                                "dutch roll"]
    got = np.concatenate([ln.get_xdata() + 1j * ln.get_ydata() for ln in poles])
    want = np.concatenate([np.linalg.eigvals(lin.longitudinal.A),
                           np.linalg.eigvals(lin.lateral.A)])
    np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(want), rtol=1e-9,
                               atol=1e-12)
    texts = {t.get_text() for t in ax.texts}
    assert {"short period", "phugoid", "dutch roll"} <= texts
    assert ax.get_xlabel() == "Re λ [1/s]" and ax.get_ylabel() == "Im λ [rad/s]"
    assert len(fig.axes) == 2            # the slow phugoid and spiral get a close-up
    # a bare A: its eigenvalues
    A = lin.full.A
    ax = P.plot_poles(A, zoom=False).axes[0]
    got = ax.lines[0].get_xdata() + 1j * ax.lines[0].get_ydata()
    np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(np.linalg.eigvals(A)),
                               atol=1e-9)
    with pytest.raises(ShapeError):
        P.plot_poles(np.zeros((3, 4)))
    with pytest.raises(InputError, match="damping_lines"):
        P.plot_poles(A, damping_lines=[1.5])


# -- files --------------------------------------------------------------------------------

def test_save_writes_valid_png_and_svg(tmp_path, techpod):
    _, lin = techpod
    fig = P.plot_poles(lin)
    png = P.save(fig, tmp_path / "sub" / "poles.png")
    data = png.read_bytes()
    assert data[:8] == PNG_MAGIC
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert width > 600 and height > 300
    svg = P.save(fig, tmp_path / "poles.svg")
    root = ET.fromstring(svg.read_bytes())
    assert root.tag.endswith("svg")
    assert "phugoid" in svg.read_text()          # text kept as text (svg.fonttype none)
    with pytest.raises(InputError, match=r"\.png or \.svg"):
        P.save(fig, tmp_path / "poles.jpg")
    with pytest.raises(InputError, match="Figure"):
        P.save("not a figure", tmp_path / "x.png")
