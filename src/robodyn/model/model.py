"""The immutable kinematic tree: bodies, joints, inertias, frames and limits."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from robodyn._typing import ArrayLike, FloatArray, Seed, Shape
from robodyn.errors import InputError, UnknownNameError
from robodyn.model.inertia import Inertia
from robodyn.model.joint import Joint, JointType

__all__ = ["Body", "CoreModel", "Frame", "Model"]

# Column layout of CoreModel.floats (one row per body), shared by every compiled kernel.
F_ROT = slice(0, 9)  # placement rotation C_parent,joint, row-major
F_POS = slice(9, 12)  # placement translation parent_r_parent,joint
F_AXIS = slice(12, 15)  # joint axis in the joint frame
F_MASS = 15
F_COM = slice(16, 19)  # B_r_BS
F_INERTIA = slice(19, 28)  # B_Θ_S about the CoM, row-major
F_ARMATURE = 28
F_DAMPING = 29
N_FLOATS = 30
# Columns of CoreModel.ints: joint type, parent body (-1 = world), first q index, first v index.
I_TYPE, I_PARENT, I_Q, I_V = 0, 1, 2, 3


@dataclass(frozen=True, eq=False)
class Body:
    """A rigid body hanging from its ``parent`` body (-1: the world) by ``joint``."""

    name: str
    parent: int
    joint: Joint
    inertia: Inertia

    def __repr__(self) -> str:
        return f"Body({self.name!r}, parent={self.parent}, {self.joint!r}, {self.inertia!r})"


@dataclass(frozen=True, eq=False)
class Frame:
    """A named frame rigidly attached to ``body`` (-1: the world): body_T_frame = ``placement``.

    ``kind`` is "body" (a body or a merged URDF link), "joint" or "op" (an
    operational frame such as an end effector).
    """

    name: str
    body: int
    placement: np.ndarray
    kind: str = "op"


@dataclass(frozen=True, eq=False)
class CoreModel:
    """The flat form of a Model that compiled kernels take (built once per model)."""

    ints: np.ndarray  # (nb, 4) int64: type, parent, iq, iv
    floats: np.ndarray  # (nb, N_FLOATS) float64, see F_* columns
    frame_body: np.ndarray  # (nf,) int64
    frame_placement: np.ndarray  # (nf, 4, 4) float64
    gravity: np.ndarray  # (3,)
    nq: int
    nv: int


class Model:
    """An immutable kinematic tree; build it with a loader or :class:`ModelBuilder`.

    Bodies are in topological order (a parent before its children); body i hangs
    from its joint i. q stacks the joints' coordinates in body order, v (= u)
    their velocities: for a floating base q = (I_r_IB, ξ_IB(w, x, y, z), q_j) and
    u = (I_v_B, B_ω_IB, q̇_j).

    ``visuals`` (optional, for viewers) is a tuple of (body index, body_T_visual,
    geometry dict) as the URDF loader produces them; -1 is the world.
    """

    def __init__(self, name: str, bodies: Sequence[Body], frames: Sequence[Frame],
                 gravity: ArrayLike = (0.0, 0.0, -9.81),
                 visuals: Sequence[Any] | None = None) -> None:
        self.name = str(name)
        self.visuals: tuple = tuple(visuals or ())
        self.bodies: tuple[Body, ...] = tuple(bodies)
        self.frames: tuple[Frame, ...] = tuple(frames)
        g = np.array(gravity, dtype=float).reshape(3)
        g.flags.writeable = False
        self.gravity = g
        iq = iv = 0
        idx_q, idx_v = [], []
        for b in self.bodies:
            idx_q.append(iq)
            idx_v.append(iv)
            iq += b.joint.nq
            iv += b.joint.nv
        self.idx_q: tuple[int, ...] = tuple(idx_q)
        self.idx_v: tuple[int, ...] = tuple(idx_v)
        self.nq = iq
        self.nv = iv
        self._body_index = {b.name: i for i, b in enumerate(self.bodies)}
        self._frame_index: dict[str, int] = {}
        for i, f in enumerate(self.frames):
            self._frame_index.setdefault(f.name, i)
        self._joint_index = {b.joint.name: i for i, b in enumerate(self.bodies)}

    # -- names and indices -------------------------------------------------
    @property
    def nbodies(self) -> int:
        return len(self.bodies)

    @property
    def floating_base(self) -> bool:
        return bool(self.bodies) and self.bodies[0].joint.type == JointType.FREE

    @cached_property
    def body_names(self) -> tuple[str, ...]:
        return tuple(b.name for b in self.bodies)

    @cached_property
    def joint_names(self) -> tuple[str, ...]:
        """Joints with coordinates, in the order of q_j (the free joint excluded)."""
        return tuple(b.joint.name for b in self.bodies
                     if b.joint.nv > 0 and b.joint.type != JointType.FREE)

    @cached_property
    def frame_names(self) -> tuple[str, ...]:
        return tuple(self._frame_index)

    def body_index(self, name: str | int) -> int:
        if isinstance(name, int | np.integer):
            if not -1 <= name < self.nbodies:
                raise UnknownNameError(f"body index {name} out of range [-1, {self.nbodies})")
            return int(name)
        try:
            return self._body_index[name]
        except KeyError:
            raise UnknownNameError(_unknown("body", name, self.body_names)) from None

    def frame_index(self, name: str | int) -> int:
        if isinstance(name, int | np.integer):
            if not 0 <= name < len(self.frames):
                raise UnknownNameError(f"frame index {name} out of range [0, {len(self.frames)})")
            return int(name)
        try:
            return self._frame_index[name]
        except KeyError:
            raise UnknownNameError(_unknown("frame", name, self.frame_names)) from None

    def frame(self, name: str | int) -> Frame:
        return self.frames[self.frame_index(name)]

    def joint(self, name: str) -> Joint:
        return self.bodies[self._joint(name)].joint

    def _joint(self, name: str) -> int:
        try:
            return self._joint_index[name]
        except KeyError:
            names = tuple(b.joint.name for b in self.bodies)
            raise UnknownNameError(_unknown("joint", name, names)) from None

    def q_slice(self, joint: str) -> slice:
        """Slice of q holding ``joint``'s coordinates."""
        i = self._joint(joint)
        return slice(self.idx_q[i], self.idx_q[i] + self.bodies[i].joint.nq)

    def v_slice(self, joint: str) -> slice:
        """Slice of v (and of τ) holding ``joint``'s velocities."""
        i = self._joint(joint)
        return slice(self.idx_v[i], self.idx_v[i] + self.bodies[i].joint.nv)

    # -- limits and per-dof data -------------------------------------------
    def _stack(self, attr: str) -> np.ndarray:
        parts = [getattr(b.joint, attr) for b in self.bodies]
        out = np.concatenate(parts) if parts else np.zeros(0)
        out.flags.writeable = False
        return out

    @cached_property
    def lower(self) -> FloatArray:
        """Lower position limits (nq,); -inf where unbounded."""
        return self._stack("lower")

    @cached_property
    def upper(self) -> FloatArray:
        return self._stack("upper")

    @cached_property
    def velocity_limit(self) -> FloatArray:
        return self._stack("velocity")

    @cached_property
    def effort_limit(self) -> FloatArray:
        return self._stack("effort")

    @cached_property
    def armature(self) -> FloatArray:
        return self._stack("armature")

    @cached_property
    def damping(self) -> FloatArray:
        return self._stack("damping")

    @cached_property
    def total_mass(self) -> float:
        return float(sum(b.inertia.mass for b in self.bodies))

    # -- configurations ------------------------------------------------------
    def neutral(self) -> FloatArray:
        """The zero configuration (identity quaternion for a floating base), clipped to limits."""
        from robodyn.model.configuration import neutral

        return neutral(self)

    def random_configuration(self, rng: Seed | None = None,
                             size: Shape | None = None) -> FloatArray:
        """Uniform within finite limits; [-π, π] for unbounded revolute joints."""
        from robodyn.model.configuration import random_configuration

        return random_configuration(self, rng, size)

    # -- compiled form ---------------------------------------------------------
    @cached_property
    def core(self) -> CoreModel:
        nb = self.nbodies
        ints = np.zeros((nb, 4), dtype=np.int64)
        fl = np.zeros((nb, N_FLOATS))
        for i, b in enumerate(self.bodies):
            j = b.joint
            ints[i] = (int(j.type), b.parent, self.idx_q[i], self.idx_v[i])
            fl[i, F_ROT] = j.placement[:3, :3].reshape(9)
            fl[i, F_POS] = j.placement[:3, 3]
            fl[i, F_AXIS] = j.axis
            fl[i, F_MASS] = b.inertia.mass
            fl[i, F_COM] = b.inertia.com
            fl[i, F_INERTIA] = b.inertia.inertia.reshape(9)
            if j.nv == 1:
                fl[i, F_ARMATURE] = j.armature[0]
                fl[i, F_DAMPING] = j.damping[0]
        fb = np.array([f.body for f in self.frames], dtype=np.int64)
        fp = np.array([f.placement for f in self.frames], dtype=float).reshape(-1, 4, 4)
        for a in (ints, fl, fb, fp):
            a.flags.writeable = False
        return CoreModel(ints, fl, fb, fp, self.gravity, self.nq, self.nv)

    # -- display ---------------------------------------------------------------
    def summary(self) -> str:
        """A readable table of the tree, joints, frames and masses."""
        lines = [f"Model {self.name!r}: {self.nbodies} bodies, nq={self.nq}, nv={self.nv}, "
                 f"{'floating' if self.floating_base else 'fixed'} base, "
                 f"total mass {self.total_mass:.4g} kg"]
        lines.append(f"  {'body':<24} {'parent':<20} {'joint':<22} {'type':<10} "
                     f"{'q':>5} {'mass':>9}")
        for i, b in enumerate(self.bodies):
            parent = "world" if b.parent < 0 else self.bodies[b.parent].name
            j = b.joint
            qs = f"{self.idx_q[i]}" if j.nq == 1 else (f"{self.idx_q[i]}:{self.idx_q[i] + j.nq}"
                                                       if j.nq else "-")
            lines.append(f"  {b.name:<24} {parent:<20} {j.name:<22} {j.type.name.lower():<10} "
                         f"{qs:>5} {b.inertia.mass:>9.4g}")
        ops = [f.name for f in self.frames if f.kind != "joint" and
               (f.kind == "op" or f.name not in self._body_index)]
        if ops:
            import textwrap

            lines.append(textwrap.fill("other frames: " + ", ".join(ops), width=100,
                                       initial_indent="  ", subsequent_indent="    ",
                                       break_on_hyphens=False))
        return "\n".join(lines)

    def __repr__(self) -> str:
        return (f"<Model {self.name!r}: nq={self.nq}, nv={self.nv}, bodies={self.nbodies}, "
                f"frames={len(self.frames)}>")


def _unknown(kind: str, name, names) -> str:
    import difflib

    close = difflib.get_close_matches(str(name), [str(n) for n in names], n=3)
    hint = f"; did you mean {', '.join(map(repr, close))}?" if close else ""
    some = ", ".join(map(repr, list(names)[:12])) + (", ..." if len(names) > 12 else "")
    return f"unknown {kind} {name!r}{hint} (the model has: {some})"


def _check_kind(kind: str) -> str:
    if kind not in ("body", "joint", "op"):
        raise InputError(f"frame kind must be 'body', 'joint' or 'op', got {kind!r}")
    return kind
