"""robodyn's exceptions: one base class, one subclass per kind of failure.

Every error robodyn raises on purpose is a :class:`RobodynError`, so a caller
can catch them all at once; the subclasses say what went wrong. Messages name
the offending argument and, where there is a finite set of valid choices, list
them.

>>> import robodyn as rd
>>> try:
...     rd.spatial.skew([1.0, 2.0])
... except rd.errors.ShapeError as e:
...     print(e)
v must have shape (..., 3), got (2,)
"""

from __future__ import annotations

__all__ = [
    "ConvergenceError",
    "InfeasibleError",
    "InputError",
    "ModelError",
    "ModelFileError",
    "ModelWarning",
    "NonFiniteError",
    "NotOnManifoldError",
    "RobodynError",
    "ShapeError",
    "SimulationError",
    "SingularityError",
    "UnknownNameError",
]


class RobodynError(Exception):
    """Base class of every exception robodyn raises on purpose."""


class InputError(RobodynError, ValueError):
    """An argument has the wrong value: shape, finiteness, range or choice."""


class ShapeError(InputError):
    """An array argument has the wrong shape."""


class NonFiniteError(InputError):
    """An array argument contains NaN or infinity."""


class NotOnManifoldError(InputError):
    """A rotation matrix is not orthonormal, a quaternion is zero, and the like."""


class ModelError(RobodynError):
    """A robot model is inconsistent (cycles, missing parents, bad inertia, ...)."""


class ModelFileError(ModelError):
    """A model file cannot be read or parsed safely."""


class ModelWarning(UserWarning):
    """A model loads but describes something physically doubtful (an inertia that violates
    the triangle inequality); the loaders' ``strict=True`` turns it into a ModelFileError."""


class UnknownNameError(ModelError, LookupError):
    """A body, joint or frame name is not in the model."""

    def __str__(self) -> str:  # LookupError would quote the message
        return str(self.args[0]) if self.args else ""


class ConvergenceError(RobodynError):
    """An iterative algorithm (IK, trim, QP) did not converge."""


class InfeasibleError(RobodynError):
    """An optimization problem (a QP, a priority level that must hold) has no feasible point.

    ``level`` names the failing priority level where there is one.
    """

    def __init__(self, message: str, level: str | None = None):
        super().__init__(message)
        self.level = level


class SingularityError(RobodynError):
    """A configuration is singular where a regular one is needed (gimbal lock, rank loss)."""


class SimulationError(RobodynError):
    """A simulation diverged or produced a non-finite state.

    When raised by the simulation loop it carries where it happened: ``t`` (the
    time), ``x`` (the bad state), ``x_prev`` (the last good one) and
    ``trajectory`` (the log up to the last good step); otherwise these are None.
    """

    t: float | None = None
    x: object = None
    x_prev: object = None
    trajectory: object = None
