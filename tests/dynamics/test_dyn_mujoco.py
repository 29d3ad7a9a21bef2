"""Against MuJoCo: a random branched floating-base tree with hinge and slide joints,
armature and damping, built identically through mujoco.MjSpec and robodyn's ModelBuilder.

MuJoCo puts armature inside M, its qfrc_bias is b + g and the damping lives in
qfrc_passive = −D q̇; its free joint uses the course's velocity layout, so no
conversion is needed (qpos quaternion (w, x, y, z) too).
"""

from __future__ import annotations

import numpy as np
import pytest
from _dynamics_helpers import assert_rel, quat_to_R

import robodyn as rd

mujoco = pytest.importorskip("mujoco")


def _random_tree(seed=5, n=7):
    rng = np.random.default_rng(seed)
    bodies = []  # (parent index or -1, pos, quat wxyz, joint type, axis, mass, com, inertia 3×3)
    for i in range(n):
        parent = -1 if i == 0 else int(rng.integers(0, i))
        pos = rng.normal(size=3) * 0.3
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)
        jtype = "free" if i == 0 else ("slide" if i % 3 == 2 else "hinge")
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        mass = rng.uniform(0.5, 3.0)
        com = rng.normal(size=3) * 0.1
        A = rng.normal(size=(3, 3))
        R = np.linalg.qr(A)[0]
        I = R @ np.diag(rng.uniform(0.05, 0.1, 3)) @ R.T
        arm, damp = (0.0, 0.0) if i == 0 else (rng.uniform(0.01, 0.2), rng.uniform(0.1, 1.0))
        bodies.append((parent, pos, quat, jtype, axis, mass, com, I, arm, damp))
    return bodies


def _mujoco_model(bodies):
    spec = mujoco.MjSpec()
    spec.option.gravity = [0.0, 0.0, -9.81]
    made = []
    for parent, pos, quat, jtype, axis, mass, com, I, arm, damp in bodies:
        where = spec.worldbody if parent < 0 else made[parent]
        if parent < 0:
            pos, quat = np.zeros(3), np.array([1.0, 0, 0, 0])
        b = where.add_body(pos=pos, quat=quat)
        b.mass = mass
        b.ipos = com
        b.fullinertia = [I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]]
        b.explicitinertial = True
        if jtype == "free":
            b.add_freejoint()
        else:
            t = mujoco.mjtJoint.mjJNT_HINGE if jtype == "hinge" else mujoco.mjtJoint.mjJNT_SLIDE
            b.add_joint(type=t, axis=axis, armature=arm, damping=damp)
        made.append(b)
    return spec.compile()


def _robodyn_model(bodies):
    b = rd.ModelBuilder("mjtwin")
    for i, (parent, pos, quat, jtype, axis, mass, com, I, arm, damp) in enumerate(bodies):
        if parent < 0:
            b.add_body("b0", None, "free", inertia=rd.Inertia(mass, com, I))
            continue
        b.add_body(f"b{i}", f"b{parent}", "revolute" if jtype == "hinge" else "prismatic",
                   axis=axis, xyz=pos, rotation=quat_to_R(quat),
                   inertia=rd.Inertia(mass, com, I), armature=arm, damping=damp)
    return b.build()


@pytest.fixture(scope="module")
def twins():
    bodies = _random_tree()
    m = _mujoco_model(bodies)
    model = _robodyn_model(bodies)
    assert (m.nq, m.nv) == (model.nq, model.nv)
    # MuJoCo orders the dofs depth-first like ModelBuilder: check it by the joint axes
    return m, mujoco.MjData(m), model


def _states(model, n=30, seed=2):
    rng = np.random.default_rng(seed)
    q = model.random_configuration(rng, size=n)
    return q, rng.normal(size=(n, model.nv)), rng.normal(size=(n, model.nv)), \
        rng.normal(size=(n, model.nv)) * 5


def test_mass_matrix_bias_passive(twins):
    m, d, model = twins
    q, u, ud, _ = _states(model)
    M_ref, bias, passive, rne = [], [], [], []
    for k in range(len(q)):
        d.qpos[:], d.qvel[:], d.qacc[:] = q[k], u[k], ud[k]
        mujoco.mj_forward(m, d)
        M = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, M)
        M_ref.append(M)
        bias.append(d.qfrc_bias.copy())
        passive.append(d.qfrc_passive.copy())
        d.qacc[:] = ud[k]
        r = np.zeros(m.nv)
        mujoco.mj_rne(m, d, 1, r)  # M u̇ + bias, without armature in M here
        rne.append(r + m.dof_armature * ud[k])
    assert_rel(rd.mass_matrix(model, q), np.array(M_ref), what="M (with armature)")
    assert_rel(rd.nonlinear_effects(model, q, u), np.array(bias), what="qfrc_bias = b + g")
    assert_rel(rd.passive_forces(model, u), np.array(passive), what="qfrc_passive = −D q̇")
    assert_rel(rd.rnea(model, q, u, ud), np.array(rne), what="mj_rne (the default: rigid body)")
    assert_rel(rd.rnea(model, q, u, ud, passive=True), np.array(rne) - np.array(passive),
               what="rnea + D q̇")


def test_forward_dynamics(twins):
    m, d, model = twins
    q, u, _, tau = _states(model, seed=4)
    acc = []
    for k in range(len(q)):
        d.qpos[:], d.qvel[:], d.qfrc_applied[:] = q[k], u[k], tau[k]
        mujoco.mj_forward(m, d)
        acc.append(d.qacc.copy())
    assert_rel(rd.aba(model, q, u, tau, passive=True), np.array(acc),
               what="aba vs qacc (damping on)")
