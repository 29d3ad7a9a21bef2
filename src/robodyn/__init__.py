"""robodyn: ETH Zurich's Robot Dynamics course as fast, checked Python software.

The core API lives at the top level (``rd.load``, ``rd.frame_pose``, ...);
the layers are subpackages: ``spatial``, ``model``, ``kinematics``.
Heavy layers (the numba-compiled core) are imported on first use, so
``import robodyn`` stays fast.

>>> import robodyn as rd
>>> rd.spatial.rotz(0.0).shape
(3, 3)
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from robodyn import _numba_start

_numba_start.install()  # before any kernel is defined: robodyn's cache locator, fast loads

from robodyn import errors, spatial  # noqa: E402
from robodyn._version import __version__  # noqa: E402
from robodyn.model import (  # noqa: E402
    Inertia,
    Joint,
    JointType,
    Model,
    ModelBuilder,
    difference,
    integrate,
)

if TYPE_CHECKING:  # what __getattr__ serves lazily, spelled out for type checkers and IDEs
    from robodyn import control as control
    from robodyn import dynamics as dynamics
    from robodyn import fixedwing as fixedwing
    from robodyn import kinematics as kinematics
    from robodyn import rotorcraft as rotorcraft
    from robodyn import sim as sim
    from robodyn.control import CircleTrajectory as CircleTrajectory
    from robodyn.control import ComTask as ComTask
    from robodyn.control import CustomTask as CustomTask
    from robodyn.control import FramePoseTask as FramePoseTask
    from robodyn.control import HybridForceMotionControl as HybridForceMotionControl
    from robodyn.control import IKResult as IKResult
    from robodyn.control import Inequality as Inequality
    from robodyn.control import JointImpedance as JointImpedance
    from robodyn.control import JointInverseDynamics as JointInverseDynamics
    from robodyn.control import JointLimitTask as JointLimitTask
    from robodyn.control import JointLineTrajectory as JointLineTrajectory
    from robodyn.control import KinematicController as KinematicController
    from robodyn.control import LineTrajectory as LineTrajectory
    from robodyn.control import OperationalSpaceControl as OperationalSpaceControl
    from robodyn.control import OrientationTask as OrientationTask
    from robodyn.control import PolynomialTrajectory as PolynomialTrajectory
    from robodyn.control import PoseSample as PoseSample
    from robodyn.control import PositionTask as PositionTask
    from robodyn.control import PostureTask as PostureTask
    from robodyn.control import Sample as Sample
    from robodyn.control import SplineTrajectory as SplineTrajectory
    from robodyn.control import Task as Task
    from robodyn.control import TaskRows as TaskRows
    from robodyn.control import TaskSpaceInverseDynamics as TaskSpaceInverseDynamics
    from robodyn.control import TimeScaling as TimeScaling
    from robodyn.control import TrackingResult as TrackingResult
    from robodyn.control import WaypointTrajectory as WaypointTrajectory
    from robodyn.control import adaptive_damped_pinv as adaptive_damped_pinv
    from robodyn.control import damped_pinv as damped_pinv
    from robodyn.control import dynamic as dynamic
    from robodyn.control import dynamic_nullspace as dynamic_nullspace
    from robodyn.control import equal_priority as equal_priority
    from robodyn.control import inverse_kinematics as inverse_kinematics
    from robodyn.control import joint_limit_gradient as joint_limit_gradient
    from robodyn.control import kinematic as kinematic
    from robodyn.control import manipulability as manipulability
    from robodyn.control import manipulability_gradient as manipulability_gradient
    from robodyn.control import null_space_projector as null_space_projector
    from robodyn.control import pinv as pinv
    from robodyn.control import polynomial_trajectory as polynomial_trajectory
    from robodyn.control import pose_error as pose_error
    from robodyn.control import redundancy_resolution as redundancy_resolution
    from robodyn.control import solve_acceleration as solve_acceleration
    from robodyn.control import solve_velocity as solve_velocity
    from robodyn.control import strict_priority as strict_priority
    from robodyn.control import time_scaling as time_scaling
    from robodyn.control import track_trajectory as track_trajectory
    from robodyn.control import trajectories as trajectories
    from robodyn.control import trapezoidal_trajectory as trapezoidal_trajectory
    from robodyn.control import wbc as wbc
    from robodyn.control import weighted_pinv as weighted_pinv
    from robodyn.dynamics import BodyJacobians as BodyJacobians
    from robodyn.dynamics import OperationalSpace as OperationalSpace
    from robodyn.dynamics import Spring as Spring
    from robodyn.dynamics import SupportConsistentID as SupportConsistentID
    from robodyn.dynamics import SymbolicDynamics as SymbolicDynamics
    from robodyn.dynamics import SymbolicLink as SymbolicLink
    from robodyn.dynamics import SymbolicTree as SymbolicTree
    from robodyn.dynamics import aba as aba
    from robodyn.dynamics import angular_momentum as angular_momentum
    from robodyn.dynamics import body_com_jacobians as body_com_jacobians
    from robodyn.dynamics import centroidal_momentum as centroidal_momentum
    from robodyn.dynamics import centroidal_momentum_matrix as centroidal_momentum_matrix
    from robodyn.dynamics import christoffel_symbols as christoffel_symbols
    from robodyn.dynamics import constrained_forward_dynamics as constrained_forward_dynamics
    from robodyn.dynamics import constraint_projector as constraint_projector
    from robodyn.dynamics import contact_kinematics as contact_kinematics
    from robodyn.dynamics import coriolis_centrifugal as coriolis_centrifugal
    from robodyn.dynamics import coriolis_matrix as coriolis_matrix
    from robodyn.dynamics import dynamically_consistent_inverse as dynamically_consistent_inverse
    from robodyn.dynamics import generalized_momentum as generalized_momentum
    from robodyn.dynamics import gravity_forces as gravity_forces
    from robodyn.dynamics import hamiltonian as hamiltonian
    from robodyn.dynamics import impact_map as impact_map
    from robodyn.dynamics import inverse_mass_matrix as inverse_mass_matrix
    from robodyn.dynamics import joint_reaction_wrenches as joint_reaction_wrenches
    from robodyn.dynamics import kinetic_energy as kinetic_energy
    from robodyn.dynamics import lagrange_dynamics as lagrange_dynamics
    from robodyn.dynamics import lagrange_mass_matrix as lagrange_mass_matrix
    from robodyn.dynamics import linear_momentum as linear_momentum
    from robodyn.dynamics import mass_matrix as mass_matrix
    from robodyn.dynamics import nonlinear_effects as nonlinear_effects
    from robodyn.dynamics import operational_space_dynamics as operational_space_dynamics
    from robodyn.dynamics import operational_space_inertia as operational_space_inertia
    from robodyn.dynamics import passive_forces as passive_forces
    from robodyn.dynamics import potential_energy as potential_energy
    from robodyn.dynamics import rnea as rnea
    from robodyn.dynamics import spring_forces as spring_forces
    from robodyn.dynamics import spring_potential as spring_potential
    from robodyn.dynamics import (
        support_consistent_inverse_dynamics as support_consistent_inverse_dynamics,
    )
    from robodyn.dynamics import symbolic_dynamics as symbolic_dynamics
    from robodyn.dynamics import total_energy as total_energy
    from robodyn.dynamics.projected_newton_euler import (
        projected_newton_euler as projected_newton_euler,
    )
    from robodyn.kinematics import ContactAnalysis as ContactAnalysis
    from robodyn.kinematics import Kinematics as Kinematics
    from robodyn.kinematics import analytic_jacobian as analytic_jacobian
    from robodyn.kinematics import center_of_mass as center_of_mass
    from robodyn.kinematics import com_jacobian as com_jacobian
    from robodyn.kinematics import contact_analysis as contact_analysis
    from robodyn.kinematics import contact_jacobian as contact_jacobian
    from robodyn.kinematics import forward_kinematics as forward_kinematics
    from robodyn.kinematics import frame_acceleration_bias as frame_acceleration_bias
    from robodyn.kinematics import frame_jacobian as frame_jacobian
    from robodyn.kinematics import frame_jacobian_dot as frame_jacobian_dot
    from robodyn.kinematics import frame_jacobian_rotational as frame_jacobian_rotational
    from robodyn.kinematics import frame_jacobian_translational as frame_jacobian_translational
    from robodyn.kinematics import frame_pose as frame_pose
    from robodyn.kinematics import joint_torques_from_wrench as joint_torques_from_wrench
    from robodyn.model import robots as models  # noqa: F401 (rd.models)
    from robodyn.model.loaders import load as load

# name -> module that defines it; imported on first attribute access.
_LAZY_MODULES = {
    "models": "robodyn.model.robots",
    "kinematics": "robodyn.kinematics",
    "dynamics": "robodyn.dynamics",
    "control": "robodyn.control",
    "sim": "robodyn.sim",
    "rotorcraft": "robodyn.rotorcraft",
    "fixedwing": "robodyn.fixedwing",
}
_LAZY_FROM = {
    "load": "robodyn.model.loaders",
}
# every name in these modules' __all__
_LAZY_ALL_OF = ("robodyn.kinematics", "robodyn.dynamics", "robodyn.control")


def _lazy_getattr(name: str) -> Any:
    if name in _LAZY_MODULES:
        mod = importlib.import_module(_LAZY_MODULES[name])
        globals()[name] = mod
        return mod
    if name in _LAZY_FROM:
        val = getattr(importlib.import_module(_LAZY_FROM[name]), name)
        globals()[name] = val
        return val
    if name.startswith("_"):  # no public name is private: `from robodyn import _submodule`
        # asks here first, and must not import the heavy layers (≈ 1.3 s) to be told no
        raise AttributeError(f"module 'robodyn' has no attribute {name!r}")
    failed: ImportError | None = None
    for modname in _LAZY_ALL_OF:
        try:
            mod = importlib.import_module(modname)
        except ImportError as exc:  # a broken layer must not hide the others' names
            failed = failed or exc
            continue
        if name in getattr(mod, "__all__", ()):
            val = getattr(mod, name)
            globals()[name] = val
            return val
    raise AttributeError(f"module 'robodyn' has no attribute {name!r}") from failed


if not TYPE_CHECKING:  # checkers see the names imported above: a typo is an error, not Any
    __getattr__ = _lazy_getattr


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY_MODULES) | set(_LAZY_FROM))


__all__ = [
    "Inertia",
    "Joint",
    "JointType",
    "Model",
    "ModelBuilder",
    "__version__",
    "difference",
    "errors",
    "integrate",
    "spatial",
]
