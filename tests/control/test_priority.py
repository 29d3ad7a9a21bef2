"""Tasks and priorities: equal priority = stacked least squares, strict priority keeps the
higher task exact, acceleration-level rows, task drifts against finite differences."""

from __future__ import annotations

import numpy as np
import pytest

import robodyn as rd
from robodyn.control import (
    ComTask,
    CustomTask,
    FramePoseTask,
    JointLimitTask,
    OrientationTask,
    PositionTask,
    PostureTask,
    equal_priority,
    solve_acceleration,
    solve_velocity,
    strict_priority,
)


def test_equal_priority_is_the_stacked_weighted_least_squares_solution(panda, rng):
    q = panda.random_configuration(rng)
    tasks = [PositionTask("ee", [0.4, 0.2, 0.5], weight=2.0, gain=3.0),
             OrientationTask("panda_link4", rd.spatial.rotx(0.3), weight=0.5),
             PostureTask(np.zeros(7), weight=0.1)]
    qd = solve_velocity(panda, q, tasks)
    rows = [t.velocity(panda, q) for t in tasks]
    A = np.vstack([np.sqrt(r.weight)[:, None] * r.A for r in rows])
    b = np.concatenate([np.sqrt(r.weight) * r.b for r in rows])
    assert np.allclose(qd, np.linalg.lstsq(A, b, rcond=None)[0])
    # plain (A, b) tuples, damped: the regularized problem
    lam = 0.2
    x = equal_priority([(r.A, r.b, r.weight) for r in rows], damping=lam)
    ref = np.linalg.lstsq(np.vstack([A, lam * np.eye(7)]), np.concatenate([b, np.zeros(7)]),
                          rcond=None)[0]
    assert np.allclose(x, ref)


@pytest.mark.parametrize("name", ["irb", "panda"])
def test_strict_priority_keeps_the_higher_task_exact(name, irb, panda, rng):
    model = irb if name == "irb" else panda
    q = model.random_configuration(rng)
    hi = PositionTask("ee", rd.frame_pose(model, q, "ee")[:3, 3] + [0.05, -0.02, 0.03])
    lo = PostureTask(model.random_configuration(rng), gain=5.0)  # conflicts with hi
    qd = solve_velocity(model, q, [hi, lo], priority="strict")
    r1 = hi.velocity(model, q)
    assert np.abs(r1.A @ qd - r1.b).max() < 1e-9
    # the lower task is optimal within the null space of the higher one
    N = np.eye(model.nv) - np.linalg.pinv(r1.A) @ r1.A
    r2 = lo.velocity(model, q)
    z = np.linalg.lstsq(r2.A @ N, r2.b - r2.A @ np.linalg.pinv(r1.A) @ r1.b, rcond=1e-10)[0]
    ref = np.linalg.pinv(r1.A) @ r1.b + N @ z
    assert np.allclose(r2.A @ qd, r2.A @ ref, atol=1e-9)
    # with equal priority the higher task is *not* exact (the conflict is real)
    qe = solve_velocity(model, q, [hi, lo])
    assert np.abs(r1.A @ qe - r1.b).max() > 1e-4


def test_three_levels_and_equal_priority_inside_a_level(panda, rng):
    q = panda.random_configuration(rng)
    t1 = PositionTask("ee", [0.3, 0.3, 0.6])
    t2 = OrientationTask("ee", rd.spatial.roty(np.pi))
    t3 = PostureTask(np.zeros(7))
    t4 = JointLimitTask(margin=0.2)
    x = solve_velocity(panda, q, [t1, [t2, t4], t3], priority="strict")
    r1 = t1.velocity(panda, q)
    assert np.abs(r1.A @ x - r1.b).max() < 1e-9
    # the same through the row-level function
    rows = [t1.velocity(panda, q), [t2.velocity(panda, q), t4.velocity(panda, q)],
            t3.velocity(panda, q)]
    assert np.allclose(strict_priority(rows), x)


def test_strict_priority_at_a_singularity_with_damping(irb):
    q = np.zeros(6)  # wrist singularity
    hi = FramePoseTask("ee", rd.spatial.homogeneous(rd.spatial.rotx(0.5), [0.3, 0.1, 0.6]))
    lo = PostureTask(np.full(6, 0.2))
    x = solve_velocity(irb, q, [hi, lo], priority="strict", damping=0.05)
    assert np.isfinite(x).all() and np.abs(x).max() < 100


def test_acceleration_level_rows_and_solutions(panda, rng):
    q = panda.random_configuration(rng)
    v = rng.normal(size=7)
    pose = FramePoseTask("ee", rd.frame_pose(panda, panda.random_configuration(rng), "ee"),
                         kp=50.0, kd=10.0)
    post = PostureTask(np.zeros(7), kp=1.0, kd=2.0)
    x = solve_acceleration(panda, q, v, [pose, post], priority="strict")
    r = pose.acceleration(panda, q, v)
    assert np.abs(r.A @ x - r.b).max() < 1e-8
    # r.b = ẇ* − J̇q̇ with ẇ* = kp e + kd (0 − J v): check the pieces independently
    J = rd.frame_jacobian(panda, q, "ee")
    e = pose.error(panda, q)
    bias = rd.frame_acceleration_bias(panda, q, v, "ee")
    assert np.allclose(r.b, 50.0 * e - 10.0 * J @ v - bias)
    # the resulting task acceleration J q̈ + J̇ q̇ equals ẇ*
    assert np.allclose(J @ x + bias, 50.0 * e - 10.0 * J @ v)


