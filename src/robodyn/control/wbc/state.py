"""One control tick's model quantities and the layout of x = (u̇, F_c, τ).

The equations of motion of a floating-base robot with contact forces F_c on it
(world frame) and actuator torques τ (S selects the actuated dofs):

    M(q) u̇ + b(q, u) + g(q) = Sᵀ τ + J_cᵀ F_c.

:class:`WholeBodyState` computes M, h = b + g, J_c and J̇_c u once per tick for
every task to share, and says where u̇, each contact's force and τ sit in x.

>>> import numpy as np
>>> import robodyn as rd
>>> from robodyn.control.wbc import WholeBodyState
>>> m = rd.models.anymal_c()
>>> q = m.neutral(); q[2] = 0.6
>>> s = WholeBodyState(m, q, np.zeros(m.nv), ["LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT"])
>>> s.n, s.udot, s.forces, s.tau          # 18 + 4·3 + 12 variables
(42, slice(0, 18, None), slice(18, 30, None), slice(30, 42, None))
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from robodyn._checks import as_array
from robodyn.control.wbc.contacts import Contact, as_contacts
from robodyn.dynamics.composite_rigid_body import mass_matrix
from robodyn.dynamics.newton_euler import nonlinear_effects
from robodyn.dynamics.operational_space import _selection
from robodyn.errors import InputError, ShapeError
from robodyn.kinematics.jacobians import frame_acceleration_bias, frame_jacobian
from robodyn.model.model import Model

__all__ = ["WholeBodyState", "selection_matrix"]


def selection_matrix(model: Model, actuated: Sequence[str | int] | None = None) -> np.ndarray:
    """S (na, nv): τ_generalized = Sᵀ τ. Default: every dof but a floating base's six.

    >>> import robodyn as rd
    >>> selection_matrix(rd.models.planar_legged(), rd.models.planar_legged().joint_names[3:]).shape
    (7, 10)
    """
    return _selection(model, actuated)


class WholeBodyState:
    """M, h = b + g, J_c (rows of the contacts' ``axes``), J̇_c u at (q, u), and the layout.

    ``contacts``: :class:`~robodyn.control.wbc.Contact` objects or frame names;
    ``S``: the selection matrix (default :func:`selection_matrix`). Attributes:
    ``M`` (nv, nv), ``h`` (nv,), ``Jc`` (nf, nv), ``Jc_dot_u`` (nf,), ``S`` (na, nv),
    ``n = nv + nf + na``, slices ``udot``, ``forces``, ``tau`` into x, and
    ``force_slice(frame)`` for one contact.
    """

    def __init__(self, model: Model, q, u, contacts: Sequence[Contact | str] = (),
                 S: np.ndarray | None = None):
        q = as_array(q, "q", (model.nq,))
        u = as_array(u, "u", (model.nv,))
        if q.shape != (model.nq,) or u.shape != (model.nv,):
            raise ShapeError(f"q and u must have shapes ({model.nq},) and ({model.nv},) "
                             f"(one state), got {q.shape} and {u.shape}")
        self.model, self.q, self.u = model, q, u
        self.contacts = as_contacts(contacts) if len(contacts) else ()
        nv = model.nv
        self.S = selection_matrix(model) if S is None else np.asarray(S, dtype=float)
        if self.S.ndim != 2 or self.S.shape[1] != nv:
            raise ShapeError(f"S must have shape (na, {nv}), got {self.S.shape}")
        self.M = mass_matrix(model, q)
        self.h = nonlinear_effects(model, q, u)
        nf = sum(c.dim for c in self.contacts)
        self.Jc = np.empty((nf, nv))
        self.Jc_dot_u = np.empty(nf)
        self._slices: dict = {}
        k = 0
        for c in self.contacts:
            r = list(c.rows)
            self.Jc[k : k + c.dim] = frame_jacobian(model, q, c.frame)[r]
            self.Jc_dot_u[k : k + c.dim] = frame_acceleration_bias(model, q, u, c.frame)[r]
            self._slices[c.frame] = slice(nv + k, nv + k + c.dim)
            k += c.dim
        na = self.S.shape[0]
        self.nv, self.nf, self.na = nv, nf, na
        self.n = nv + nf + na
        self.udot = slice(0, nv)
        self.forces = slice(nv, nv + nf)
        self.tau = slice(nv + nf, nv + nf + na)

    def force_slice(self, frame) -> slice:
        """Where the force of the contact at ``frame`` sits in x."""
        try:
            return self._slices[frame]
        except KeyError:
            raise InputError(f"{frame!r} is not an active contact; active: "
                             f"{list(self._slices)}") from None

    def rows(self, m: int) -> np.ndarray:
        """A zero block (m, n) to fill."""
        return np.zeros((m, self.n))

    def split(self, x) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(u̇, F_c, τ) of a solution x (n,)."""
        x = np.asarray(x, dtype=float)
        if x.shape != (self.n,):
            raise ShapeError(f"x must have shape ({self.n},), got {x.shape}")
        return x[self.udot], x[self.forces], x[self.tau]
