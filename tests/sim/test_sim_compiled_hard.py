"""The compiled hard-contact kernel (KKT, impact map, release) equals the Python loop.

Independent route: the Python loop (RobotSystem.f / discrete_update through the public
constrained_forward_dynamics and impact_map, numpy's Cholesky / lstsq, the integrators'
Lie-group RK4), compared state, signals, events and final modes.
"""

from __future__ import annotations

import numpy as np
import pytest
from _sim_helpers import ANYMAL_FEET, anymal_drop_state

import robodyn as rd
from robodyn.errors import InputError, SimulationError
from robodyn.sim import HardContacts, JointPD, RobotSystem, SoftContact, _compiled, simulate

pytestmark = pytest.mark.skipif(not _compiled.available,
                                reason="this dynamics core has no njit-callable aba1")

FEET = ANYMAL_FEET
RADIUS = 0.02


@pytest.fixture(scope="module")
def anymal():
    model = rd.models.anymal_c()
    # feet 3 cm above the ground (touchdown at ~0.08 s), rolled: they land one by one
    return model, anymal_drop_state(model, RADIUS)


def _both(sys, x0, t_final, ctrl=None, **kw):
    """(python trajectory, its events/active/anchors, compiled trajectory, same)."""
    h = sys.hard
    py = simulate(sys, x0, t_final, 1e-3, ctrl, engine="python", progress=False, **kw)
    mp = (list(h.events), h.active.copy(), h.anchors.copy())
    cc = simulate(sys, x0, t_final, 1e-3, ctrl, engine="compiled", progress=False, **kw)
    mc = (list(h.events), h.active.copy(), h.anchors.copy())
    assert cc.info["engine"] == "compiled" and py.info["engine"] == "python"
    return py, mp, cc, mc


def _same(py, mp, cc, mc, force=True):
    assert np.array_equal(cc.t, py.t)
    assert np.abs(cc.x - py.x).max() <= 1e-9
    assert np.abs(cc.u - py.u).max() <= 1e-7
    assert [(round(t, 9), k, f) for t, k, f in mc[0]] == \
        [(round(t, 9), k, f) for t, k, f in mp[0]]
    assert np.array_equal(mc[1], mp[1])
    assert np.allclose(mc[2], mp[2], atol=1e-12)
    for k in ("contact_active", "contact_gap"):
        assert np.abs(cc[k] - py[k]).max() <= 1e-9, k
    if force:
        assert np.abs(cc["contact_force"] - py["contact_force"]).max() <= 1e-6


def test_anymal_drop_equals_python(anymal):
    model, q = anymal
    sys = RobotSystem(model, hard_contacts=HardContacts(FEET, radius=RADIUS), coulomb=0.1)
    pd = JointPD(sys, kp=300.0, kd=8.0, q_des=q[7:])
    py, mp, cc, mc = _both(sys, sys.state(q), 0.15, pd, log_every=2)
    _same(py, mp, cc, mc)
    kinds = [k for _, k, _ in mp[0]]
    assert kinds.count("touchdown") >= 4 and len({t for t, k, _ in mp[0]}) >= 3  # one by one
    assert "release" in kinds
    assert mp[1].all()
    assert np.allclose(np.linalg.norm(cc.x[:, 3:7], axis=1), 1.0, atol=1e-12)


def test_planar_xz_equals_python():
    model = rd.models.planar_legged()
    q = np.array(rd.models.PLANAR_LEGGED_START)
    q[1] += 0.01  # 1 cm drop
    hc = HardContacts(["foot_hind", "foot_front"], axes="xz", radius=0.02)
    sys = RobotSystem(model, actuated=model.joint_names[3:], hard_contacts=hc)
    pd = JointPD(sys, kp=80.0, kd=4.0, q_des=q[3:], gravity_compensation=True, rate=500.0)
    py, mp, cc, mc = _both(sys, sys.state(q), 0.12, pd)
    _same(py, mp, cc, mc)
    assert sum(k == "touchdown" for _, k, _ in mp[0]) >= 2


def test_singular_kkt_takes_least_squares_as_python(anymal):
    # the same foot twice: Λ⁻¹ = J M⁻¹ Jᵀ is singular, both loops solve it in least squares
    model, q = anymal
    q = q.copy()
    q[3:7] = [1.0, 0.0, 0.0, 0.0]
    q[2] -= min(rd.frame_pose(model, q, f)[2, 3] for f in FEET) - RADIUS + 1e-4  # standing
    sys = RobotSystem(model, hard_contacts=HardContacts([*FEET, "LF_FOOT"], radius=RADIUS))
    py, mp, cc, mc = _both(sys, sys.state(q), 0.03)
    assert mp[1].all()
    _same(py, mp, cc, mc, force=False)
    # how the twice-held foot's force splits is arbitrary (both minimum-norm up to the
    # rank decision); the force on each foot is not
    def per_foot(F):
        return F[:, :4] + np.concatenate([F[:, 4:], np.zeros_like(F[:, 1:4])], axis=1)
    assert np.abs(per_foot(cc["contact_force"]) - per_foot(py["contact_force"])).max() <= 1e-6


