"""Our own routes agree: RNEA = M a + b + g (+ D v), ABA inverts RNEA, M⁻¹ M = 1, M SPD,
g = RNEA(q, 0, 0), batched = looped, serial = parallel, external wrenches = Jᵀ F, joint
wrenches balance, and energy: d/dt (½ vᵀ M v + U) = τᵀ v along an RK4 trajectory of ABA.
"""

from __future__ import annotations

import numpy as np
import pytest
from _dynamics_helpers import assert_rel, fk, pin_twin, potential_energy, random_states

import robodyn as rd
from robodyn.dynamics import _entry

MODELS = ["panda", "anymal_c", "irb120"]


def _with_armature_damping(model, seed=0):
    """The same tree with random armature and damping on every 1-dof joint."""
    rng = np.random.default_rng(seed)
    bodies = []
    for b in model.bodies:
        j = b.joint
        if j.nv == 1:
            j = rd.Joint(j.name, j.type, j.placement, j.axis, j.lower, j.upper, j.velocity,
                         j.effort, rng.uniform(0.01, 0.3, 1), rng.uniform(0.1, 2.0, 1))
        bodies.append(rd.model.Body(b.name, b.parent, j, b.inertia))
    return rd.Model(model.name + "+arm", bodies, model.frames, model.gravity)


@pytest.fixture(scope="module", params=MODELS)
def model(request):
    return _with_armature_damping(pin_twin(request.param).model)


@pytest.fixture(scope="module")
def states(model):
    return random_states(model, 50, seed=21)


def test_rnea_equals_m_a_plus_b_plus_g(model, states):
    q, u, ud, _ = states
    M = rd.mass_matrix(model, q)
    b = rd.coriolis_centrifugal(model, q, u)
    g = rd.gravity_forces(model, q)
    lhs = np.einsum("nij,nj->ni", M, ud) + b + g
    assert_rel(rd.rnea(model, q, u, ud), lhs, 1e-11, "M a + b + g (the default)")
    assert_rel(rd.rnea(model, q, u, ud, damping=False), lhs, 1e-11, "damping=False (old name)")
    assert_rel(rd.rnea(model, q, u, ud, passive=True), lhs - rd.passive_forces(model, u), 1e-11,
               "+ D v")
    assert_rel(rd.nonlinear_effects(model, q, u), b + g, 1e-12, "nle")
    assert np.abs(model.armature).max() > 0 and np.abs(model.damping).max() > 0


def test_gravity_is_rnea_at_rest(model, states):
    q = states[0]
    z = np.zeros_like(states[1])
    assert_rel(rd.gravity_forces(model, q), rd.rnea(model, q, z, z), 1e-13, "g")


def test_aba_inverts_rnea(model, states):
    q, u, ud, tau = states
    for passive in (True, False):
        a = rd.aba(model, q, u, tau, passive=passive)
        assert_rel(rd.rnea(model, q, u, a, passive=passive), tau, 1e-10, "rnea(aba)")
        t = rd.rnea(model, q, u, ud, passive=passive)
        assert_rel(rd.aba(model, q, u, t, passive=passive), ud, 1e-8, "aba(rnea)")
    # the default is the rigid-body dynamics: aba inverts the default rnea, and the damped
    # accelerations differ by M⁻¹ (−D u)
    a = rd.aba(model, q, u, tau)
    assert_rel(rd.rnea(model, q, u, a), tau, 1e-10, "default rnea(default aba)")
    M = rd.mass_matrix(model, q)
    da = np.linalg.solve(M, rd.passive_forces(model, u)[..., None])[..., 0]
    assert_rel(rd.aba(model, q, u, tau, passive=True) - a, da, 1e-8, "passive: M⁻¹ τ_passive")


