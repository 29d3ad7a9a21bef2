"""The whole-body controller: a hierarchy of tasks solved as a hierarchical QP each tick.

Priority levels are lists of :mod:`~robodyn.control.wbc.tasks` objects (equal priority
within a level, strict between levels). At every tick the controller computes the
model quantities once (:class:`~robodyn.control.wbc.WholeBodyState`), assembles each
level's rows over x = (u̇, F_c, τ), solves the hierarchy
(:func:`~robodyn.control.wbc.hqp.solve_hierarchy`, DAQP by default) and applies τ.

>>> import numpy as np
>>> import robodyn as rd
>>> from robodyn.control import wbc
>>> m = rd.models.anymal_c()
>>> feet = ["LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT"]
>>> q = m.neutral(); q[2] = 0.6
>>> base = rd.FramePoseTask("base", rd.frame_pose(m, q, "base"), kp=100.0, kd=20.0)
>>> ctrl = wbc.WholeBodyController(m, feet, [
...     [wbc.EquationsOfMotion(), wbc.ContactConstraint(), wbc.FrictionCones(),
...      wbc.TorqueLimits()],
...     [wbc.MotionTask(base)],
...     [wbc.TorqueMinimization(weight=1e-3), wbc.ContactForceMinimization(weight=1e-4)]])
>>> sol = ctrl.solve(q, np.zeros(m.nv))
>>> bool(np.isclose(sol.forces[:, 2].sum(), 9.81 * m.total_mass))   # the feet carry the weight
True
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from robodyn.control.wbc.contacts import Contact, as_contacts
from robodyn.control.wbc.hqp import HierarchicalQP, HQPResult, Level
from robodyn.control.wbc.state import WholeBodyState, selection_matrix
from robodyn.control.wbc.tasks import WBCTask
from robodyn.errors import InputError, UnknownNameError
from robodyn.model.model import Model

__all__ = ["WBCSolution", "WholeBodyController", "assemble_level"]


@dataclass(frozen=True)
class WBCSolution:
    """One tick's answer: ``udot`` (nv,), ``forces`` (n_contacts, 3) world forces on the robot
    (zeros for inactive contacts and axes that are not variables), ``tau`` (na,), the
    solver's ``result`` (per-level residuals and slacks), and the tick's ``state``."""

    udot: np.ndarray
    forces: np.ndarray
    tau: np.ndarray
    result: HQPResult
    state: WholeBodyState


def assemble_level(tasks: Sequence[WBCTask], s: WholeBodyState, name: str = "") -> Level:
    """One priority level from ``tasks``: their equality rows stacked (each scaled by
    √weight), their inequalities stacked, ``hard`` if any task is."""
    A, b, C, d = [], [], [], []
    for t in tasks:
        eq = t.equality(s)
        if eq is not None:
            w = np.sqrt(t.weight)
            A.append(eq[0] * w)
            b.append(eq[1] * w)
        ineq = t.inequality(s)
        if ineq is not None:
            C.append(ineq[0])
            d.append(ineq[1])
    return Level(A=np.vstack(A) if A else None, b=np.concatenate(b) if b else None,
                 C=np.vstack(C) if C else None, d=np.concatenate(d) if d else None,
                 name=name or " + ".join(t.name for t in tasks),
                 hard=any(t.hard for t in tasks))


class WholeBodyController:
    """Hierarchical whole-body control of a (floating-base) robot; see the module doc.

    ``contacts``: :class:`Contact` objects or frame names (3D point contacts with
    ``mu``); ``hierarchy``: levels, each a task or a list of tasks, highest first;
    ``actuated``: actuated joints (default: all but a floating base); ``rate`` [Hz]
    (None: every simulation step); ``reference(t, controller)``: called at each tick
    before solving, to move task targets (trajectories; the measured state is
    ``controller.q``, ``controller.u``); ``solver``: "daqp",
    "quadprog" or "proxqp"; ``on_infeasible``: "raise" or "report" for hard levels.

    As a :class:`~robodyn.sim.system.Controller`: ``controller(t, x)`` with
    x = (q, u) returns τ (na,) and publishes ``signals`` (planned contact forces,
    solve time, per-level residuals). ``set_contacts(frames)`` picks the active
    subset (lifting a leg).
    """

    def __init__(self, model: Model, contacts: Sequence[Contact | str],
                 hierarchy: Sequence[WBCTask | Sequence[WBCTask]], *,
                 actuated: Sequence[str | int] | None = None, rate: float | None = None,
                 reference: Callable | None = None, solver: str = "daqp",
                 on_infeasible: str = "raise", tol: float = 1e-6):
        self.model = model
        self.contacts = as_contacts(contacts) if len(contacts) else ()
        bad = [c.frame for c in self.contacts
               if isinstance(c.frame, str) and c.frame not in model.frame_names]
        if bad:
            raise UnknownNameError(f"contact frames {bad} are not frames of {model.name!r}; "
                                   f"its frames: {list(model.frame_names)}")
        self.hierarchy = []
        for i, lv in enumerate(hierarchy):
            tasks = [lv] if isinstance(lv, WBCTask) else list(lv)
            bad = [t for t in tasks if not isinstance(t, WBCTask)]
            if bad or not tasks:
                raise InputError(f"hierarchy level {i} must be a WBCTask or a non-empty list of "
                                 f"them, got {bad or lv!r} (wrap kinematic tasks in MotionTask)")
            self.hierarchy.append(tasks)
        if not self.hierarchy:
            raise InputError("hierarchy is empty: give at least one level of tasks")
        self.S = selection_matrix(model, actuated)
        self.na = self.S.shape[0]
        self.rate = rate
        self.reference = reference
        self.solver, self.on_infeasible, self.tol = solver, on_infeasible, tol
        self.reset()

    def reset(self) -> None:
        """Before a run: all contacts active, no last solution."""
        self.signals: dict = {}
        self.last: WBCSolution | None = None
        self.active = tuple(c.frame for c in self.contacts)
        self.q = self.u = None
        self._solvers: dict[int, HierarchicalQP] = {}

    def set_contacts(self, frames: Sequence) -> None:
        """Make exactly ``frames`` (a subset of the contacts) active."""
        names = [c.frame for c in self.contacts]
        bad = [f for f in frames if f not in names]
        if bad:
            raise InputError(f"set_contacts: {bad} are not among the contacts {names}")
        self.active = tuple(f for f in names if f in frames)

    def solve(self, q, u, t: float = 0.0) -> WBCSolution:
        """Solve the hierarchy at (q, u); time ``t`` goes to ``reference``."""
        self.q, self.u = q, u
        if self.reference is not None:
            self.reference(t, self)
        t0 = time.perf_counter()
        active = [c for c in self.contacts if c.frame in self.active]
        s = WholeBodyState(self.model, q, u, active, self.S)
        levels = [assemble_level(tasks, s) for tasks in self.hierarchy]
        hqp = self._solvers.get(s.n)
        if hqp is None:                  # one reusable solver per problem size (stance)
            hqp = self._solvers[s.n] = HierarchicalQP(s.n, solver=self.solver, tol=self.tol,
                                                      on_infeasible=self.on_infeasible)
        res = hqp.solve(levels)
        udot, F, tau = s.split(res.x)
        forces = np.zeros((len(self.contacts), 3))
        for c in active:
            i = self.contacts.index(c)
            forces[i, list(c.rows)] = F[s.force_slice(c.frame).start - s.nv:
                                         s.force_slice(c.frame).stop - s.nv]
        sol = WBCSolution(udot, forces, tau, res, s)
        self.last = sol
        self.signals = {"planned_forces": forces.ravel(),
                        "solve_ms": np.array([1e3 * (time.perf_counter() - t0)]),
                        "level_residuals": np.array([lv.residual for lv in res.levels])}
        return sol

    def __call__(self, t: float, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        nq = self.model.nq
        return self.solve(x[:nq], x[nq:], t).tau
