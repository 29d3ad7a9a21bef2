"""The joint-agnostic kernels against robodyn's current public functions on built-in robots."""

from __future__ import annotations

import numpy as np
import pytest

import robodyn as rd
from robodyn.dynamics._joint_core import JointCore

ROBOTS = ["irb120", "panda", "ur5", "anymal_b", "anymal_c", "planar_3r", "cart_pole"]
N_STATES = 100


def _rel(x, y) -> float:
    return float(np.abs(x - y).max() / max(1.0, np.abs(y).max()))


def _robot(name):
    try:
        return getattr(rd.models, name)()
    except rd.errors.RobodynError as e:  # example-robot-data missing
        pytest.skip(str(e))


@pytest.mark.parametrize("name", ROBOTS)
def test_kinematics_and_dynamics_equal_the_current_core(name):
    m = _robot(name)
    core = JointCore(m)
    rng = np.random.default_rng(11)
    frames = m.frame_names
    for n in range(N_STATES):
        q = m.random_configuration(rng)
        v, a = rng.normal(size=m.nv), rng.normal(size=m.nv)
        f = frames[n % len(frames)]
        assert _rel(core.frame_pose(q, f), rd.frame_pose(m, q, f)) < 1e-12
        assert _rel(core.frame_jacobian(q, f), rd.frame_jacobian(m, q, f)) < 1e-12
        assert _rel(core.rnea(q, v, a), rd.rnea(m, q, v, a, passive=True)) < 1e-12
        assert _rel(core.crba(q), rd.mass_matrix(m, q)) < 1e-12
        assert _rel(core.aba(q, v, a), rd.aba(m, q, v, a, passive=True)) < 1e-12
    T = core.body_poses(q)
    kin = rd.forward_kinematics(m, q)
    for i, b in enumerate(m.body_names):
        assert _rel(T[i], kin.body_pose(b)) < 1e-12
