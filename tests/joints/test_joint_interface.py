"""The joint interface: kinds, configuration space (integrate / difference), unknown kinds."""

from __future__ import annotations

import numpy as np
import pytest
from _joint_trees import ALL_KINDS, random_tree

from robodyn.dynamics._joint_core import JointCore
from robodyn.errors import ModelError, RobodynError
from robodyn.model import JointType
from robodyn.model.joints import (
    JointSpec,
    difference,
    integrate,
    layout,
    neutral,
    parse_kind,
    random_configuration,
)
from robodyn.model.joints import _joint as J


@pytest.fixture(scope="module", params=["fixed", "floating", "free-mid-tree"])
def tree(request):
    rng = np.random.default_rng(3)
    if request.param == "free-mid-tree":
        return random_tree(rng, floating=False, kinds=("revolute", "free", "spherical",
                                                       "planar", "universal"))
    return random_tree(rng, floating=request.param == "floating")


def test_kinds_extend_joint_type():
    for t in JointType:
        assert getattr(layout, f"K_{t.name}") == int(t)
        assert (layout.KIND_NQ[t], layout.KIND_NV[t]) == (t.nq, t.nv)
    assert len(layout.KIND_NAMES) == len(layout.KIND_NQ) == len(layout.KIND_NV) == \
        layout.N_KINDS


def test_parse_kind():
    assert parse_kind("ball") == layout.K_SPHERICAL
    assert parse_kind("continuous") == layout.K_REVOLUTE
    with pytest.raises(ModelError, match=r"unknown joint kind 'screw'.*helical"):
        parse_kind("screw")
    with pytest.raises(ModelError, match="unknown joint kind 42"):
        JointSpec(42)
    with pytest.raises(ModelError, match="parallel"):
        JointSpec("universal", axis=(0, 0, 1), axis2=(0, 0, 2))


def test_neutral_is_the_identity(tree):
    q = neutral(tree)
    core = JointCore(tree)
    for name, b, T in tree.frames:  # every joint at its zero: X_J = 1
        Tb = np.eye(4)
        while b >= 0:
            Tb = tree.bodies[b].joint.placement @ Tb
            b = tree.bodies[b].parent
        np.testing.assert_allclose(core.frame_pose(q, name), Tb @ T, atol=1e-14)


def test_integrate_difference_round_trip(tree):
    rng = np.random.default_rng(0)
    for _ in range(100):
        q0 = random_configuration(tree, rng)
        v = rng.uniform(-1.5, 1.5, size=tree.nv)  # rotations below π: log is the inverse
        q1 = integrate(tree, q0, v)
        np.testing.assert_allclose(difference(tree, q0, q1), v, atol=1e-12)
        q2 = random_configuration(tree, rng)
        q3 = integrate(tree, q0, difference(tree, q0, q2))
        np.testing.assert_allclose(difference(tree, q2, q3), 0.0, atol=1e-12)


def _twist(T0, T1, h):
    """World-aligned (v of the origin, ω) from poses at t ± h (central difference)."""
    v = (T1[:3, 3] - T0[:3, 3]) / (2 * h)
    W = (T1[:3, :3] - T0[:3, :3]) / (2 * h) @ (0.5 * (T1[:3, :3] + T0[:3, :3])).T
    return np.concatenate((v, 0.5 * np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0],
                                               W[1, 0] - W[0, 1]])))


def test_integrate_is_the_velocity_of_the_jacobian(tree):
    """d/dt frame_pose(q ⊕ v t) at t = 0 equals J(q) v: integrate, S and J agree."""
    rng = np.random.default_rng(1)
    core = JointCore(tree)
    h = 1e-6
    for _ in range(30):
        q = random_configuration(tree, rng)
        v = rng.normal(size=tree.nv)
        qm, qp = integrate(tree, q, v, -h), integrate(tree, q, v, h)
        for name, _, _ in tree.frames:
            fd = _twist(core.frame_pose(qm, name), core.frame_pose(qp, name), h)
            np.testing.assert_allclose(fd, core.frame_jacobian(q, name) @ v, atol=1e-7)


def test_difference_is_the_derivative_of_integrate(tree):
    rng = np.random.default_rng(2)
    h = 1e-6
    for _ in range(30):
        q = random_configuration(tree, rng)
        v = rng.normal(size=tree.nv)
        fd = (difference(tree, q, integrate(tree, q, v, h))
              - difference(tree, q, integrate(tree, q, v, -h))) / (2 * h)
        np.testing.assert_allclose(fd, v, atol=1e-7)


def test_unknown_kind_raises_in_every_kernel():
    tree = random_tree(np.random.default_rng(4), floating=True, kinds=ALL_KINDS[:3])
    core = JointCore(tree)
    q, v = neutral(tree), np.zeros(tree.nv)
    mi = core.mi.copy()
    mi[2, layout.I_KIND] = 77  # forge an unknown kind
    core.mi = mi  # re-packs the model array d
    calls = [lambda: core.frame_pose(q, tree.frames[1][0]),
             lambda: core.frame_jacobian(q, tree.frames[1][0]), lambda: core.body_poses(q),
             lambda: core.rnea(q, v, v), lambda: core.crba(q), lambda: core.aba(q, v, v)]
    for call in calls:
        with pytest.raises(ModelError, match=r"unknown joint kind.*kind 77"):
            call()
    for st in (J.joint_neutral(77, q.copy(), 0),
               J.joint_integrate(77, q, 0, v, 0, 1.0, q.copy()),
               J.joint_difference(77, q, q, 0, 0, v.copy()),
               J.jcalc(core.d, core.d, 2, q, core.d, True),
               J.jbias(core.d, core.d, 2, v, core.d)):
        assert st == layout.BAD_KIND
    tree.__dict__["_packed"] = (core.mi, core.mf)
    for f in (lambda: neutral(tree), lambda: integrate(tree, q, v),
              lambda: difference(tree, q, q)):
        with pytest.raises(RobodynError, match="unknown joint kind"):
            f()
