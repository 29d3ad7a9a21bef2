"""robodyn's dynamic controllers driving a Franka Panda simulated by MuJoCo (issue 7, item 5).

MuJoCo loads the same URDF (its own parser, its own dynamics, RK4 at 2 kHz); the
controllers run at 1 kHz with zero-order hold. Every tracking figure below is
measured with MuJoCo's own kinematics (body ``panda_hand_tcp``, ``mj_jacBody``,
``mj_fullM``), not with robodyn's.
"""

from __future__ import annotations

import numpy as np
import pytest

import robodyn as rd
from robodyn.control.dynamic import (
    JointImpedance,
    OperationalSpaceControl,
    TaskSpaceInverseDynamics,
)
from robodyn.errors import InputError, UnknownNameError

mujoco = pytest.importorskip("mujoco")
MujocoPlant = rd.sim.MujocoPlant

Q_START = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
Q_TARGET = Q_START + np.array([0.3, 0.2, -0.2, 0.3, 0.2, -0.2, 0.3])
TCP = "panda_hand_tcp"


@pytest.fixture(scope="module")
def plant():
    return MujocoPlant.panda()


def _x(q):
    return np.r_[q, np.zeros(7)]


def _mj_pose_error(plant, T_des):
    """(position error [m], rotation error [rad]) of MuJoCo's TCP against T_des."""
    T = plant.frame_pose(TCP)
    dphi = rd.spatial.rotation_error(T_des[:3, :3], T[:3, :3])
    return float(np.linalg.norm(T_des[:3, 3] - T[:3, 3])), float(np.linalg.norm(dphi))


def _mj_M_J(plant):
    m, d = plant.mj_model, plant.mj_data
    mujoco.mj_forward(m, d)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    jp, jr = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    mujoco.mj_jacBody(m, d, jp, jr, m.body(TCP).id)
    return M, np.vstack([jp, jr])


def test_pd_gravity_compensation_reaches_joint_target(plant):
    """PD + ĝ from Q_START to Q_TARGET: after 3 s every joint is within 1e-5 rad of the
    target and at rest (|q̇| < 1e-3 rad/s). Gains K_p = 100 M_ii, K_d = 20 M_ii (ω = 10 rad/s,
    critically damped per joint) keep the held torque stable at 1 kHz."""
    Mii = np.diag(rd.mass_matrix(plant.model, Q_TARGET))
    ctrl = JointImpedance(plant.model, 100.0 * Mii, 20.0 * Mii, Q_TARGET)
    tr = plant.simulate(ctrl, _x(Q_START), 3.0, log_every=50)
    q, v = tr.x[-1, :7], tr.x[-1, 7:]
    assert np.abs(q - Q_TARGET).max() < 1e-5
    assert np.abs(v).max() < 1e-3
    assert np.abs(tr["q_error"][0]).max() > 0.29            # it really moved


def test_pd_without_gravity_compensation_static_offset_matches_mujoco_gravity(plant):
    """Without ĝ the arm settles where K_p (q* − q) = g(q), g taken from MuJoCo's
    qfrc_bias at the final state (rest): relative agreement 1e-6."""
    Mii = np.diag(rd.mass_matrix(plant.model, Q_TARGET))
    kp = 200.0 * Mii + 20.0
    kd = 25.0 * Mii
    ctrl = JointImpedance(plant.model, kp, kd, Q_TARGET, gravity_compensation=False)
    plant.simulate(ctrl, _x(Q_TARGET), 4.0, log_every=1000)
    x = plant.state()
    assert np.abs(x[7:]).max() < 1e-5
    g_mj = plant.mj_data.qfrc_bias.copy()                   # = g at rest (v = 0)
    offset = Q_TARGET - x[:7]
    np.testing.assert_allclose(kp * offset, g_mj, rtol=1e-6, atol=1e-9)
    assert np.abs(offset).max() > 5e-3                      # there is a sag to predict


def test_task_space_inverse_dynamics_reaches_pose(plant):
    """Task-space ID (k_p = 25, k_d = 10, critically damped at 5 rad/s) from Q_START to
    the pose of Q_TARGET: after 3 s MuJoCo's TCP is within 0.01 mm and 0.1 mrad of it;
    the error decays (below 5 % of its start after 1 s)."""
    T_des = rd.frame_pose(plant.model, Q_TARGET, "ee")
    ctrl = TaskSpaceInverseDynamics(plant.model, "ee", T_des, kp=25.0, kd=10.0,
                                    posture_kd=5.0)
    tr = plant.simulate(ctrl, _x(Q_START), 3.0, log_every=10)
    dp, dr = _mj_pose_error(plant, T_des)
    assert dp < 1e-5 and dr < 1e-4
    e = np.linalg.norm(tr["pose_error"], axis=1)
    k1 = np.searchsorted(tr.t, 1.0)
    assert e[0] > 0.1 and e[k1] < 0.05 * e[0]


