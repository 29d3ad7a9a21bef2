"""The structure-of-arrays block kernels (dynamics/_blocks.py, _crba_block.py,
_aba_block.py), the serial batch path of rnea, coriolis_centrifugal, nonlinear_effects,
gravity_forces, mass_matrix, aba and inverse_mass_matrix.

A batch must equal the loop of single calls bit for bit (every lane does the single call's
arithmetic), at block boundaries (0, 1, 63, 64, 133 states with 64 lanes a block), for
every joint kind; it must match Pinocchio (an independent implementation); bad input must
raise what the single call raises, for the first failing state.
"""

from __future__ import annotations

import numpy as np
import pytest
from _dynamics_helpers import assert_rel, pin_twin, random_states

import robodyn as rd
from robodyn.dynamics import _aba_block, _blocks, _crba_block, _entry, _rnea
from robodyn.errors import InputError, NonFiniteError, NotOnManifoldError

SIZES = (0, 1, 63, 64, 133)


@pytest.fixture(autouse=True)
def serial(monkeypatch):
    monkeypatch.setattr(_entry, "PARALLEL", "never")  # the block kernels


def _every_kind():
    """±x/±y/±z revolute, a general axis, prismatic, armature, damping, a tree (the fixed
    joint's body is merged into its parent by the builder)."""
    b = rd.ModelBuilder("kinds")
    rot = np.array([[0.0, -1.0, 0.0], [0.6, 0.0, 0.8], [-0.8, 0.0, 0.6]])
    b.add_body("cart", joint="prismatic", axis=(0.6, 0.0, 0.8), armature=0.1,
               inertia=rd.Inertia.from_diag(3.0, com=(0.1, 0.0, 0.0), diag=(0.1, 0.2, 0.3)))
    b.add_body("l1", "cart", "revolute", axis="-x", xyz=(0.2, 0.1, 0.0), rotation=rot,
               damping=0.3, inertia=rd.Inertia.from_diag(1.0, com=(0.0, 0.3, 0.1),
                                                         diag=(0.01, 0.02, 0.03)))
    b.add_body("fix", "l1", "fixed", xyz=(0.0, 0.5, 0.0), rotation=rot.T,
               inertia=rd.Inertia.sphere(0.5, 0.1))
    b.add_body("l2", "fix", "revolute", axis=(0.0, 0.6, -0.8), xyz=(0.1, 0.0, 0.2),
               armature=0.05, inertia=rd.Inertia.from_diag(0.7, com=(0.2, 0.0, 0.0),
                                                           diag=(0.01, 0.01, 0.02)))
    b.add_body("l3", "l2", "revolute", axis="y", xyz=(0.4, 0.0, 0.0),
               inertia=rd.Inertia.from_diag(0.4, com=(0.1, 0.1, 0.0), diag=(0.01, 0.02, 0.01)))
    b.add_body("l4", "l1", "revolute", axis="-z", xyz=(0.0, 0.0, 0.3), damping=0.1,
               inertia=rd.Inertia.from_diag(0.3, com=(0.0, 0.0, 0.2), diag=(0.02, 0.01, 0.01)))
    return b.build()


MODELS = {"kinds": _every_kind, "panda": rd.models.panda, "ur5": rd.models.ur5,
          "anymal_c": rd.models.anymal_c, "solo12": rd.models.solo12, "go1": rd.models.go1,
          "cart_pole": rd.models.cart_pole}


@pytest.fixture(scope="module", params=list(MODELS))
def model(request):
    return MODELS[request.param]()


def _calls(model, q, u, ud):
    return {
        "rnea": (lambda *s: rd.rnea(model, *s), (q, u, ud)),
        "rnea_nodamp": (lambda *s: rd.rnea(model, *s, damping=False), (q, u, ud)),
        "b": (lambda *s: rd.coriolis_centrifugal(model, *s), (q, u)),
        "b+g": (lambda *s: rd.nonlinear_effects(model, *s), (q, u)),
        "g": (lambda *s: rd.gravity_forces(model, *s), (q,)),
        "M": (lambda *s: rd.mass_matrix(model, *s), (q,)),
        "aba": (lambda *s: rd.aba(model, *s), (q, u, ud)),
        "aba_nodamp": (lambda *s: rd.aba(model, *s, damping=False), (q, u, ud)),
        "Minv": (lambda *s: rd.inverse_mass_matrix(model, *s), (q,)),
    }


