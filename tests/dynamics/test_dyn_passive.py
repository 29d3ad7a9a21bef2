"""rnea and aba are the rigid-body dynamics by default; joint damping only with passive=True."""

from __future__ import annotations

import numpy as np

import robodyn as rd
from robodyn.sim.robot import RobotSystem

D = 0.5  # viscous joint damping [N m s/rad]


def _damped_pendulum():
    b = rd.ModelBuilder("damped pendulum")
    b.add_body("link", joint="revolute", axis="y", damping=D,
               inertia=rd.Inertia.from_diag(2.0, com=(0, 0, -0.5)))
    return b.build()


def test_rnea_default_leaves_damping_out():
    m = _damped_pendulum()
    q, v, a = np.array([np.pi / 2]), np.array([1.0]), np.array([0.0])
    # held horizontal: m g l = 2 * 9.81 * 0.5; a single joint has no velocity product term
    np.testing.assert_allclose(rd.rnea(m, q, v, a), [9.81], rtol=1e-12)
    np.testing.assert_allclose(rd.rnea(m, q, v, a, passive=True), [9.81 + D * 1.0], rtol=1e-12)
    # batched and the former keyword agree with the single-state forms
    np.testing.assert_allclose(rd.rnea(m, np.stack([q, q]), np.stack([v, v]), [a, a]),
                               [[9.81], [9.81]], rtol=1e-12)
    np.testing.assert_allclose(rd.rnea(m, q, v, a, damping=True), [9.81 + D], rtol=1e-12)


def test_aba_default_leaves_damping_out():
    m = _damped_pendulum()
    q, v, tau = np.array([np.pi / 2]), np.array([1.0]), np.array([9.81])
    np.testing.assert_allclose(rd.aba(m, q, v, tau), [0.0], atol=1e-12)
    inertia = rd.mass_matrix(m, q)[0, 0]
    np.testing.assert_allclose(rd.aba(m, q, v, tau, passive=True), [-D / inertia], rtol=1e-12)
    np.testing.assert_allclose(rd.aba(m, [q, q], [v, v], [tau, tau], passive=True),
                               [[-D / inertia]] * 2, rtol=1e-12)


def test_simulator_still_applies_damping():
    m = _damped_pendulum()
    x = np.array([np.pi / 2, 1.0])
    u = np.array([9.81])
    inertia = rd.mass_matrix(m, x[:1])[0, 0]
    np.testing.assert_allclose(RobotSystem(m, torque_limit=False).f(0.0, x, u), [1.0, -D / inertia],
                               rtol=1e-12)
    np.testing.assert_allclose(RobotSystem(m, torque_limit=False, damping=False).f(0.0, x, u),
                               [1.0, 0.0], atol=1e-12)