def test_osc_nullspace_posture_on_mujoco(plant):
    """OSC (pose, k_p = 25, k_d = 10) with a null-space posture task toward Q_START.

    - MuJoCo's TCP reaches the target pose within 0.01 mm and 0.1 mrad after 3 s;
    - the posture task does not disturb the primary task: the TCP path with and without
      the posture torque differs by less than 0.1 mm at every control tick;
    - the posture task is satisfied in the null space at rest: with MuJoCo's own M and J,
      ‖Nᵀ τ₀‖ < 1e-3 ‖τ₀‖ (N = I − M⁻¹Jᵀ Λ J), while τ₀ itself is not small."""
    T_des = rd.frame_pose(plant.model, Q_TARGET, "ee")
    kp0, kd0 = 20.0, 5.0

    def run(q_posture):
        ctrl = OperationalSpaceControl(plant.model, "ee", T_des, kp=25.0, kd=10.0,
                                       q_posture=q_posture, kp_posture=kp0, kd_posture=kd0)
        path = []

        class Logged:
            rate = None

            def reset(self):
                ctrl.reset()

            def __call__(self, t, x):
                path.append(plant.frame_pose(TCP)[:3, 3].copy())
                return ctrl(t, x)

            @property
            def signals(self):
                return ctrl.signals

        plant.simulate(Logged(), _x(Q_START), 3.0, log_every=100)
        return np.array(path)

    free = run(None)
    posture = Q_START + np.array([0.4, 0.0, 0.4, 0.0, 0.0, 0.0, 0.0])
    path = run(posture)
    dp, dr = _mj_pose_error(plant, T_des)
    assert dp < 1e-5 and dr < 1e-4
    assert np.abs(path - free).max() < 1e-4
    q = plant.state()[:7]
    M, J = _mj_M_J(plant)
    X = np.linalg.solve(M, J.T)
    Lam = np.linalg.inv(J @ X)
    N = np.eye(7) - X @ Lam @ J
    tau0 = kp0 * (posture - q)
    assert np.linalg.norm(tau0) > 1.0
    assert np.linalg.norm(N.T @ tau0) < 1e-3 * np.linalg.norm(tau0)


class _OpenLoop:
    """τ(t) = g(q0) + a sin(ω t): depends on time only, held at 1 kHz."""

    rate = 1000.0

    def __init__(self, model):
        self.g0 = rd.gravity_forces(model, Q_START)
        self.a = np.array([3.0, -4.0, 2.0, 3.0, 0.5, 0.4, 0.2])

    def reset(self):
        pass

    def __call__(self, t, x):
        return self.g0 + self.a * np.sin(2.0 * np.pi * 1.5 * t)


def test_open_loop_matches_robot_system(plant):
    """The same torques give the same trajectory in MuJoCo and in robodyn's RobotSystem
    (both RK4 at 0.5 ms, the same held torques): |Δq| < 1e-9 rad, |Δq̇| < 1e-8 rad/s over
    1 s, while the arm moves by more than 0.1 rad."""
    ctrl = _OpenLoop(plant.model)
    tr_mj = plant.simulate(ctrl, _x(Q_START), 1.0)
    tr_rd = rd.sim.simulate(rd.sim.RobotSystem(plant.model), _x(Q_START), 1.0, 5e-4,
                            controller=ctrl, progress=False, log_every=2, engine="python")
    assert tr_mj.x.shape == tr_rd.x.shape
    np.testing.assert_allclose(tr_mj.t, tr_rd.t, atol=1e-12)
    assert np.abs(tr_mj.x[:, :7] - Q_START).max() > 0.1
    assert np.abs(tr_mj.x[:, :7] - tr_rd.x[:, :7]).max() < 1e-9
    assert np.abs(tr_mj.x[:, 7:] - tr_rd.x[:, 7:]).max() < 1e-8


def test_plant_passive_terms_follow_the_model(plant):
    m = plant.mj_model
    np.testing.assert_allclose(m.dof_damping, plant.model.damping)
    np.testing.assert_allclose(m.dof_armature, plant.model.armature)
    assert not m.jnt_limited.any() and not m.dof_frictionloss.any()
    limited = MujocoPlant.panda(joint_limits=True, damping=0.0)
    assert limited.mj_model.jnt_limited.all() and not limited.mj_model.dof_damping.any()


def test_plant_rejects_bad_configuration(plant):
    with pytest.raises(InputError, match="multiple of the MuJoCo timestep"):
        plant.simulate(None, _x(Q_START), 0.1, control_rate=300.0)
    with pytest.raises(InputError, match="shape"):
        plant.set_state(np.zeros(5))
    with pytest.raises(InputError, match="integrator"):
        MujocoPlant.panda(integrator="leapfrog")
    urdf = rd.models.example_robot_data_dir() / "robots/panda_description/urdf/panda.urdf"
    with pytest.raises(UnknownNameError, match="different joints"):
        MujocoPlant(urdf, rd.models.panda())                 # the fingers are not locked
    with pytest.raises(UnknownNameError, match="lock_joints"):
        MujocoPlant(urdf, rd.models.panda(), lock_joints=("panda_finger_joint3",))
