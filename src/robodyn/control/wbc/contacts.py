"""Contacts of a whole-body controller and their linearized friction cones.

A contact is a point (the origin of ``frame``) where the environment pushes on the
robot with a force F_c (world coordinates, on the robot, the ``axes`` components
only: "xyz" for a 3D point foot, "xz" for the planar robot). A ``fixed`` contact
holds still (it enters J_c u̇ = −J̇_c u); a non-fixed one only carries a force
(a hand pushing a soft wall).

Friction: F_c must lie in the cone ‖F_t‖ ≤ μ F_n around the normal n. Its
inscribed pyramid of ``edges`` faces is linear: with tangents t_k = cos θ_k t_1 +
sin θ_k t_2, θ_k = 2πk/edges,

    t_kᵀ F − μ cos(π/edges) nᵀ F ≤ 0   (k = 1 … edges),     −nᵀ F ≤ −f_min,

so every force it admits is inside the true cone (μ cos(π/edges) is the inner
radius of the regular polygon inscribed in the circle of radius μ). For a planar
contact ("xz") the cone is the exact pair ±t_1ᵀ F ≤ μ nᵀ F.

>>> import numpy as np
>>> c = Contact("foot", mu=0.5, edges=4)
>>> G, h = c.friction_rows()
>>> G.shape, bool(np.all(G @ [0.0, 0.0, 1.0] <= h))     # a vertical force is inside
((5, 3), True)
>>> bool(np.all(G @ [0.6, 0.0, 1.0] <= h))             # |F_t| = 0.6 > μ F_n: outside
False
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from robodyn.errors import InputError

__all__ = ["Contact", "as_contacts"]

_AXES = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class Contact:
    """A point contact at the origin of ``frame`` (see the module doc).

    ``axes``: the world force components that are variables; ``normal``: the
    surface normal (world, unit after normalization); ``mu``: friction
    coefficient (None: no friction cone, only the normal bound); ``edges``: faces
    of the friction pyramid; ``f_min``/``f_max``: bounds on the normal force [N];
    ``fixed``: the point holds still (False: a force-only contact).
    """

    frame: str | int
    axes: str = "xyz"
    normal: tuple = (0.0, 0.0, 1.0)
    mu: float | None = 0.7
    edges: int = 4
    f_min: float = 0.0
    f_max: float = math.inf
    fixed: bool = True
    rows: tuple = field(init=False, repr=False)

    def __post_init__(self):
        try:
            rows = tuple(_AXES[c] for c in str(self.axes).lower())
        except KeyError:
            raise InputError(f"Contact {self.frame!r}: axes must be letters among x, y, z, "
                             f"got {self.axes!r}") from None
        if not rows or len(set(rows)) != len(rows):
            raise InputError(f"Contact {self.frame!r}: axes must name distinct axes, "
                             f"got {self.axes!r}")
        object.__setattr__(self, "rows", rows)
        n = np.asarray(self.normal, dtype=float)
        if n.shape != (3,) or not np.isfinite(n).all() or np.linalg.norm(n) < 1e-9:
            raise InputError(f"Contact {self.frame!r}: normal must be a nonzero finite 3-vector, "
                             f"got {self.normal!r}")
        object.__setattr__(self, "normal", tuple(n / np.linalg.norm(n)))
        if self.mu is not None and not (math.isfinite(self.mu) and self.mu >= 0):
            raise InputError(f"Contact {self.frame!r}: mu must be a finite number >= 0 or None, "
                             f"got {self.mu!r}")
        if int(self.edges) != self.edges or self.edges < 3:
            raise InputError(f"Contact {self.frame!r}: edges must be an integer >= 3, "
                             f"got {self.edges!r}")
        if not (math.isfinite(self.f_min) and self.f_max > self.f_min):
            raise InputError(f"Contact {self.frame!r}: need finite f_min < f_max, got "
                             f"f_min = {self.f_min!r}, f_max = {self.f_max!r}")

    @property
    def dim(self) -> int:
        """Number of force variables."""
        return len(self.rows)

    def _basis(self) -> tuple[np.ndarray, list[np.ndarray]]:
        """(n, tangents) expressed in the contact's force variables."""
        E = np.eye(3)[:, list(self.rows)]            # world force = E F
        n = E.T @ np.asarray(self.normal)
        if np.linalg.norm(n) < 1e-9:
            raise InputError(f"Contact {self.frame!r}: the normal {self.normal} has no component "
                             f"along the force axes {self.axes!r}")
        tangents = []
        if self.dim == 2:
            t = np.array([n[1], -n[0]])
            tangents = [t / np.linalg.norm(t), -t / np.linalg.norm(t)]
        elif self.dim == 3:
            nn = np.asarray(self.normal)
            a = np.eye(3)[int(np.argmin(np.abs(nn)))]
            t1 = np.cross(nn, a)
            t1 /= np.linalg.norm(t1)
            t2 = np.cross(nn, t1)
            th = 2 * np.pi * np.arange(self.edges) / self.edges
            tangents = [math.cos(a_) * t1 + math.sin(a_) * t2 for a_ in th]
        return n, tangents

    def friction_rows(self) -> tuple[np.ndarray, np.ndarray]:
        """(G, h): G F ≤ h, the pyramid faces, the unilateral bound and f_max if finite."""
        cached = self.__dict__.get("_rows_cache")
        if cached is None:
            cached = self._friction_rows()
            for a in cached:
                a.flags.writeable = False
            object.__setattr__(self, "_rows_cache", cached)
        return cached

    def _friction_rows(self) -> tuple[np.ndarray, np.ndarray]:
        n, tangents = self._basis()
        rows, rhs = [], []
        if self.mu is not None and tangents:
            mu = self.mu * (math.cos(math.pi / self.edges) if self.dim == 3 else 1.0)
            for t in tangents:
                rows.append(t - mu * n)
                rhs.append(0.0)
        rows.append(-n)
        rhs.append(-self.f_min)
        if math.isfinite(self.f_max):
            rows.append(n)
            rhs.append(self.f_max)
        return np.array(rows), np.array(rhs)

    def margin(self, F) -> float:
        """min over the true cone: μ F_n − ‖F_t‖ (≥ 0 inside; F_n − f_min when mu is None)."""
        F = np.asarray(F, dtype=float)
        Fw = np.zeros(3)
        Fw[list(self.rows)] = F
        nn = np.asarray(self.normal)
        fn = float(Fw @ nn)
        if self.mu is None:
            return fn - self.f_min
        return self.mu * fn - float(np.linalg.norm(Fw - fn * nn))


def as_contacts(contacts, axes: str = "xyz", mu: float | None = 0.7) -> tuple[Contact, ...]:
    """Contacts from Contact objects or frame names (which get ``axes`` and ``mu``)."""
    if isinstance(contacts, Contact | str | int):
        contacts = [contacts]
    out = tuple(c if isinstance(c, Contact) else Contact(c, axes=axes, mu=mu) for c in contacts)
    names = [c.frame for c in out]
    if len(set(names)) != len(names):
        raise InputError(f"contacts name the same frame twice: {names}")
    return out
