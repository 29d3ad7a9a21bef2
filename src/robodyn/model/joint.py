"""Joint types and the joint description a body hangs from."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum

import numpy as np

from robodyn.errors import InputError, ModelError

__all__ = ["Joint", "JointType"]


class JointType(IntEnum):
    """Joint types; the integer values are used by the compiled core."""

    FIXED = 0
    REVOLUTE = 1  # includes URDF "continuous" (unbounded revolute): one coordinate, the angle
    PRISMATIC = 2
    FREE = 3  # floating base: q = (r, ξ(w, x, y, z)), u = (I_v, B_ω)

    @property
    def nq(self) -> int:
        return (0, 1, 1, 7)[self]

    @property
    def nv(self) -> int:
        return (0, 1, 1, 6)[self]

    @classmethod
    def parse(cls, name: str | JointType) -> JointType:
        if isinstance(name, JointType):
            return name
        key = str(name).lower()
        aliases = {"fixed": cls.FIXED, "revolute": cls.REVOLUTE, "continuous": cls.REVOLUTE,
                   "hinge": cls.REVOLUTE, "prismatic": cls.PRISMATIC, "slide": cls.PRISMATIC,
                   "free": cls.FREE, "floating": cls.FREE}
        if key not in aliases:
            raise InputError(f"unknown joint type {name!r}; choose one of: "
                             + ", ".join(sorted(aliases)))
        return aliases[key]


def _inf(n: int, sign: float) -> np.ndarray:
    return np.full(n, sign * np.inf)


@dataclass(frozen=True, eq=False)
class Joint:
    """A joint: the motion of a child body relative to its parent.

    ``placement`` is parent_T_joint (4×4) at q = 0; the child body's frame is
    the joint frame moved by the joint: T_parent,child = placement · T_joint(q),
    with T_joint a rotation about (revolute) or translation along (prismatic)
    the unit ``axis`` expressed in the joint frame.
    Limits are per coordinate (``lower``/``upper``, length nq) and per velocity
    (``velocity``, ``effort``, ``armature``, ``damping``, length nv).
    """

    name: str
    type: JointType
    placement: np.ndarray = field(default_factory=lambda: np.eye(4))
    axis: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    lower: np.ndarray | None = None
    upper: np.ndarray | None = None
    velocity: np.ndarray | None = None
    effort: np.ndarray | None = None
    armature: np.ndarray | None = None
    damping: np.ndarray | None = None

    def __post_init__(self):
        t = JointType.parse(self.type)
        object.__setattr__(self, "type", t)
        T = np.array(self.placement, dtype=float)
        if T.shape != (4, 4) or not np.isfinite(T).all():
            raise ModelError(f"joint {self.name!r}: placement must be a finite 4x4 transform")
        R = T[:3, :3]
        if np.abs(R @ R.T - np.eye(3)).max() > 1e-6 or np.linalg.det(R) < 0:
            raise ModelError(f"joint {self.name!r}: placement rotation is not orthonormal")
        T[3] = (0.0, 0.0, 0.0, 1.0)
        a = np.array(self.axis, dtype=float).reshape(-1)
        if t in (JointType.REVOLUTE, JointType.PRISMATIC):
            n = np.linalg.norm(a) if a.shape == (3,) and np.isfinite(a).all() else 0.0
            if n < 1e-12:
                raise ModelError(f"joint {self.name!r}: axis must be a non-zero 3-vector, "
                                 f"got {self.axis!r}")
            a = a / n
        else:
            a = np.zeros(3)
        nq, nv = t.nq, t.nv

        def vec(x, n, default, what):
            v = np.array(default if x is None else x, dtype=float).reshape(-1)
            if v.size == 1 and n > 1:
                v = np.full(n, v[0])
            if v.shape != (n,) or np.isnan(v).any():
                raise ModelError(f"joint {self.name!r}: {what} must have {n} entries")
            v.flags.writeable = False
            return v

        lo = vec(self.lower, nq, _inf(nq, -1), "lower limits")
        hi = vec(self.upper, nq, _inf(nq, 1), "upper limits")
        if (lo > hi).any():
            raise ModelError(f"joint {self.name!r}: lower limit {lo} above upper limit {hi}")
        for name, val in (("placement", T), ("axis", a)):
            val.flags.writeable = False
            object.__setattr__(self, name, val)
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)
        object.__setattr__(self, "velocity", vec(self.velocity, nv, _inf(nv, 1), "velocity limits"))
        object.__setattr__(self, "effort", vec(self.effort, nv, _inf(nv, 1), "effort limits"))
        object.__setattr__(self, "armature", vec(self.armature, nv, np.zeros(nv), "armature"))
        object.__setattr__(self, "damping", vec(self.damping, nv, np.zeros(nv), "damping"))
        for what in ("velocity", "effort", "armature", "damping"):
            if (getattr(self, what) < 0).any():
                raise ModelError(f"joint {self.name!r}: {what} must be non-negative, got "
                                 f"{getattr(self, what).tolist()}")

    @property
    def nq(self) -> int:
        return self.type.nq

    @property
    def nv(self) -> int:
        return self.type.nv

    def __repr__(self) -> str:
        ax = "" if self.nq in (0, 7) else f", axis={np.round(self.axis, 4).tolist()}"
        return f"Joint({self.name!r}, {self.type.name.lower()}{ax})"