@pytest.mark.parametrize("B", [2, _compiled.PARALLEL_MIN])
def test_batch_equals_each_alone(anymal, B):
    model, q = anymal
    sys = RobotSystem(model, hard_contacts=HardContacts(FEET, radius=RADIUS))
    X0 = np.stack([sys.state(q - np.r_[0, 0, 0.003 * b, np.zeros(model.nq - 3)])
                   for b in range(B)])
    _, X, _, sig, info = _compiled.run(sys, X0, 0.0, 40, 1e-3, None, 1, 1e8)
    for b in range(B):
        _, x1, _, s1, _ = _compiled.run(sys, X0[b], 0.0, 40, 1e-3, None, 1, 1e8)
        assert np.array_equal(X[:, b], x1)
        assert np.array_equal(sig["contact_force"][:, b], s1["contact_force"])
        assert info["contact_events"][b] == sys.hard.events
        assert np.array_equal(info["contact_active_final"][b], sys.hard.active)
    assert info["contact_events"][0] != info["contact_events"][-1]


def test_divergence_and_failure_raise_simulation_error(anymal):
    model, q = anymal
    sys = RobotSystem(model, hard_contacts=HardContacts(FEET, radius=RADIUS))
    x0 = sys.state(q)
    errs = []
    for engine in ("python", "compiled"):
        with pytest.raises(SimulationError) as ei:
            simulate(sys, x0, 0.1, 1e-3, u=np.full(12, 1e6), engine=engine,
                     progress=False, divergence_bound=50.0)
        errs.append(ei.value)
    assert errs[0].t == pytest.approx(errs[1].t)
    assert np.allclose(errs[0].x, errs[1].x, atol=1e-6)
    # torques that overflow the state: the step fails (non-finite q) in both loops
    sys = RobotSystem(model, hard_contacts=HardContacts(FEET, radius=RADIUS),
                      torque_limit=False)
    ts = []
    for engine in ("python", "compiled"):
        with pytest.raises(SimulationError) as ei:
            simulate(sys, x0, 0.05, 1e-3, u=np.full(12, 1e200), engine=engine,
                     progress=False, divergence_bound=np.inf)
        ts.append(ei.value.t)
    assert ts[0] == ts[1] == 0.0


def test_ineligible_runs_go_to_python(anymal):
    model, q = anymal
    both = RobotSystem(model, hard_contacts=HardContacts(FEET, radius=RADIUS),
                       contacts=[SoftContact(FEET)])
    x0 = both.state(q)
    assert not _compiled.eligible(both, None, "rk4", None, x0)
    with pytest.raises(InputError):
        simulate(both, x0, 0.002, 1e-3, engine="compiled", progress=False)
    assert simulate(both, x0, 0.002, 1e-3, progress=False).info["engine"] == "python"
    sys = RobotSystem(model, hard_contacts=HardContacts(FEET, radius=RADIUS))
    assert _compiled.eligible(sys, None, "rk4", None, x0)
    assert not _compiled.eligible(sys, None, "euler", None, x0)


@pytest.mark.parametrize("kw", [
    {"initially_active": ("foot_hind", "foot_front")},  # standing, pushed: stick / release
    {"initially_active": ("foot_hind", "foot_front"), "release": False},
    {"initially_active": ("foot_hind",), "baumgarte": (0.0, 0.0)},
])
def test_planar_modes_equal_python(kw):
    model = rd.models.planar_legged()
    q0 = np.array(rd.models.PLANAR_LEGGED_START)
    hc = HardContacts(["foot_hind", "foot_front"], axes="xz", **kw)
    sys = RobotSystem(model, actuated=model.joint_names[3:], hard_contacts=hc, coulomb=0.05)
    kp = np.array([200.0, 200, 200, 200, 20, 10, 1])
    pd = JointPD(sys, kp=kp, kd=0.1 * kp, q_des=q0[3:] + 0.3, rate=500.0)
    py, mp, cc, mc = _both(sys, sys.state(q0), 0.3, pd, log_every=7)
    _same(py, mp, cc, mc)
    assert (len(mp[0]) == 0) == (kw.get("release") is False)
