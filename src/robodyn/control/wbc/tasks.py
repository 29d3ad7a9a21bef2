"""Whole-body tasks and constraints: rows over x = (u̇, F_c, τ) for the hierarchical QP.

Each object turns a :class:`~robodyn.control.wbc.WholeBodyState` into equality rows
A x ≈ b (minimized at its priority) and/or inequality rows C x ≤ d (the summary's
"operational space control as quadratic program"):

- :class:`EquationsOfMotion`: [M  −J_cᵀ  −Sᵀ] x = −b − g (hard);
- :class:`ContactConstraint`: [J_c 0 0] x = −J̇_c u − k_d J_c u (fixed contacts hold still);
- :class:`MotionTask`: [J_i 0 0] x = ẇ* − J̇_i u, any kinematic task of
  :mod:`robodyn.control.kinematic.tasks` (frame pose, position, orientation, CoM, posture)
  with its task-space PD feed-forward ẇ* = ẇ_ref + K_p e + K_d (w_ref − J u);
- :class:`ForceTask`: [0 E_i 0] x = F_i* (a contact's force);
- :class:`TorqueMinimization`, :class:`ContactForceMinimization`: [0 0 I] x = 0, [0 I 0] x = 0;
- :class:`TorqueLimits`: −τ_max ≤ τ ≤ τ_max; :class:`FrictionCones`: the pyramids of
  every active contact, unilateral normal forces (see :mod:`~robodyn.control.wbc.contacts`).

>>> import numpy as np
>>> import robodyn as rd
>>> from robodyn.control.wbc import WholeBodyState, EquationsOfMotion
>>> m = rd.models.anymal_c()
>>> q = m.neutral(); q[2] = 0.6
>>> s = WholeBodyState(m, q, np.zeros(m.nv), ["LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT"])
>>> A, b = EquationsOfMotion().equality(s)
>>> A.shape, bool(np.allclose(A[:, s.udot], s.M))
((18, 42), True)
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from robodyn._checks import as_array
from robodyn.control.kinematic.tasks import Task, _gain
from robodyn.control.wbc.state import WholeBodyState
from robodyn.errors import InputError, ShapeError

__all__ = [
    "ContactConstraint",
    "ContactForceMinimization",
    "EquationsOfMotion",
    "ForceTask",
    "FrictionCones",
    "MotionTask",
    "TorqueLimits",
    "TorqueMinimization",
    "WBCTask",
]

Rows = tuple[np.ndarray, np.ndarray] | None


class WBCTask:
    """Base class: ``equality(state)`` → (A, b) or None; ``inequality(state)`` → (C, d) or None.

    ``weight`` scales the task's rows against others of the same priority (equal
    priority by weighted stacking); ``hard`` tasks must hold exactly (the solver
    raises :class:`~robodyn.errors.InfeasibleError` when they cannot).
    """

    hard = False

    def __init__(self, *, weight: float = 1.0, name: str | None = None):
        self.weight = float(_gain(weight, "weight"))
        self.name = name or type(self).__name__

    def equality(self, s: WholeBodyState) -> Rows:
        return None

    def inequality(self, s: WholeBodyState) -> Rows:
        return None

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name!r}>"


class EquationsOfMotion(WBCTask):
    """M u̇ + b + g = Sᵀ τ + J_cᵀ F_c: rows [M  −J_cᵀ  −Sᵀ], b = −(b + g). Hard."""

    hard = True

    def equality(self, s):
        A = s.rows(s.nv)
        A[:, s.udot] = s.M
        A[:, s.forces] = -s.Jc.T
        A[:, s.tau] = -s.S.T
        return A, -s.h


class ContactConstraint(WBCTask):
    """Fixed contacts hold still: J_c u̇ = −J̇_c u − k_d J_c u (``kd`` damps drift). Hard."""

    hard = True

    def __init__(self, kd: float = 0.0, **kw):
        super().__init__(**kw)
        self.kd = float(_gain(kd, "kd"))

    def equality(self, s):
        idx = [i for i, r in enumerate(_contact_rows(s)) if r]
        if not idx:
            return None
        J = s.Jc[idx]
        A = s.rows(len(idx))
        A[:, s.udot] = J
        b = -s.Jc_dot_u[idx]
        if self.kd:
            b = b - self.kd * (J @ s.u)
        return A, b


def _contact_rows(s: WholeBodyState) -> list[bool]:
    """Per force row: does it belong to a fixed contact?"""
    out = []
    for c in s.contacts:
        out += [c.fixed] * c.dim
    return out


class MotionTask(WBCTask):
    """A kinematic task at the acceleration level: [J 0 0] x = ẇ* − J̇ u.

    ``task``: a :class:`robodyn.control.kinematic.Task` (its ``kp``, ``kd``, targets
    and feed-forward apply).

    >>> import numpy as np, robodyn as rd
    >>> from robodyn.control.wbc import WholeBodyState
    >>> m = rd.models.anymal_c(); q = m.neutral(); q[2] = 0.6
    >>> s = WholeBodyState(m, q, np.zeros(m.nv), ["LF_FOOT"])
    >>> T = rd.frame_pose(m, q, "base"); T[2, 3] += 0.1
    >>> A, b = MotionTask(rd.FramePoseTask("base", T, kp=100.0)).equality(s)
    >>> b.round(6).tolist()                  # K_p e: 100 · 0.1 m up
    [0.0, 0.0, 10.0, 0.0, 0.0, 0.0]
    """

    def __init__(self, task: Task, **kw):
        if not isinstance(task, Task):
            raise InputError(f"MotionTask needs a robodyn Task (FramePoseTask, ComTask, ...), "
                             f"got {type(task).__name__}")
        kw.setdefault("name", task.name)
        super().__init__(**kw)
        self.task = task

    def equality(self, s):
        r = self.task.acceleration(s.model, s.q, s.u)
        A = s.rows(r.dim)
        A[:, s.udot] = r.A
        w = np.sqrt(r.weight)
        return A * w[:, None], r.b * w


class ForceTask(WBCTask):
    """The force of the contact at ``frame`` (world, on the robot): [0 E 0] x = F*.

    ``force``: the desired components, one per axis of the contact's ``axes``
    (or of ``axes`` here, a subset). An inactive contact contributes no rows.
    """

    def __init__(self, frame, force: ArrayLike, axes: str | None = None, **kw):
        kw.setdefault("name", f"force {frame}")
        super().__init__(**kw)
        self.frame = frame
        self.axes = axes
        self.set_target(force)

    def set_target(self, force: ArrayLike) -> None:
        self.force = np.atleast_1d(as_array(force, "force", (None,)))

    def equality(self, s):
        c = next((c for c in s.contacts if c.frame == self.frame), None)
        if c is None:
            return None
        sl = s.force_slice(self.frame)
        cols = list(range(sl.start, sl.stop))
        if self.axes is not None:
            try:
                cols = [sl.start + c.axes.index(a) for a in self.axes]
            except ValueError:
                raise InputError(f"ForceTask axes {self.axes!r} are not among the contact "
                                 f"{self.frame!r}'s axes {c.axes!r}") from None
        if self.force.shape != (len(cols),):
            raise ShapeError(f"ForceTask {self.frame!r}: force must have {len(cols)} "
                             f"components, got shape {self.force.shape}")
        A = s.rows(len(cols))
        A[np.arange(len(cols)), cols] = 1.0
        return A, self.force.copy()


class TorqueMinimization(WBCTask):
    """min ‖τ − τ_ref‖² (``reference`` default 0)."""

    def __init__(self, reference: ArrayLike | None = None, **kw):
        super().__init__(**kw)
        self.reference = None if reference is None else as_array(reference, "reference",
                                                                  (None,))

    def equality(self, s):
        A = s.rows(s.na)
        A[:, s.tau] = np.eye(s.na)
        b = np.zeros(s.na) if self.reference is None else self.reference
        if b.shape != (s.na,):
            raise ShapeError(f"reference must have shape ({s.na},), got {b.shape}")
        return A, b


class ContactForceMinimization(WBCTask):
    """min ‖F_c‖² (spreads the load evenly over the contacts)."""

    def equality(self, s):
        if not s.nf:
            return None
        A = s.rows(s.nf)
        A[:, s.forces] = np.eye(s.nf)
        return A, np.zeros(s.nf)


class TorqueLimits(WBCTask):
    """−τ_max ≤ τ ≤ τ_max; ``limit``: scalar or (na,) [N m] (default: the model's effort
    limits of the actuated dofs). Hard."""

    hard = True

    def __init__(self, limit: ArrayLike | None = None, **kw):
        super().__init__(**kw)
        self.limit = None if limit is None else np.asarray(limit, dtype=float)
        if self.limit is not None and (np.isnan(self.limit).any() or (self.limit <= 0).any()):
            raise InputError(f"torque limit must be > 0, got {limit!r}")

    def inequality(self, s):
        if self.limit is None:
            lim = np.asarray(s.model.effort_limit)[np.argmax(s.S, axis=1)]
        else:
            lim = np.broadcast_to(self.limit, (s.na,))
        keep = np.flatnonzero(np.isfinite(lim))
        if not keep.size:
            return None
        C = s.rows(2 * keep.size)
        cols = s.tau.start + keep
        C[np.arange(keep.size), cols] = 1.0
        C[keep.size + np.arange(keep.size), cols] = -1.0
        return C, np.concatenate([lim[keep], lim[keep]])


class FrictionCones(WBCTask):
    """Every active contact's friction pyramid and normal-force bounds. Hard."""

    hard = True

    def inequality(self, s):
        blocks, rhs = [], []
        for c in s.contacts:
            G, h = c.friction_rows()
            C = s.rows(G.shape[0])
            C[:, s.force_slice(c.frame)] = G
            blocks.append(C)
            rhs.append(h)
        if not blocks:
            return None
        return np.vstack(blocks), np.concatenate(rhs)