_SQUARE = ("M", "Minv")


def test_kinds_model_uses_every_kernel_branch():
    P = _entry.cache(_every_kind()).P
    kinds = {int(P[_rnea.H + _rnea.R * i]) for i in range(int(P[0]))}
    assert {rd.dynamics._spatial.K_RX,
            rd.dynamics._spatial.K_RY, rd.dynamics._spatial.K_RZ,
            rd.dynamics._spatial.K_REV, rd.dynamics._spatial.K_PRI} <= kinds


@pytest.mark.parametrize("n", SIZES)
def test_batch_equals_loop_bit_for_bit(model, n):
    q, u, ud, _ = random_states(model, n, seed=n)
    for name, (f, args) in _calls(model, q, u, ud).items():
        batch = f(*args)
        shape = (model.nv, model.nv) if name in _SQUARE else (model.nv,)
        assert batch.shape == (n, *shape), name
        loop = np.array([f(*(x[k] for x in args)) for k in range(n)]).reshape(n, *shape)
        np.testing.assert_array_equal(batch, loop, err_msg=name)


def test_block_equals_per_state_kernel(model):
    """The block kernel against the per-state serial kernel, called directly."""
    from robodyn.dynamics import composite_rigid_body as crb
    from robodyn.dynamics import newton_euler as ne
    from robodyn.dynamics._spatial import USE_A, USE_DAMPING, USE_GRAVITY, USE_V

    n = 133
    q, u, ud, _ = random_states(model, n, seed=11)
    P, E = _entry.cache(model).P, np.zeros(0)
    Q, V, A = q.ravel(), u.ravel(), ud.ravel()
    for mode in (USE_V | USE_A | USE_GRAVITY | USE_DAMPING, USE_V, USE_V | USE_GRAVITY):
        t1, t2 = np.empty(n * model.nv), np.empty(n * model.nv)
        assert _blocks.rnea_block(P, Q, model.nq, V, model.nv, A, model.nv, t1, mode, n) == 0
        assert ne._rnea_many(P, Q, model.nq, V, model.nv, A, model.nv, E, 0, t2, E, 0, mode,
                             n, 1) == 0
        np.testing.assert_array_equal(t1, t2)
    t1, t2 = np.empty(n * model.nv), np.empty(n * model.nv)
    assert _blocks.gravity_block(P, Q, model.nq, t1, n) == 0
    assert ne._gravity_many(P, Q, model.nq, t2, n, 1) == 0
    np.testing.assert_array_equal(t1, t2)
    m1, m2 = np.empty(n * model.nv ** 2), np.empty(n * model.nv ** 2)
    assert _crba_block.crba_block(P, Q, model.nq, m1, n) == 0
    assert crb._crba_many(P, Q, model.nq, m2, n, 1) == 0
    np.testing.assert_array_equal(m1, m2)
    assert _crba_block.minv_block(P, Q, model.nq, m1, n) == 0
    assert crb._minv_many(P, Q, model.nq, m2, n, 1) == 0
    np.testing.assert_array_equal(m1, m2)
    from robodyn.dynamics import articulated_body as ab

    T = (ud * 3.0).ravel()
    for mode in (USE_V | USE_A | USE_GRAVITY | USE_DAMPING, USE_V | USE_A):
        t1, t2 = np.empty(n * model.nv), np.empty(n * model.nv)
        assert _aba_block.aba_block(P, Q, model.nq, V, model.nv, T, model.nv, E, 0, t1, mode,
                                    n) == 0
        assert ab._aba_many(P, Q, model.nq, V, model.nv, T, model.nv, E, 0, t2, mode, n, 1) == 0
        np.testing.assert_array_equal(t1, t2)


