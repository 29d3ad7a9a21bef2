"""Model error: controllers built on a perturbed ``model_estimate`` (issue 7, item 2).

The plant is the exact IRB 120 (RobotSystem, RK4; the controller at every step, or inside
the dynamics for the tracking comparison);
the controllers see masses scaled ±20 % and centres of mass moved. Figures are checked
against the closed-loop algebra, not against earlier runs.
"""

from __future__ import annotations

import numpy as np
import pytest

import robodyn as rd
from robodyn.control.dynamic import (
    HybridForceMotionControl,
    JointInverseDynamics,
    OperationalSpaceControl,
    TaskSpaceInverseDynamics,
    pose_error,
)
from robodyn.errors import SingularityError

Q0 = np.array([0.1, 0.3, -0.2, 0.4, 0.6, 0.1])
KP, KD = 100.0, 20.0


def _run(model, ctrl, x0, t_final, dt=1e-3):
    return rd.sim.simulate(rd.sim.RobotSystem(model), x0, t_final, dt, controller=ctrl,
                           progress=False, engine="python")


@pytest.mark.parametrize("s", [0.8, 1.2])
def test_mass_scale_static_error_matches_prediction(irb, s):
    """All masses and inertias ×s in the estimate: at rest M Kp e = (1 − s)/s · g, i.e.
    e_ss = (1 − s)/s · Kp⁻¹ M⁻¹ g (from M q̈ + g = s (M Kp e + g)); agreement 1e-6."""
    ctrl = JointInverseDynamics(irb, KP, KD, Q0,
                                model_estimate=rd.model.perturb_inertias(irb, s))
    tr = _run(irb, ctrl, np.r_[Q0, np.zeros(6)], 3.0)
    q, v = tr.x[-1, :6], tr.x[-1, 6:]
    assert np.abs(v).max() < 1e-8
    e = Q0 - q
    M, g = rd.mass_matrix(irb, q), rd.gravity_forces(irb, q)
    pred = (1.0 - s) / s * np.linalg.solve(M, g) / KP
    assert np.abs(e).max() > 1e-3                           # the error is really there
    np.testing.assert_allclose(e, pred, rtol=1e-6, atol=1e-9)


def _sine_reference(t):
    w = 2.0 * np.pi * 0.5
    amp = np.array([0.4, 0.3, 0.3, 0.5, 0.4, 0.5])
    return Q0 + amp * np.sin(w * t), amp * w * np.cos(w * t), -amp * w**2 * np.sin(w * t)


class _ClosedLoop:
    """ẋ = f(x, controller(t, x)) as one system: continuous-time control (RK4 sees the
    torque at every stage), so that only the model error separates the runs."""

    def __init__(self, model, ctrl):
        self.robot, self.ctrl = rd.sim.RobotSystem(model), ctrl
        self.nx, self.nu = self.robot.nx, 0

    def f(self, t, x, u):
        return self.robot.f(t, x, self.ctrl(t, x))


def _tracking_error(model, estimate, kp=KP, kd=KD):
    ctrl = JointInverseDynamics(model, kp, kd, _sine_reference, model_estimate=estimate)
    q0, v0, _ = _sine_reference(0.0)
    tr = rd.sim.simulate(_ClosedLoop(model, ctrl), np.r_[q0, v0], 6.0, 2e-3, progress=False)
    e = np.abs(_sine_reference(tr.t[:, None])[0] - tr.x[:, :6]).max(axis=1)
    return e[(tr.t >= 1.0) & (tr.t < 3.5)].max(), e[tr.t >= 3.5].max()


def test_tracking_with_model_error_is_bounded_and_exact_model_wins(irb):
    """Tracking a 0.5 Hz sine in every joint (K_p = 100, K_d = 20): with the exact model
    the error stays below 1e-8 rad; with masses ±20 % (random per body) and centres of
    mass moved by up to 1 cm it is larger by > 10⁶× but bounded (< 0.3 rad) and does not
    grow (a periodic steady state: the last 2.5 s within 1 % of the 2.5 s before).
    Four times stiffer gains (K_p = 400, K_d = 40) cut it by 3-5× (the lecture's remedy)."""
    exact = _tracking_error(irb, irb)
    assert max(exact) < 1e-8
    for seed in (0, 1):
        est = rd.model.random_inertia_error(irb, 0.2, 0.01, rng=seed)
        early, late = _tracking_error(irb, est)
        assert early > 1e6 * max(exact)
        assert max(early, late) < 0.3
        assert late < 1.01 * early
        stiff = max(_tracking_error(irb, est, 400.0, 40.0))
        assert 3.0 < early / stiff < 5.0


@pytest.mark.parametrize("cls", [TaskSpaceInverseDynamics, OperationalSpaceControl])
def test_task_space_static_error_matches_prediction(irb, cls):
    """Task-space ID and OSC (k_p = 100, k_d = 20) on a 20 %-heavier estimate settle off the
    pose by e = (1 − s)/s · J M⁻¹ g / k_p (both laws give it for a square J: M̂ = s M,
    Λ̂ = s Λ, ĝ = s g), checked to 1e-6 relative; with the exact model the pose is reached
    to 1e-8."""
    T_des = rd.frame_pose(irb, Q0 + np.array([0.3, -0.2, 0.2, 0.3, -0.3, 0.2]), "ee")
    s = 1.2
    kw = {"damping": 0.0} if cls is TaskSpaceInverseDynamics else {}
    for est in (irb, rd.model.perturb_inertias(irb, s)):
        ctrl = cls(irb, "ee", T_des, kp=100.0, kd=20.0, model_estimate=est, **kw)
        tr = _run(irb, ctrl, np.r_[Q0, np.zeros(6)], 4.0)
        q, v = tr.x[-1, :6], tr.x[-1, 6:]
        assert np.abs(v).max() < 1e-7
        e = pose_error(T_des, rd.frame_pose(irb, q, "ee"))
        if est is irb:
            assert np.abs(e).max() < 1e-8
            continue
        J, M, g = rd.frame_jacobian(irb, q, "ee"), rd.mass_matrix(irb, q), rd.gravity_forces(irb, q)
        pred = (1.0 - s) / s * J @ np.linalg.solve(M, g) / 100.0
        assert np.linalg.norm(e[:3]) > 5e-3                  # millimetres off
        np.testing.assert_allclose(e, pred, rtol=1e-6, atol=1e-10)


def test_singular_lambda_without_damping_raises(irb):
    """At the IRB 120's wrist singularity (q = 0) Λ does not exist: OSC and hybrid control
    raise SingularityError unless damping is given; with damping the torque is finite."""
    q = np.zeros(6)
    x = np.r_[q, np.zeros(6)]
    T = rd.frame_pose(irb, q, "ee")
    with pytest.raises(SingularityError, match="damping"):
        OperationalSpaceControl(irb, "ee", T)(0.0, x)
    with pytest.raises(SingularityError, match="damping"):
        HybridForceMotionControl(irb, "ee", T, np.zeros(6), np.ones(6))(0.0, x)
    with pytest.raises(SingularityError, match="damping"):
        TaskSpaceInverseDynamics(irb, "ee", T, damping=0.0)(0.0, x)
    assert np.isfinite(OperationalSpaceControl(irb, "ee", T, damping=0.05)(0.0, x)).all()
    assert np.isfinite(TaskSpaceInverseDynamics(irb, "ee", T)(0.0, x)).all()
