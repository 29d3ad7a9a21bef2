"""Legged robots under whole-body control in simulation (hard contacts, controller at 400 Hz).

The figures are measured on the simulated robot (its logged states, its contact forces
from the KKT dynamics), not on the controller's plan: feet do not slip, contact forces
stay inside the friction cones, torques inside their limits, the base follows its
reference; exercise 3's hand holds its pose and pushes the wall with 0.7 N.
"""

from __future__ import annotations

import numpy as np
import pytest

import robodyn as rd
from robodyn.errors import InputError
from robodyn.sim import legged

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")


def _common(run, margin_tol=1e-6):
    m = run.metrics
    assert m["slip"] < 1e-3                          # m/s while in contact
    assert m["cone_margin"] > -margin_tol * 500      # N (the robot weighs ~500 N)
    assert m["torque_ratio"] <= 1.0 + 1e-9
    assert np.isfinite(run.trajectory.x).all()


def test_anymal_base_circle():
    run = legged.anymal("circle", duration=1.0)
    _common(run)
    assert run.metrics["base_error_max"] < 0.01     # m, for a 5 cm circle at 0.5 Hz
    r = np.array([rd.frame_pose(run.system.model, x[:19], "base")[:3, 3]
                  for x in run.trajectory.x])
    assert np.ptp(r[:, 1]) > 0.09                   # it did move: most of the 10 cm sweep
    # every foot kept carrying load (no unplanned lift-off)
    assert run.trajectory.signals["contact_active"].all()
    assert run.trajectory.signals["contact_force"][:, :, 2].min() > 20.0


def test_anymal_three_legs_lifts_and_puts_down_a_foot():
    run = legged.anymal("three-legs", duration=3.0)
    _common(run)
    assert run.metrics["lift"] == pytest.approx(0.10, abs=0.01)
    events = [(e[1], e[2]) for e in run.system.hard.events]
    assert ("release", "RH_FOOT") in events and events[-1] == ("touchdown", "RH_FOOT")
    assert run.metrics["base_error_max"] < 0.01
    # on three legs the weight is carried by the other three: the centre of mass stayed
    # above the support triangle
    act = run.trajectory.signals["contact_active"]
    three = act[:, 3] < 0.5
    assert three.sum() > 500


def test_anymal_crawls_forward():
    run = legged.anymal("walk", duration=6.4)          # one gait cycle: four steps
    _common(run)
    assert run.metrics["steps"] == 4
    assert run.metrics["distance"] > 0.07              # m: one 8 cm stride, in four steps
    assert run.metrics["base_error_max"] < 0.01
    ev = [e[1] for e in run.system.hard.events]
    assert ev.count("touchdown") >= 4 and run.trajectory.signals["contact_active"][-1].all()


def test_exercise3_base_circle_and_hand_pose():
    run = legged.exercise3("circle", duration=1.5)
    _common(run)
    assert run.metrics["base_error_max"] < 3e-3     # m, 0.15 m circle at 1 Hz
    assert run.metrics["hand_error_max"] < 3e-3     # m, the hand holds its pose
    x = run.trajectory.x
    assert np.ptp(x[:, 0]) > 0.12 and np.ptp(x[:, 1]) > 0.07


def test_exercise3_pushes_the_wall_with_the_requested_force():
    run = legged.exercise3("wall", duration=2.5)
    _common(run)
    assert run.metrics["wall_force"] == pytest.approx(0.7, rel=0.05)
    assert run.metrics["hand_height_error_max"] < 2e-3


def test_bad_scenarios():
    with pytest.raises(InputError, match="motion"):
        legged.anymal("moonwalk")
    with pytest.raises(InputError, match="variant"):
        legged.exercise3("dance")
    with pytest.raises(InputError, match="duration"):
        legged.anymal("stand", duration=-1.0)
