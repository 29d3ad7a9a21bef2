"""Whole-body tasks, contacts and the controller's solution, checked by independent routes:
the true friction cone, the KKT forward dynamics of robodyn.dynamics.constrained, and
physics (the feet carry the weight)."""

from __future__ import annotations

import numpy as np
import pytest

import robodyn as rd
from robodyn.control import wbc
from robodyn.dynamics.constrained import constrained_forward_dynamics
from robodyn.errors import InfeasibleError, InputError, ShapeError
from robodyn.sim.legged import ANYMAL_FEET, anymal_standing

FEET = list(ANYMAL_FEET)


@pytest.fixture(scope="module")
def anymal():
    m = rd.models.anymal_c()
    return m, anymal_standing(m)


# -- contacts ------------------------------------------------------------------------

@pytest.mark.parametrize("edges", [3, 4, 8])
@pytest.mark.parametrize("normal", [(0, 0, 1), (0.3, -0.2, 1.0)])
def test_pyramid_is_inside_the_true_cone(edges, normal):
    c = wbc.Contact("f", mu=0.6, edges=edges, normal=normal)
    G, h = c.friction_rows()
    rng = np.random.default_rng(edges)
    F = rng.normal(size=(4000, 3)) * [1, 1, 2] + [0, 0, 1]
    inside = np.all(F @ G.T <= h + 1e-12, axis=1)
    assert inside.sum() > 200                      # the test samples both sides
    n = np.asarray(c.normal)
    fn = F @ n
    ft = np.linalg.norm(F - fn[:, None] * n, axis=1)
    assert np.all(ft[inside] <= 0.6 * fn[inside] + 1e-12)      # inner approximation
    # and it is tight: points at the inscribed radius μ cos(π/edges) are admitted
    t1 = np.cross(n, [1.0, 0, 0]) if abs(n[0]) < 0.9 else np.cross(n, [0, 1.0, 0])
    t1 /= np.linalg.norm(t1)
    r = 0.6 * np.cos(np.pi / edges) * 0.999
    t2 = np.cross(n, t1)
    for a in np.linspace(0, 2 * np.pi, 37):
        f = n + r * (np.cos(a) * t1 + np.sin(a) * t2)
        assert np.all(G @ f <= h + 1e-12)


def test_planar_cone_is_exact():
    c = wbc.Contact("f", axes="xz", mu=0.5)
    G, h = c.friction_rows()
    assert G.shape == (3, 2)
    assert np.all(G @ [0.499, 1.0] <= h) and np.all(G @ [-0.499, 1.0] <= h)
    assert not np.all(G @ [0.501, 1.0] <= h) and not np.all(G @ [0.0, -0.1] <= h)
    assert c.margin([0.3, 1.0]) == pytest.approx(0.2)


def test_force_bounds_and_bad_contacts():
    c = wbc.Contact("f", mu=None, f_min=5.0, f_max=50.0)
    G, h = c.friction_rows()
    assert np.all(G @ [0, 0, 10.0] <= h) and not np.all(G @ [0, 0, 4.0] <= h)
    assert not np.all(G @ [0, 0, 51.0] <= h)
    for kw in ({"axes": "xw"}, {"axes": "xx"}, {"normal": (0, 0, 0)}, {"mu": -1.0},
               {"edges": 2}, {"f_min": 1.0, "f_max": 1.0}):
        with pytest.raises(InputError):
            wbc.Contact("f", **kw)
    with pytest.raises(InputError, match="same frame"):
        wbc.as_contacts(["a", "a"])


# -- rows against the KKT forward dynamics ----------------------------------------------

def test_eom_and_contact_rows_hold_at_the_kkt_solution(anymal):
    m, q = anymal
    rng = np.random.default_rng(1)
    u = rng.normal(size=m.nv) * 0.3
    tau = rng.normal(size=m.nv - 6) * 10
    s = wbc.WholeBodyState(m, q, u, FEET)
    udot, F = constrained_forward_dynamics(m, q, u, np.concatenate([np.zeros(6), tau]), FEET,
                                           baumgarte=(0.0, 0.0))
    x = np.concatenate([udot, F.ravel(), tau])
    for task in (wbc.EquationsOfMotion(), wbc.ContactConstraint()):
        A, b = task.equality(s)
        assert np.abs(A @ x - b).max() < 1e-8 * max(1.0, np.abs(b).max())