def test_mass_matrix_spd_and_inverse(model, states):
    q = states[0]
    M = rd.mass_matrix(model, q)
    assert np.array_equal(M, np.swapaxes(M, -1, -2))
    assert np.linalg.eigvalsh(M).min() > 0
    Mi = rd.inverse_mass_matrix(model, q)
    eye = np.broadcast_to(np.eye(model.nv), M.shape)
    assert_rel(Mi @ M, eye, 1e-9, "M⁻¹ M")
    # ABA with zero velocity and no gravity is M⁻¹ τ: columns of M⁻¹
    nog = rd.Model("nog", model.bodies, model.frames, (0.0, 0.0, 0.0))
    cols = rd.aba(nog, q[0], np.zeros(model.nv), np.eye(model.nv))
    assert_rel(cols, Mi[0], 1e-9, "aba columns")


def test_batched_equals_looped_and_broadcasts(model, states):
    q, u, ud, tau = (s[:8] for s in states)
    for f, args in ((rd.rnea, (q, u, ud)), (rd.aba, (q, u, tau)), (rd.mass_matrix, (q,)),
                    (rd.gravity_forces, (q,)), (rd.coriolis_centrifugal, (q, u)),
                    (rd.inverse_mass_matrix, (q,))):
        batched = f(model, *args)
        looped = np.array([f(model, *(a[k] for a in args)) for k in range(len(q))])
        np.testing.assert_array_equal(batched, looped, err_msg=f.__name__)
        # (2, 4, ...) leading dims and lists
        shaped = f(model, *(a.reshape(2, 4, -1) for a in args))
        assert shaped.shape[:2] == (2, 4)
        np.testing.assert_array_equal(shaped.reshape(batched.shape), batched)
        np.testing.assert_array_equal(f(model, *(a[0].tolist() for a in args)), looped[0])
    # broadcasting: one v and a shared by a batch of q; non-contiguous inputs
    t = rd.rnea(model, q, u[0], ud[0])
    np.testing.assert_array_equal(t, [rd.rnea(model, x, u[0], ud[0]) for x in q])
    Q = np.asfortranarray(q)
    np.testing.assert_array_equal(rd.gravity_forces(model, Q[:, :]), rd.gravity_forces(model, q))
    np.testing.assert_array_equal(rd.gravity_forces(model, Q[0]), rd.gravity_forces(model, q[0]))
    assert rd.rnea(model, q[:0], u[:0], ud[:0]).shape == (0, model.nv)


def test_parallel_equals_serial(model):
    q, u, ud, tau = random_states(model, _entry.PARALLEL_MIN + 37, seed=3)
    n = _entry.PARALLEL_MIN - 1
    np.testing.assert_array_equal(rd.rnea(model, q, u, ud)[:n], rd.rnea(model, q[:n], u[:n],
                                                                         ud[:n]))
    np.testing.assert_array_equal(rd.aba(model, q, u, tau)[:n], rd.aba(model, q[:n], u[:n],
                                                                        tau[:n]))
    np.testing.assert_array_equal(rd.mass_matrix(model, q)[:n], rd.mass_matrix(model, q[:n]))
    np.testing.assert_array_equal(rd.inverse_mass_matrix(model, q)[:n],
                                  rd.inverse_mass_matrix(model, q[:n]))


def _body_jacobian_fd(model, q, i, eps=1e-6):
    """World-aligned geometric Jacobian of body i's origin by finite differences (test-side FK)."""
    J = np.zeros((6, model.nv))
    T0 = fk(model, q)[i]
    for k in range(model.nv):
        dv = np.zeros(model.nv)
        dv[k] = eps
        T1 = fk(model, rd.integrate(model, q, dv))[i]
        Tm = fk(model, rd.integrate(model, q, -dv))[i]
        J[:3, k] = (T1[:3, 3] - Tm[:3, 3]) / (2 * eps)
        dR = (T1[:3, :3] - Tm[:3, :3]) / (2 * eps) @ T0[:3, :3].T
        J[3:, k] = (dR[2, 1], dR[0, 2], dR[1, 0])
    return J


