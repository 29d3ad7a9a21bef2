"""The compiled loop's general kernel (floating base, soft contacts) equals the Python loop.

Independent routes: the Python loop (public kinematics API, SoftContact.forces, the
vectorized ABA, the integrators' Lie-group RK4) and the energy balance of a passive drop.
"""

from __future__ import annotations

import numpy as np
import pytest
from _sim_helpers import ANYMAL_FEET, anymal_drop_state

import robodyn as rd
from robodyn.errors import InputError, SimulationError
from robodyn.sim import (
    HardContacts,
    JointPD,
    Plane,
    RobotSystem,
    Sensor,
    SoftContact,
    _compiled,
    simulate,
)

pytestmark = pytest.mark.skipif(not _compiled.available,
                                reason="this dynamics core has no njit-callable aba1")

FEET = ANYMAL_FEET
RADIUS = 0.02


@pytest.fixture(scope="module")
def anymal():
    model = rd.models.anymal_c()
    # feet 3 cm above the ground (touchdown at ~0.08 s), rolled: they land one by one
    return model, anymal_drop_state(model, RADIUS)


def _soft(model, **kw):
    # Both loops sum J_P v, J_Pᵀ F and the dot products in different orders; a touchdown
    # with sticking friction amplifies those last-bit differences (with eps = 0.02 m/s and
    # a 500 Hz hold up to 1e-8 after 0.25 s; eps = 0.05 m/s: below 1e-12).
    c = SoftContact(FEET, stiffness=2e4, damping=2 * np.sqrt(2e4 * 12.0), friction=0.8,
                    radius=RADIUS, eps=0.05)
    return RobotSystem(model, contacts=[c], **kw)


def _penetrated(system, X) -> bool:
    c = system.contacts[0]
    F, _ = c.forces(system.model, X[:, :system.nq], X[:, system.nq:])
    return bool((F[..., 2] > 1.0).any())


@pytest.mark.parametrize("kw", [{}, {"gravity_compensation": True, "rate": 500.0}])
def test_anymal_drop_equals_python(anymal, kw):
    model, q = anymal
    sys = _soft(model, coulomb=0.1)
    if kw:  # two contact sets: hind feet without friction on a slightly raised, tilted plane
        front = SoftContact(FEET[::2], stiffness=2e4, damping=2 * np.sqrt(2e4 * 12.0),
                            friction=0.8, radius=RADIUS, eps=0.05)
        hind = SoftContact(FEET[1::2], Plane((0.05, 0.0, 1.0), 0.002), stiffness=3e4,
                           damping=400.0, radius=RADIUS)
        sys = RobotSystem(model, contacts=[front, hind], coulomb=0.1)
    pd = JointPD(sys, kp=300.0, kd=8.0, q_des=q[7:], **kw)
    x0 = sys.state(q)
    py = simulate(sys, x0, 0.2, 1e-3, pd, engine="python", log_every=3, progress=False)
    cc = simulate(sys, x0, 0.2, 1e-3, pd, engine="compiled", log_every=3, progress=False)
    assert cc.info["engine"] == "compiled" and py.info["engine"] == "python"
    assert _penetrated(sys, py.x)  # the feet did land
    assert np.array_equal(cc.t, py.t)
    assert np.abs(cc.x - py.x).max() <= 1e-9
    assert np.abs(cc.u - py.u).max() <= 1e-9 * 300
    assert np.allclose(cc["q_error"], py["q_error"], atol=1e-9)
    assert np.allclose(np.linalg.norm(cc.x[:, 3:7], axis=1), 1.0, atol=1e-12)


def test_arm_pushing_a_wall_equals_python():
    model = rd.models.irb120()
    wall = SoftContact("ee", Plane.wall(0.44), stiffness=5e3, damping=150.0, friction=0.5,
                       radius=0.01, eps=0.01)
    sys = RobotSystem(model, contacts=[wall], torque_limit=[60, 60, 30, 5, 5, 2], coulomb=0.05)
    q0 = np.array([0.1, 0.3, 0.2, 0.0, 0.6, 0.0])  # ee at x ≈ 0.41 m
    pd = JointPD(sys, kp=[500, 300, 100, 10, 5, 1], kd=[100, 60, 20, 2, 1, 0.2],
                 q_des=[0.1, 0.5, -0.2, 0.0, 0.6, 0.0], gravity_compensation=True)  # x ≈ 0.48
    x0 = sys.state(q0)
    py = simulate(sys, x0, 0.3, 1e-3, pd, engine="python", progress=False)
    cc = simulate(sys, x0, 0.3, 1e-3, pd, engine="compiled", progress=False)
    F, _ = wall.forces(model, py.x[:, :6], py.x[:, 6:])
    assert (F[:, 0, 0] < -1.0).any()  # the wall pushed back (−x)
    assert np.abs(cc.x - py.x).max() <= 1e-9
    assert np.abs(cc.u - py.u).max() <= 1e-7


@pytest.mark.parametrize("parallel", [False, True])
def test_batch_equals_each_rollout(anymal, parallel, monkeypatch):
    if parallel:  # the parallel kernel (one rollout per thread), from 2 rollouts on
        monkeypatch.setattr(_compiled, "PARALLEL_MIN", 2)
    model, q = anymal
    sys = _soft(model)
    pd = JointPD(sys, kp=300.0, kd=8.0)  # q_des: each rollout's own start
    rng = np.random.default_rng(3)
    Q = np.tile(q, (3, 1))
    Q[:, 7:] += 0.05 * rng.normal(size=(3, 12))
    X0 = sys.state(Q)
    tb = simulate(sys, X0, 0.15, 1e-3, pd, engine="compiled", progress=False)
    assert tb.x.shape == (151, 3, sys.nx)
    monkeypatch.setattr(_compiled, "PARALLEL_MIN", 8)
    for b in range(3):
        t1 = simulate(sys, X0[b], 0.15, 1e-3, pd, engine="compiled", progress=False)
        assert np.array_equal(tb.x[:, b], t1.x) and np.array_equal(tb.u[:, b], t1.u)
    assert not np.allclose(tb.x[-1, 0], tb.x[-1, 1])


