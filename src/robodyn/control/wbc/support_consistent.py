"""Support-consistent inverse dynamics as a controller: the summary's non-QP baseline.

The desired accelerations come from the motion tasks by the strict-priority
null-space recursion, with the contact constraint on top so that u̇* is
support-consistent:

    J_c u̇* = −J̇_c u,   then   J_i u̇* = ẇ_i* − J̇_i u  (i = 1, 2, … in the null spaces above),

and the torques from projecting the equations of motion into the support null
space N_c = I − J_c⁺ J_c:

    τ* = (N_cᵀ Sᵀ)⁺ N_cᵀ (M u̇* + b + g) + 𝒩(N_cᵀ Sᵀ) τ0*.

Unlike the QP it knows no inequalities: friction cones and torque limits are not
enforced (the contact forces are whatever the motion needs).

>>> import numpy as np
>>> import robodyn as rd
>>> from robodyn.control import wbc
>>> m = rd.models.anymal_c()
>>> q = m.neutral(); q[2] = 0.6
>>> base = rd.FramePoseTask("base", rd.frame_pose(m, q, "base"))
>>> ctrl = wbc.SupportConsistentController(m, ["LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT"],
...                                        [base])
>>> tau = ctrl(0.0, np.concatenate([q, np.zeros(m.nv)]))
>>> tau.shape, bool(np.isclose(ctrl.last.contact_forces[2::3].sum(), 9.81 * m.total_mass))
((12,), True)
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from robodyn.control.kinematic.priority import strict_priority
from robodyn.control.kinematic.tasks import Task
from robodyn.dynamics.constrained import contact_kinematics
from robodyn.dynamics.operational_space import support_consistent_inverse_dynamics
from robodyn.errors import InputError

__all__ = ["SupportConsistentController"]


class SupportConsistentController:
    """τ* by support-consistent inverse dynamics of prioritized motion tasks.

    ``contacts``: frame names of the point contacts (all held still);
    ``tasks``: kinematic tasks (or lists of them, equal priority), highest first;
    ``actuated``: actuated joints (default: all but a floating base); ``rate`` [Hz];
    ``reference(t, controller)`` moves targets each tick. ``last`` holds the
    :class:`~robodyn.dynamics.SupportConsistentID` of the last tick, ``udot`` its u̇*.
    """

    def __init__(self, model, contacts: Sequence[str], tasks: Sequence, *,
                 actuated: Sequence | None = None, rate: float | None = None,
                 reference: Callable | None = None):
        self.model = model
        self.contacts = [contacts] if isinstance(contacts, str) else list(contacts)
        if not self.contacts:
            raise InputError("SupportConsistentController needs at least one contact frame")
        self.tasks = [[t] if isinstance(t, Task) else list(t) for t in tasks]
        for lv in self.tasks:
            if not lv or not all(isinstance(t, Task) for t in lv):
                raise InputError(f"tasks must be robodyn Tasks or lists of them, got {lv!r}")
        self.actuated = actuated
        self.rate, self.reference = rate, reference
        self.reset()

    def reset(self) -> None:
        self.signals: dict = {}
        self.last = None
        self.udot = None

    def solve(self, q, u, t: float = 0.0):
        """The SupportConsistentID result at (q, u)."""
        if self.reference is not None:
            self.reference(t, self)
        m = self.model
        Jc, Jdu, _ = contact_kinematics(m, q, u, self.contacts)
        keep = np.abs(Jc).max(axis=1) > 1e-12                   # planar robots: no y rows
        levels = [(Jc[keep], -Jdu[keep])]
        levels += [[t.acceleration(m, q, u) for t in lv] for lv in self.tasks]
        udot = strict_priority(levels)
        res = support_consistent_inverse_dynamics(m, q, u, udot, self.contacts,
                                                  actuated=self.actuated)
        self.last, self.udot = res, udot
        self.signals = {"contact_forces": res.contact_forces}
        return res

    def __call__(self, t: float, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        nq = self.model.nq
        return self.solve(x[:nq], x[nq:], t).tau