def test_external_wrench_is_jacobian_transpose(model, states):
    """rnea(q, v, a, F) = rnea(q, v, a) − Σ J_iᵀ F_i, with J_i by finite differences."""
    q, u, ud, _ = (s[0] for s in states)
    rng = np.random.default_rng(5)
    F = np.zeros((model.nbodies, 6))
    expect = rd.rnea(model, q, u, ud)
    for i in rng.choice(model.nbodies, 3, replace=False):
        F[i] = rng.normal(size=6)
        expect -= _body_jacobian_fd(model, q, i).T @ F[i]
    np.testing.assert_allclose(rd.rnea(model, q, u, ud, F), expect, atol=1e-6)
    # and the forward dynamics agrees
    tau = rd.rnea(model, q, u, ud, F)
    np.testing.assert_allclose(rd.aba(model, q, u, tau, F), ud, atol=1e-8)


def test_joint_wrenches(model, states):
    q, u, ud, _ = (s[:5] for s in states)
    Wb = rd.joint_reaction_wrenches(model, q, u, ud, frame="body")
    Ww = rd.joint_reaction_wrenches(model, q, u, ud)
    tau = rd.rnea(model, q, u, ud, damping=False) - model.armature * ud
    for k in range(len(q)):
        T = fk(model, q[k])
        for i, b in enumerate(model.bodies):
            R = T[i, :3, :3]
            np.testing.assert_allclose(Ww[k, i, :3], R @ Wb[k, i, :3], atol=1e-9)
            np.testing.assert_allclose(Ww[k, i, 3:], R @ Wb[k, i, 3:], atol=1e-9)
            if b.joint.nv == 1:  # the joint torque is the wrench's projection on the axis
                ax = b.joint.axis
                s = Wb[k, i, 3:] @ ax if b.joint.type == rd.JointType.REVOLUTE else \
                    Wb[k, i, :3] @ ax
                assert abs(s - tau[k, model.idx_v[i]]) < 1e-9 * max(1, abs(s))


def test_static_root_wrench_carries_the_weight():
    model = pin_twin("panda").model
    q = model.random_configuration(np.random.default_rng(0))
    z = np.zeros(model.nv)
    W = rd.joint_reaction_wrenches(model, q, z, z)
    T = fk(model, q)
    weight = -model.total_mass * model.gravity
    np.testing.assert_allclose(W[0, :3], weight, atol=1e-9)
    # moment about the root origin: Σ (r_S,i − r_0) × (−m_i g)
    r0 = T[0, :3, 3]
    mom = sum(np.cross(T[i, :3, :3] @ b.inertia.com + T[i, :3, 3] - r0,
                       -b.inertia.mass * model.gravity) for i, b in enumerate(model.bodies))
    np.testing.assert_allclose(W[0, 3:], mom, atol=1e-9)


def test_floating_base_unactuated_root_wrench_vanishes():
    model = pin_twin("anymal_c").model
    q, u, _, tau = random_states(model, 5, seed=8)
    tau[:, :6] = 0.0
    a = rd.aba(model, q, u, tau)
    W = rd.joint_reaction_wrenches(model, q, u, a)
    np.testing.assert_allclose(W[:, 0], 0.0, atol=1e-8)


@pytest.mark.parametrize("name", ["irb120", "panda"])
def test_energy_balance_rk4(name):
    """Frictionless fixed-base arm under a constant τ: E(t) − E(0) = ∫ τᵀ v dt."""
    model = pin_twin(name).model
    assert not model.floating_base
    rng = np.random.default_rng(1)
    q = model.random_configuration(rng)
    v = rng.normal(size=model.nv) * 0.5
    tau = rng.normal(size=model.nv)

    def energy(q, v):
        return 0.5 * v @ rd.mass_matrix(model, q) @ v + potential_energy(model, q)

    def f(x):
        q, v = x[: model.nq], x[model.nq : model.nq + model.nv]
        return np.concatenate([v, rd.aba(model, q, v, tau, damping=False), [tau @ v]])

    x = np.concatenate([q, v, [0.0]])
    E0, dt = energy(q, v), 2e-3
    for _ in range(100):
        k1 = f(x)
        k2 = f(x + dt / 2 * k1)
        k3 = f(x + dt / 2 * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    qT, vT, work = x[: model.nq], x[model.nq : model.nq + model.nv], x[-1]
    dE = energy(qT, vT) - E0
    assert abs(work) > 1e-3  # the test has something to balance
    assert abs(dE - work) < 1e-7 * max(1.0, abs(E0)), (dE, work)