def test_free_joint_below_a_joint_takes_the_per_state_kernel():
    b = rd.ModelBuilder("carrier")
    b.add_body("turntable", joint="revolute", axis="z",
               inertia=rd.Inertia.from_diag(2.0, diag=(0.1, 0.1, 0.2)))
    b.add_body("floater", "turntable", "free", xyz=(0.5, 0.0, 0.0),
               inertia=rd.Inertia.from_diag(1.0, com=(0.0, 0.1, 0.0), diag=(0.1, 0.2, 0.3)))
    model = b.build()
    q = random_states(model, 70, seed=2)[0]
    P = _entry.cache(model).P
    assert _crba_block.crba_block(P, q.ravel(), model.nq, np.empty(70 * model.nv ** 2),
                                  70) == _crba_block.PER_STATE
    M = rd.mass_matrix(model, q)
    np.testing.assert_array_equal(M, [rd.mass_matrix(model, x) for x in q])
    assert _crba_block.minv_block(P, q.ravel(), model.nq, np.empty(70 * model.nv ** 2),
                                  70) == _crba_block.PER_STATE
    np.testing.assert_array_equal(rd.inverse_mass_matrix(model, q),
                                  [rd.inverse_mass_matrix(model, x) for x in q])
    u = np.ones((70, model.nv))
    assert _aba_block.aba_block(P, q.ravel(), model.nq, u.ravel(), model.nv, u.ravel(),
                                model.nv, np.zeros(0), 0, np.empty(70 * model.nv), 7,
                                70) == _aba_block.PER_STATE
    np.testing.assert_array_equal(rd.aba(model, q, u, u),
                                  [rd.aba(model, x, y, y) for x, y in zip(q, u)])
    # M from the RNEA (an independent route): column k = τ(q, 0, e_k) − g(q)
    g = rd.gravity_forces(model, q)
    for k in range(model.nv):
        e = np.zeros(model.nv)
        e[k] = 1.0
        np.testing.assert_allclose(rd.rnea(model, q, np.zeros(model.nv), e, damping=False) - g,
                                   M[:, :, k], atol=1e-12)


def test_broadcast_rows(model):
    """One q (stride 0) against many velocities, and many q against one velocity."""
    q, u, ud, _ = random_states(model, 70, seed=3)
    np.testing.assert_array_equal(rd.rnea(model, q[0], u, ud),
                                  [rd.rnea(model, q[0], x, y) for x, y in zip(u, ud)])
    np.testing.assert_array_equal(rd.coriolis_centrifugal(model, q, u[0]),
                                  [rd.coriolis_centrifugal(model, x, u[0]) for x in q])
    np.testing.assert_array_equal(rd.rnea(model, q.reshape(7, 10, -1), u[0], ud[0]),
                                  rd.rnea(model, q, u[0], ud[0]).reshape(7, 10, -1))


@pytest.mark.parametrize("name", ["anymal_c", "irb120", "panda"])
def test_batch_against_pinocchio(name):
    twin = pin_twin(name)
    q, u, ud, _ = random_states(twin.model, 133, seed=13)
    ref = np.array([twin.rnea(*s) for s in zip(q, u, ud)])
    assert_rel(rd.rnea(twin.model, q, u, ud, damping=False), ref, what="rnea")
    nle = np.array([twin.nle(x, y) for x, y in zip(q, u)])
    g = np.array([twin.g(x) for x in q])
    assert_rel(rd.gravity_forces(twin.model, q), g, what="g")
    assert_rel(rd.nonlinear_effects(twin.model, q, u), nle, what="b + g")
    assert_rel(rd.coriolis_centrifugal(twin.model, q, u), nle - g, what="b")
    M = np.array([twin.M(x) for x in q])
    assert_rel(rd.mass_matrix(twin.model, q), M, what="M")
    assert_rel(rd.inverse_mass_matrix(twin.model, q), np.linalg.inv(M), what="M⁻¹")
    tau = ud * 5.0
    assert_rel(rd.aba(twin.model, q, u, tau, damping=False),
               np.array([twin.aba(*s) for s in zip(q, u, tau)]), what="aba")


def test_large_and_signed_zero_angles_use_the_single_calls_sin_cos():
    """Past |q| = 1e5 (and at ±0) a lane takes the single call's sin/cos route."""
    model = rd.models.panda()
    q, u, ud, _ = random_states(model, 64, seed=5)
    q[3, 0], q[10, 2], q[20, 4], q[30, 1], q[40, 5] = 1e5, -1.5e5, 3e7, -0.0, 0.0
    for name, (f, args) in _calls(model, q, u, ud).items():
        np.testing.assert_array_equal(f(*args), [f(*(x[k] for x in args)) for k in range(64)],
                                      err_msg=name)


