"""Statics by the principle of virtual work: τ = Jᵀ F.

A wrench F = (f, m) acting on the robot at a frame's origin (force f and
moment m in world coordinates) is balanced by the generalized forces
τ = J_e0ᵀ F (nv,); for a floating base the first six entries are the
generalized forces on u's base part (I_v_B, B_ω_IB).

>>> import numpy as np
>>> import robodyn as rd
>>> b = rd.ModelBuilder("1r")
>>> b.add_body("link", joint="revolute", axis="z")
>>> b.add_frame("tip", body="link", xyz=(1.0, 0.0, 0.0))
>>> rd.joint_torques_from_wrench(b.build(), np.zeros(1), "tip", [0.0, 2.0, 0, 0, 0, 0])
array([2.])
"""

from __future__ import annotations

import numpy as np

from robodyn._checks import as_array
from robodyn._typing import ArrayLike, FloatArray
from robodyn.kinematics.jacobians import frame_jacobian
from robodyn.model.model import Model

__all__ = ["joint_torques_from_wrench"]


def joint_torques_from_wrench(model: Model, q: ArrayLike, frame: str | int, wrench: ArrayLike,
                              reference: str = "world_aligned",
                              point: ArrayLike | None = None) -> FloatArray:
    """τ = Jᵀ F (..., nv) for a wrench F = (force, moment) (..., 6) at ``frame``'s origin.

    ``reference`` says in which coordinates F is given, matching
    :func:`frame_jacobian`'s reference: "world_aligned" (default: world axes,
    moment about the frame origin), "local" (frame axes, about the origin) or
    "world" (world axes, moment about the world origin). ``point``: the wrench
    acts at that point (frame coordinates) instead of the origin.

    >>> import numpy as np
    >>> import robodyn as rd
    >>> b = rd.ModelBuilder("1r")
    >>> b.add_body("link", joint="revolute", axis="z")
    >>> b.add_frame("tip", body="link", xyz=(1.0, 0.0, 0.0))
    >>> m = b.build()
    >>> rd.joint_torques_from_wrench(m, np.zeros((3, 1)), "tip", [0, 0, 0, 0, 0, 1.0])
    array([[1.],
           [1.],
           [1.]])
    """
    F = as_array(wrench, "wrench", (6,))
    J = frame_jacobian(model, q, frame, reference, point)
    return np.einsum("...ij,...i->...j", J, F)
