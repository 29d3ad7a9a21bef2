"""Control: kinematic control and inverse kinematics (``robodyn.control.kinematic``),
trajectories (``robodyn.control.trajectories``), the dynamic controllers
(``robodyn.control.dynamic``: joint impedance, inverse dynamics, operational space, hybrid) and
whole-body control of floating-base robots as a hierarchical QP (``robodyn.control.wbc``).

Every public name is also available at the top level (``rd.inverse_kinematics``,
``rd.FramePoseTask``, ``rd.LineTrajectory``, ...). See ``docs/control.md``.

>>> import robodyn as rd
>>> rd.control.damped_pinv([[1.0, 0.0]], 0.0)
array([[1.],
       [0.]])
"""

from __future__ import annotations

from robodyn.control import dynamic, kinematic, trajectories, wbc
from robodyn.control.dynamic import *  # noqa: F403
from robodyn.control.dynamic import __all__ as _dyn_all
from robodyn.control.kinematic import *  # noqa: F403
from robodyn.control.kinematic import __all__ as _kin_all
from robodyn.control.trajectories import *  # noqa: F403
from robodyn.control.trajectories import __all__ as _traj_all

__all__ = ["dynamic", "kinematic", "trajectories", "wbc", *_kin_all, *_traj_all, *_dyn_all]
