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


def __getattr__(name: str):
    if name in _LAZY_MODULES:
        mod = importlib.import_module(_LAZY_MODULES[name])
        globals()[name] = mod
        return mod
    if name in _LAZY_FROM:
        val = getattr(importlib.import_module(_LAZY_FROM[name]), name)
        globals()[name] = val
        return val
    if name.startswith("__"):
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