def test_errors_name_the_first_failing_state():
    model = rd.models.anymal_c()
    q, u, ud, _ = random_states(model, 133, seed=9)
    calls = _calls(model, q, u, ud)
    for k in (0, 63, 64, 132):  # first / last lane of a block, the partial block
        bad = q.copy()
        bad[k, 10] = np.nan
        for f, args in calls.values():
            with pytest.raises(NonFiniteError, match=r"^q contains"):
                f(bad, *args[1:])
        zq = q.copy()
        zq[k, 3:7] = 0.0
        for f, args in calls.values():
            with pytest.raises(NotOnManifoldError, match="quaternion"):
                f(zq, *args[1:])
        bu = u.copy()
        bu[k, 2] = np.inf
        for f, args in calls.values():
            if len(args) > 1:
                with pytest.raises(NonFiniteError, match=r"^v contains"):
                    f(q, bu, *args[2:])
        ba = ud.copy()
        ba[k, 0] = np.nan
        with pytest.raises(NonFiniteError, match=r"^a contains"):
            rd.rnea(model, q, u, ba)
        with pytest.raises(NonFiniteError, match=r"^tau contains"):
            rd.aba(model, q, u, ba)
    # a zero quaternion in state 70 and NaN in state 100: the loop would stop at 70
    both = q.copy()
    both[70, 3:7] = 0.0
    both[100, 0] = np.nan
    with pytest.raises(NotOnManifoldError):
        rd.rnea(model, both, u, ud)
    with pytest.raises(NotOnManifoldError):
        rd.gravity_forces(model, both)
    with pytest.raises(NotOnManifoldError):
        rd.aba(model, both, u, ud)
    with pytest.raises(NotOnManifoldError):
        rd.inverse_mass_matrix(model, both)
    both[60, 0] = np.nan  # now a NaN comes first, in the block before
    with pytest.raises(NonFiniteError, match=r"^q contains"):
        rd.rnea(model, both, u, ud)
    # a NaN velocity of a later state does not hide a bad configuration of an earlier one
    bu = u.copy()
    bu[5, 0] = np.nan
    zq = q.copy()
    zq[3, 3:7] = 0.0
    with pytest.raises(NotOnManifoldError):
        rd.coriolis_centrifugal(model, zq, bu)
    # a near-zero but valid quaternion is normalized, not rejected
    ok = q.copy()
    ok[8, 3:7] *= 1e-5
    np.testing.assert_array_equal(rd.gravity_forces(model, ok)[8],
                                  rd.gravity_forces(model, ok[8]))


def test_singular_inertia_raises_as_the_single_call():
    """A massless tip link without armature: D_i = 0 in the ABA and M singular, in every
    state; the batch raises what the single call raises (the block falls back to the
    per-state kernel)."""
    b = rd.ModelBuilder("limp")
    b.add_body("l1", joint="revolute", axis="z",
               inertia=rd.Inertia.from_diag(1.0, com=(0.5, 0.0, 0.0), diag=(0.1, 0.1, 0.1)))
    b.add_body("l2", "l1", "revolute", axis="z", xyz=(1.0, 0.0, 0.0),
               inertia=rd.Inertia.from_diag(0.0))
    model = b.build()
    q, u, ud, _ = random_states(model, 70, seed=8)
    for f in (lambda: rd.aba(model, q[0], u[0], ud[0]), lambda: rd.aba(model, q, u, ud),
              lambda: rd.inverse_mass_matrix(model, q[0]),
              lambda: rd.inverse_mass_matrix(model, q)):
        with pytest.raises(InputError, match="not positive definite"):
            f()
    # a NaN in the first state is reported, as the loop would
    bad = q.copy()
    bad[0, 0] = np.nan
    with pytest.raises(NonFiniteError, match=r"^q contains"):
        rd.aba(model, bad, u, ud)
    with pytest.raises(NonFiniteError, match=r"^q contains"):
        rd.inverse_mass_matrix(model, bad)


def test_aba_with_external_wrenches_takes_the_per_state_kernel():
    model = rd.models.anymal_c()
    q, u, _, tau = random_states(model, 70, seed=6)
    fe = np.random.default_rng(1).normal(size=(70, model.nbodies, 6))
    np.testing.assert_array_equal(rd.aba(model, q, u, tau, fe),
                                  [rd.aba(model, *s) for s in zip(q, u, tau, fe)])
