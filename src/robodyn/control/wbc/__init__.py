"""Whole-body control of floating-base robots as a hierarchical QP over x = (u̇, F_c, τ).

- :mod:`~robodyn.control.wbc.qp`: one interface to the dense QP solvers (DAQP default);
- :mod:`~robodyn.control.wbc.hqp`: the hierarchical least-squares / QP cascade;
- :mod:`~robodyn.control.wbc.contacts`: contacts and their linearized friction cones;
- :mod:`~robodyn.control.wbc.state`: one tick's M, b + g, J_c, J̇_c u and the layout of x;
- :mod:`~robodyn.control.wbc.tasks`: equations of motion, contact, motion, force,
  minimization tasks, torque limits and friction cones as rows over x;
- :mod:`~robodyn.control.wbc.controller`: :class:`WholeBodyController`;
- :mod:`~robodyn.control.wbc.support_consistent`: the non-QP baseline,
  :class:`SupportConsistentController`.

See ``docs/wbc.md``.
"""

from __future__ import annotations

from robodyn.control.wbc.contacts import *  # noqa: F403
from robodyn.control.wbc.contacts import __all__ as _c_all
from robodyn.control.wbc.controller import *  # noqa: F403
from robodyn.control.wbc.controller import __all__ as _ctrl_all
from robodyn.control.wbc.hqp import *  # noqa: F403
from robodyn.control.wbc.hqp import __all__ as _hqp_all
from robodyn.control.wbc.qp import *  # noqa: F403
from robodyn.control.wbc.qp import __all__ as _qp_all
from robodyn.control.wbc.state import *  # noqa: F403
from robodyn.control.wbc.state import __all__ as _s_all
from robodyn.control.wbc.support_consistent import *  # noqa: F403
from robodyn.control.wbc.support_consistent import __all__ as _sc_all
from robodyn.control.wbc.tasks import *  # noqa: F403
from robodyn.control.wbc.tasks import __all__ as _t_all

__all__ = [*_c_all, *_ctrl_all, *_hqp_all, *_qp_all, *_s_all, *_sc_all, *_t_all]