def test_motion_force_minimization_and_limit_rows(anymal):
    m, q = anymal
    s = wbc.WholeBodyState(m, q, np.zeros(m.nv), FEET)
    x = np.random.default_rng(2).normal(size=s.n)
    udot, F, tau = s.split(x)
    T = rd.frame_pose(m, q, "base")
    A, b = wbc.MotionTask(rd.FramePoseTask("base", T)).equality(s)
    assert np.allclose(A @ x, rd.frame_jacobian(m, q, "base") @ udot) and np.allclose(b, 0)
    A, b = wbc.ForceTask("LH_FOOT", [0.0, 0.0, 100.0]).equality(s)
    assert np.allclose(A @ x, F[6:9]) and np.allclose(b, [0, 0, 100])
    A, b = wbc.ForceTask("LH_FOOT", [100.0], axes="z").equality(s)
    assert np.allclose(A @ x, F[8:9])
    A, b = wbc.TorqueMinimization().equality(s)
    assert np.allclose(A @ x, tau)
    A, b = wbc.ContactForceMinimization().equality(s)
    assert np.allclose(A @ x, F)
    C, d = wbc.TorqueLimits().inequality(s)
    lim = np.asarray(m.effort_limit)[6:]
    assert np.allclose(d, np.concatenate([lim, lim]))
    assert np.array_equal(C @ x <= d, np.abs(np.concatenate([tau, -tau])) <= d)
    C, d = wbc.FrictionCones().inequality(s)
    assert C.shape == (4 * 5, s.n)
    with pytest.raises(InputError):
        wbc.ForceTask("LH_FOOT", [1.0], axes="y").equality(wbc.WholeBodyState(
            m, q, np.zeros(m.nv), [wbc.Contact("LH_FOOT", axes="xz")]))
    with pytest.raises(ShapeError):
        wbc.ForceTask("LH_FOOT", [1.0, 2.0]).equality(s)
    with pytest.raises(InputError):
        wbc.MotionTask("not a task")


# -- the controller ----------------------------------------------------------------------

def _controller(m, q, base_kp=100.0, **kw):
    base = rd.FramePoseTask("base", rd.frame_pose(m, q, "base"), kp=base_kp, kd=20.0)
    posture = rd.PostureTask(q, joints=m.joint_names[1:], kp=10.0, kd=5.0)
    ctrl = wbc.WholeBodyController(m, [wbc.Contact(f, mu=0.6) for f in FEET], [
        [wbc.EquationsOfMotion(), wbc.ContactConstraint(), wbc.FrictionCones(),
         wbc.TorqueLimits()],
        [wbc.MotionTask(base)], [wbc.MotionTask(posture)],
        [wbc.TorqueMinimization(weight=1e-3), wbc.ContactForceMinimization(weight=1e-4)]], **kw)
    return ctrl, base


def test_standing_carries_the_weight_and_reproduces_its_plan(anymal):
    m, q = anymal
    ctrl, base = _controller(m, q)
    T = rd.frame_pose(m, q, "base")
    T[:3, 3] += [0.02, -0.01, 0.03]                       # ask for a base acceleration
    base.set_target(T)
    u = np.random.default_rng(3).normal(size=m.nv) * 0.1
    u[6:] = 0
    sol = ctrl.solve(q, u)
    # the torques, applied to the KKT forward dynamics, give the planned motion and forces
    udot, F = constrained_forward_dynamics(m, q, u, np.concatenate([np.zeros(6), sol.tau]),
                                           FEET, baumgarte=(0.0, 0.0))
    assert np.allclose(udot, sol.udot, atol=1e-6)
    assert np.allclose(F, sol.forces, atol=1e-5)
    # the base task is met exactly (it is feasible), forces inside the cones
    J = rd.frame_jacobian(m, q, "base")
    r = base.acceleration(m, q, u)
    assert np.abs(J @ sol.udot - r.b).max() < 1e-8
    for i, f in enumerate(FEET):
        assert wbc.Contact(f, mu=0.6).margin(sol.forces[i]) > -1e-9
    assert ctrl.signals["planned_forces"].shape == (12,)