def test_divergence_and_nan_raise_like_python(anymal):
    model, q = anymal
    sys = _soft(model, torque_limit=False)
    pd = JointPD(sys, kp=1e7, kd=1e5, q_des=q[7:] + 0.5)  # far too stiff for 1 kHz
    for engine in ("python", "compiled"):
        with pytest.raises(SimulationError, match="diverged") as info:
            simulate(sys, sys.state(q), 0.5, 1e-3, pd, engine=engine, progress=False)
        assert 0 < info.value.t < 0.5
    # an overflowing contact force (K = 1e308 on a foot below the ground): a non-finite
    # state within the step
    hot = RobotSystem(model, contacts=[SoftContact(FEET, stiffness=1e308, radius=RADIUS)])
    qb = q.copy()
    qb[2] -= 0.05
    pd = JointPD(hot, kp=300.0, kd=8.0)
    ts = []
    for engine in ("python", "compiled"):
        with pytest.raises(SimulationError) as info:
            simulate(hot, hot.state(qb), 0.1, 1e-3, pd, engine=engine, progress=False)
        ts.append(info.value.t)
    assert ts[0] == ts[1] == 0.0


def test_not_eligible_goes_to_python(anymal):
    model, q = anymal
    # hard contacts alone run compiled now (test_sim_compiled_hard.py); with soft ones: Python
    hard = RobotSystem(model, hard_contacts=HardContacts(FEET, radius=RADIUS),
                       contacts=[SoftContact(FEET)])
    pd = JointPD(hard, kp=300.0, kd=8.0)
    assert not _compiled.eligible(hard, pd, "rk4", None, hard.state(q))
    tr = simulate(hard, hard.state(q), 0.002, 1e-3, pd, progress=False)
    assert tr.info["engine"] == "python"
    with pytest.raises(InputError, match="compiled"):
        simulate(hard, hard.state(q), 0.002, 1e-3, pd, engine="compiled")
    soft = _soft(model)
    pd = JointPD(soft, kp=300.0, kd=8.0)
    x0 = soft.state(q)
    assert _compiled.eligible(soft, pd, "rk4", None, x0)
    assert not _compiled.eligible(soft, pd, "rk4", Sensor(delay=0.002), x0)
    assert not _compiled.eligible(soft, pd, "euler", None, x0)
    tr = simulate(soft, x0, 0.002, 1e-3, pd, sensor=Sensor(delay=0.001), progress=False)
    assert tr.info["engine"] == "python"
    wrench = RobotSystem(model, external_wrench=np.zeros((model.nbodies, 6)))
    assert not _compiled.eligible(wrench, JointPD(wrench, 1.0, 1.0), "rk4", None, x0)


def test_passive_drop_dissipates(anymal):
    """No controller: E = T + U + ½ K φ² (penetrating feet) never increases (damping,
    friction, joint damping), and the compiled run equals the Python one."""
    model, q = anymal
    sys = _soft(model)
    c = sys.contacts[0]
    x0 = sys.state(q)
    cc = simulate(sys, x0, 0.4, 1e-3, engine="compiled", progress=False)
    py = simulate(sys, x0, 0.15, 1e-3, engine="python", progress=False)
    assert cc.info["controller"] is None and np.abs(cc.x[:151] - py.x).max() <= 1e-9
    X = cc.x
    r = np.stack([rd.frame_pose(model, X[:, :sys.nq], f)[:, :3, 3] for f in FEET], axis=1)
    phi = r[..., 2] - RADIUS
    E = sys.energy(X) + 0.5 * c.stiffness * (np.minimum(phi, 0.0) ** 2).sum(axis=1)
    assert (phi < -1e-3).any()  # in contact
    assert np.diff(E).max() <= 1e-6 * abs(E[0])
    assert E[-1] < E[0] - 1.0  # dissipated


def test_auto_uses_compiled_once_compiled(anymal):
    model, q = anymal
    sys = _soft(model)
    pd = JointPD(sys, kp=300.0, kd=8.0)
    simulate(sys, sys.state(q), 0.002, 1e-3, pd, engine="compiled", progress=False)
    assert _compiled.worth_it(10, sys, pd) and _compiled.worth_it(100_000, sys, pd)
    tr = simulate(sys, sys.state(q), 0.002, 1e-3, pd, progress=False)
    assert tr.info["engine"] == "compiled"


def test_constant_input_batch_equals_python():
    model = rd.models.irb120()
    sys = RobotSystem(model, contacts=[SoftContact("ee", Plane.wall(0.44), friction=0.3,
                                                   radius=0.01)])
    X0 = sys.state(np.tile([0.1, 0.3, 0.2, 0.0, 0.6, 0.0], (2, 1)))
    U = np.array([[5.0, 10, 1, 0, 0, 0], [0.0, 20, 2, 0.1, 0, 0]])
    py = simulate(sys, X0, 0.2, 1e-3, u=U, engine="python", progress=False)
    cc = simulate(sys, X0, 0.2, 1e-3, u=U, engine="compiled", progress=False)
    assert cc.info["engine"] == "compiled" and cc.info["controller"] is None
    assert np.abs(cc.x - py.x).max() <= 1e-9 and np.array_equal(cc.u, py.u)
    with pytest.raises(InputError, match="u must broadcast"):
        simulate(sys, X0[0], 0.01, 1e-3, u=np.ones(3), engine="compiled")
