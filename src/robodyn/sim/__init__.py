"""Simulation: the system and controller contracts, integrators, the loop, logs.

``simulate(system, x0, t_final, dt, controller=None, integrator="rk4")`` runs
any :class:`System` (ẋ = f(t, x, u) on a manifold) under a :class:`Controller`
at its own rate and returns a :class:`Trajectory`; :class:`RobotSystem` turns a
robot model into a system (ABA, limits, friction, soft or hard contacts);
:func:`simulate_batch` runs many rollouts at once. See ``docs/sim.md``.
The scenario modules ``legged`` and ``legged_gait`` load on first attribute access
(``rd.sim.legged.anymal(...)`` after a plain ``import robodyn``).
"""

from __future__ import annotations

import importlib

from robodyn.sim.batch import simulate_batch
from robodyn.sim.contacts import HardContacts, Plane, SoftContact
from robodyn.sim.controllers import JointPD, StiffGainWarning, gain_stability
from robodyn.sim.integrators import (
    RK4,
    AdaptiveRK4,
    DormandPrince,
    ExplicitEuler,
    ImplicitFast,
    Integrator,
    ScipyIVP,
    SemiImplicitEuler,
    get_integrator,
    step,
)
from robodyn.sim.loop import Sensor, simulate
from robodyn.sim.mujoco_plant import MujocoPlant
from robodyn.sim.robot import RobotSystem
from robodyn.sim.system import (
    Controller,
    System,
    difference_state,
    integrate_state,
    is_manifold,
    tangent_size,
)
from robodyn.sim.trajectory import Trajectory

__all__ = [
    "RK4",
    "AdaptiveRK4",
    "Controller",
    "DormandPrince",
    "ExplicitEuler",
    "HardContacts",
    "ImplicitFast",
    "Integrator",
    "JointPD",
    "MujocoPlant",
    "Plane",
    "RobotSystem",
    "ScipyIVP",
    "SemiImplicitEuler",
    "Sensor",
    "SoftContact",
    "StiffGainWarning",
    "System",
    "Trajectory",
    "difference_state",
    "gain_stability",
    "get_integrator",
    "integrate_state",
    "is_manifold",
    "simulate",
    "simulate_batch",
    "step",
    "tangent_size",
]

_LAZY_SUBMODULES = ("legged", "legged_gait")


def __getattr__(name: str):
    if name in _LAZY_SUBMODULES:
        return importlib.import_module(f"robodyn.sim.{name}")  # also sets it as an attribute
    raise AttributeError(f"module 'robodyn.sim' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY_SUBMODULES))
