"""The joint-agnostic kernels against Pinocchio on trees with every joint type."""

from __future__ import annotations

import numpy as np
import pytest
from _joint_trees import pin_model, random_tree, to_pin

from robodyn.dynamics._joint_core import JointCore
from robodyn.model.joints import random_configuration

pin = pytest.importorskip("pinocchio")

N_STATES = 200


def _rel(x, y) -> float:
    return float(np.abs(x - y).max() / max(1.0, np.abs(y).max()))


MID_TREE_FREE = ("revolute", "free", "universal", "spherical", "helical", "prismatic")


@pytest.fixture(scope="module", params=["fixed", "floating", "free-mid-tree"])
def case(request):
    rng = np.random.default_rng({"fixed": 7, "floating": 8, "free-mid-tree": 9}[request.param])
    if request.param == "free-mid-tree":  # a free joint (URDF floating) inside the tree
        tree = random_tree(rng, floating=False, kinds=MID_TREE_FREE, armature=True)
    else:
        tree = random_tree(rng, floating=request.param == "floating", armature=True)
    return tree, JointCore(tree), pin_model(tree), rng


def test_pinocchio_twin_has_every_dof(case):
    tree, _, model, _ = case
    n_planar = sum(b.joint.kind == 5 for b in tree.bodies)  # planar: (cos θ, sin θ)
    assert (model.nq, model.nv) == (tree.nq + n_planar, tree.nv)


def test_frames_and_jacobians(case):
    tree, core, model, rng = case
    data = model.createData()
    for _ in range(N_STATES):
        q = random_configuration(tree, rng)
        qp, _, _, T = to_pin(tree, q)
        pin.framesForwardKinematics(model, data, qp)
        pin.computeJointJacobians(model, data, qp)
        for name, _, _ in tree.frames:
            fid = model.getFrameId(name)
            assert _rel(core.frame_pose(q, name), data.oMf[fid].homogeneous) < 1e-12
            Jp = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
            assert _rel(core.frame_jacobian(q, name), Jp @ T) < 1e-12


def test_rnea_crba_aba(case):
    tree, core, model, rng = case
    data = model.createData()
    for _ in range(N_STATES):
        q = random_configuration(tree, rng)
        u, du = rng.normal(size=tree.nv), rng.normal(size=tree.nv)
        qp, vp, ap, T = to_pin(tree, q, u, du)
        tau = core.rnea(q, u, du)
        assert _rel(tau, T.T @ pin.rnea(model, data, qp, vp, ap)) < 1e-12
        Mp = pin.crba(model, data, qp)
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        assert _rel(core.crba(q), T.T @ Mp @ T) < 1e-12
        # forward dynamics: u̇ = Tᵀ (a_pin − Ṫ u), a_pin = ABA_pin(T⁻ᵀ τ)
        tau = rng.normal(size=tree.nv) * 5.0
        a_pin = pin.aba(model, data, qp, vp, T @ tau)
        bias = to_pin(tree, q, u, np.zeros(tree.nv))[2]
        assert _rel(core.aba(q, u, tau), T.T @ (a_pin - bias)) < 1e-12
