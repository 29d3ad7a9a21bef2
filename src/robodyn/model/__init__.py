"""Robot models: the immutable kinematic tree, its builder, loaders and built-in robots."""

from __future__ import annotations

from robodyn.model.builder import ModelBuilder, make_transform
from robodyn.model.configuration import difference, integrate, neutral, random_configuration
from robodyn.model.inertia import Inertia
from robodyn.model.joint import Joint, JointType
from robodyn.model.model import Body, CoreModel, Frame, Model

__all__ = [
    "Body",
    "CoreModel",
    "Frame",
    "Inertia",
    "Joint",
    "JointType",
    "Model",
    "ModelBuilder",
    "difference",
    "integrate",
    "make_transform",
    "neutral",
    "random_configuration",
]

# Loaders (their heavy dependencies, defusedxml and mujoco, are imported on first use).
from robodyn.model.dh import from_axis_offsets, from_dh
from robodyn.model.loaders import load
from robodyn.model.mjcf import from_mjmodel, load_mjcf
from robodyn.model.urdf import load_urdf

__all__ += ["from_axis_offsets", "from_dh", "from_mjmodel", "load", "load_mjcf", "load_urdf"]

from robodyn.model.perturb import perturb_inertias, random_inertia_error  # noqa: E402

__all__ += ["perturb_inertias", "random_inertia_error"]