def test_hard_constraints_win_over_an_impossible_base_task(anymal):
    """A 3 g sideways base acceleration needs more friction than μ = 0.6 gives: the cones
    hold, the base task gives way (its residual is reported)."""
    m, q = anymal
    ctrl, base = _controller(m, q)
    base.a_ref = np.array([0.0, 30.0, 0.0, 0.0, 0.0, 0.0])
    sol = ctrl.solve(q, np.zeros(m.nv))
    for i, f in enumerate(FEET):
        assert wbc.Contact(f, mu=0.6).margin(sol.forces[i]) > -1e-9
    assert sol.result.levels[1].residual > 1.0
    lim = np.asarray(m.effort_limit)[6:]
    assert np.all(np.abs(sol.tau) <= lim + 1e-9)
    # the support-consistent baseline knows no cones: it pulls the feet sideways
    sc = wbc.SupportConsistentController(m, FEET, [base])
    res = sc.solve(q, np.zeros(m.nv))
    margins = [wbc.Contact(f, mu=0.6).margin(res.contact_forces[3 * i: 3 * i + 3])
               for i, f in enumerate(FEET)]
    assert min(margins) < -10.0


def test_support_consistent_baseline_reproduces_its_plan(anymal):
    m, q = anymal
    T = rd.frame_pose(m, q, "base")
    T[:3, 3] += [0.0, 0.02, -0.02]
    base = rd.FramePoseTask("base", T, kp=100.0, kd=20.0)
    sc = wbc.SupportConsistentController(m, FEET, [base])
    u = np.zeros(m.nv)
    tau = sc(0.0, np.concatenate([q, u]))
    udot, _ = constrained_forward_dynamics(m, q, u, np.concatenate([np.zeros(6), tau]), FEET,
                                           baumgarte=(0.0, 0.0))
    assert np.allclose(udot, sc.udot, atol=1e-6)
    J = rd.frame_jacobian(m, q, "base")
    assert np.abs(J @ udot - base.acceleration(m, q, u).b).max() < 1e-6


def test_set_contacts_and_infeasible_hard_levels(anymal):
    m, q = anymal
    ctrl, _ = _controller(m, q)
    ctrl.set_contacts(FEET[:3])
    sol = ctrl.solve(q, np.zeros(m.nv))
    assert np.allclose(sol.forces[3], 0.0) and sol.forces[:3, 2].sum() > 400
    with pytest.raises(InputError):
        ctrl.set_contacts(["nose"])
    ctrl.reset()
    assert ctrl.active == tuple(FEET)
    # a hard posture level that contradicts the fixed feet fails loudly

    class HardMotion(wbc.MotionTask):
        hard = True

    q_bad = q.copy()
    q_bad[7:] += 0.3                                  # joints elsewhere, base where it is
    clash = wbc.WholeBodyController(m, FEET, [
        [wbc.EquationsOfMotion(), wbc.ContactConstraint()],
        [HardMotion(rd.PostureTask(q_bad, kp=100.0, kd=20.0))]])
    with pytest.raises(InfeasibleError):
        clash.solve(q, np.zeros(m.nv))
    with pytest.raises(InputError):
        wbc.WholeBodyController(m, FEET, [])
    with pytest.raises(rd.errors.UnknownNameError, match="nose"):
        wbc.WholeBodyController(m, ["nose"], [[wbc.EquationsOfMotion()]])
    with pytest.raises(InputError, match="MotionTask"):
        wbc.WholeBodyController(m, FEET, [[rd.PostureTask(q)]])