def _fd_bias(task, model, q, v, h=1e-6):
    """J̇ q̇ by central differences of J(q) along q̇ (fixed base: q̇ = v)."""
    return (task.jacobian(model, q + h * v) - task.jacobian(model, q - h * v)) @ v / (2 * h)


@pytest.mark.parametrize("kind", ["pose", "position", "orientation", "com", "posture"])
def test_task_bias_is_jdot_qdot(panda, rng, kind):
    q = panda.random_configuration(rng)
    v = rng.normal(size=7)
    task = {"pose": FramePoseTask("ee"), "position": PositionTask("ee", point=[0, 0.1, 0]),
            "orientation": OrientationTask("panda_link5"), "com": ComTask(),
            "posture": PostureTask()}[kind]
    assert np.allclose(task.bias(panda, q, v), _fd_bias(task, panda, q, v), atol=1e-6)


def test_task_errors_and_jacobians_are_consistent(panda, rng):
    """A small step dq changes the error by −J dq (for a position and a CoM task)."""
    q = panda.random_configuration(rng)
    dq = 1e-6 * rng.normal(size=7)
    for task in (PositionTask("ee", [0.5, 0.0, 0.5]), ComTask([0.0, 0.0, 0.3]),
                 PostureTask(np.ones(7))):
        de = task.error(panda, q + dq) - task.error(panda, q)
        assert np.allclose(de, -task.jacobian(panda, q) @ dq, atol=1e-11)


def test_analytic_orientation_task(irb):
    q = np.array([0.1, 0.3, -0.4, 0.2, 0.6, 0.3])
    target = rd.spatial.euler_to_rotmat([0.2, 0.1, -0.3], "zyx")
    t = OrientationTask("ee", target, parameterization="zyx")
    chi = rd.spatial.rotmat_to_euler(rd.frame_pose(irb, q, "ee")[:3, :3], "zyx")
    assert np.allclose(t.error(irb, q), np.array([0.2, 0.1, -0.3]) - chi)
    assert np.allclose(t.jacobian(irb, q), rd.analytic_jacobian(irb, q, "ee", "zyx")[3:])
    with pytest.raises(rd.errors.InputError):
        t.acceleration(irb, q, np.zeros(6))


def test_joint_limit_task_inequalities(panda):
    t = JointLimitTask(gain=2.0)
    q = panda.neutral()
    ineq = t.inequalities(panda, q)
    # q̇ = 0 is feasible, a velocity that would cross a limit within 1/gain is not
    assert (ineq.G @ np.zeros(7) <= ineq.h).all()
    up = np.zeros(7)
    up[3] = 2.0 * (panda.upper[3] - q[3]) + 0.1
    assert not (ineq.G @ up <= ineq.h).all()
    acc = t.inequalities(panda, q, v=np.zeros(7), dt=0.01, level="acceleration")
    assert acc.G.shape == (14, 7)
    act = t.velocity(panda, q)  # joint 4 and 6 sit near their limits at the neutral pose
    assert act.dim >= 1 and (act.b[np.argmax(act.A[:, 3])] < 0)
    with pytest.raises(rd.errors.InputError):
        t.inequalities(panda, q, level="jerk")


def test_custom_task_and_bad_inputs(irb):
    height = CustomTask(lambda m, q: [0.5 - rd.frame_pose(m, q, "ee")[2, 3]],
                        lambda m, q: rd.frame_jacobian(m, q, "ee")[2:3], gain=2.0)
    q = np.array([0.1, 0.3, -0.4, 0.2, 0.6, 0.3])
    x = solve_velocity(irb, q, [height])
    assert np.isclose(rd.frame_jacobian(irb, q, "ee")[2] @ x, 2.0 * height.error(irb, q)[0])
    with pytest.raises(rd.errors.InputError):
        solve_velocity(irb, q, [height], priority="lexicographic")
    with pytest.raises(rd.errors.InputError):
        solve_velocity(irb, q, [])
    with pytest.raises(rd.errors.InputError):
        PositionTask("ee", gain=-1.0)
    with pytest.raises(rd.errors.ShapeError):
        PositionTask("ee", target=[1.0, 2.0])
    with pytest.raises(rd.errors.InputError):
        FramePoseTask("ee", np.diag([1.0, 1.0, -1.0, 1.0]))
    with pytest.raises(rd.errors.UnknownNameError):
        PositionTask("hand").velocity(irb, q)
    with pytest.raises(rd.errors.ShapeError):
        equal_priority([(np.eye(3), np.zeros(2))])
