"""Build a Model in code: add bodies and frames, then ``build()``.

>>> import numpy as np
>>> from robodyn.model import ModelBuilder, Inertia
>>> b = ModelBuilder("2r")
>>> b.add_body("link1", parent=None, joint="revolute", axis="z",
...            inertia=Inertia.from_diag(1.0, (0.5, 0, 0), (0, 0.01, 0.01)))
>>> b.add_body("link2", parent="link1", joint="revolute", axis="z", xyz=(1.0, 0, 0),
...            inertia=Inertia.from_diag(1.0, (0.5, 0, 0), (0, 0.01, 0.01)))
>>> b.add_frame("ee", body="link2", xyz=(1.0, 0, 0))
>>> m = b.build()
>>> m.nq, m.joint_names
(2, ('link1_joint', 'link2_joint'))
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

import numpy as np

from robodyn._typing import ArrayLike, FloatArray
from robodyn.errors import InputError, ModelError
from robodyn.model.inertia import Inertia
from robodyn.model.joint import Joint, JointType
from robodyn.model.model import Body, Frame, Model, _check_kind

__all__ = ["ModelBuilder", "make_transform"]

_AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0),
         "-x": (-1.0, 0.0, 0.0), "-y": (0.0, -1.0, 0.0), "-z": (0.0, 0.0, -1.0)}


def make_transform(placement: ArrayLike | None = None, xyz: ArrayLike | None = None,
                   rotation: ArrayLike | None = None) -> FloatArray:
    """A 4×4 transform from a full ``placement`` or from ``xyz`` and a 3×3 ``rotation``."""
    if placement is not None:
        if xyz is not None or rotation is not None:
            raise InputError("give either placement or xyz/rotation, not both")
        T = np.array(placement, dtype=float)
        if T.shape != (4, 4):
            raise InputError(f"placement must be 4x4, got shape {T.shape}")
        return T
    T = np.eye(4)
    if rotation is not None:
        R = np.array(rotation, dtype=float)
        if R.shape != (3, 3):
            raise InputError(f"rotation must be 3x3, got shape {R.shape}")
        T[:3, :3] = R
    if xyz is not None:
        p = np.array(xyz, dtype=float).reshape(-1)
        if p.shape != (3,):
            raise InputError(f"xyz must have 3 entries, got {p.shape}")
        T[:3, 3] = p
    return T


@dataclass
class _Spec:
    name: str
    parent: str | None
    joint: Joint
    inertia: Inertia


class ModelBuilder:
    """Collects bodies and frames; :meth:`build` checks the tree and returns a :class:`Model`."""

    def __init__(self, name: str = "robot", gravity: ArrayLike = (0.0, 0.0, -9.81)) -> None:
        self.name = name
        self.gravity = gravity
        self._bodies: dict[str, _Spec] = {}
        self._frames: list[tuple[str, str | None, np.ndarray]] = []

    def add_body(self, name: str, parent: str | None = None, joint: Joint | str = "fixed", *,
                 joint_name: str | None = None, axis: str | ArrayLike = "z",
                 placement: ArrayLike | None = None,
                 xyz: ArrayLike | None = None,
                 rotation: ArrayLike | None = None, inertia: Inertia | None = None,
                 lower: ArrayLike | None = None, upper: ArrayLike | None = None,
                 velocity: ArrayLike | None = None, effort: ArrayLike | None = None,
                 armature: ArrayLike | None = None, damping: ArrayLike | None = None) -> None:
        """Add body ``name`` hanging from ``parent`` (None: the world).

        ``joint`` is a :class:`Joint` or a type name ("revolute", "continuous",
        "prismatic", "fixed", "free"); the other keywords then describe it:
        placement parent_T_joint (or ``xyz`` + ``rotation``), ``axis`` ("x", "-y",
        or a 3-vector) and limits.
        """
        if not isinstance(name, str) or not name:
            raise ModelError(f"body name must be a non-empty string, got {name!r}")
        if name in self._bodies or name == "world":
            raise ModelError(f"duplicate body name {name!r}")
        if not isinstance(joint, Joint):
            jt = JointType.parse(joint)
            if str(joint).lower() == "continuous":
                lower = upper = None
            ax = _AXES.get(axis, axis) if isinstance(axis, str) else axis
            if isinstance(axis, str) and axis not in _AXES:
                raise InputError(f"axis must be one of {sorted(_AXES)} or a 3-vector, got {axis!r}")
            joint = Joint(joint_name or f"{name}_joint", jt,
                          make_transform(placement, xyz, rotation),
                          ax, lower, upper, velocity, effort, armature, damping)
        self._bodies[name] = _Spec(name, parent, joint, inertia or Inertia.zero())

    def add_frame(self, name: str, body: str | None, placement: ArrayLike | None = None,
                  xyz: ArrayLike | None = None,
                  rotation: ArrayLike | None = None) -> None:
        """Add an operational frame on ``body`` (None: the world)."""
        self._frames.append((name, body, make_transform(placement, xyz, rotation)))

    # -- build -------------------------------------------------------------------
    def build(self, floating_base: bool = False, merge_fixed: bool = True) -> Model:
        """Check the tree and return the Model.

        ``floating_base``: the single root body gets a free joint (replacing its
        fixed attachment to the world). ``merge_fixed``: bodies on fixed joints
        are merged into their parent (inertia lumped) and kept as frames.
        """
        specs = dict(self._bodies)
        counts = Counter(s.joint.name for s in specs.values())
        dup = {n for n, k in counts.items() if k > 1}
        if dup:
            raise ModelError(f"duplicate joint names: {sorted(dup)}")
        children: dict[str | None, list[str]] = {}
        for s in specs.values():
            if s.parent is not None and s.parent not in specs:
                raise ModelError(f"body {s.name!r} has unknown parent {s.parent!r}")
            children.setdefault(s.parent, []).append(s.name)
        roots = children.get(None, [])
        order = []
        stack = list(reversed(roots))
        seen = set()
        while stack:  # iterative DFS preorder: a parent before its children
            n = stack.pop()
            seen.add(n)
            order.append(n)
            stack.extend(reversed(children.get(n, [])))
        if len(order) != len(specs):
            cyc = sorted(set(specs) - seen)
            raise ModelError(f"the bodies {cyc} form a cycle or are not connected to a root")
        if floating_base:
            if len(roots) != 1:
                raise ModelError(f"a floating base needs exactly one root body, found {roots}")
            r = specs[roots[0]]
            if r.joint.type not in (JointType.FIXED, JointType.FREE):
                raise ModelError(f"root body {r.name!r} is attached by a "
                                 f"{r.joint.type.name.lower()} joint; cannot float it")
            if r.joint.type == JointType.FIXED:
                specs[r.name] = _Spec(r.name, None, Joint("root_joint", JointType.FREE,
                                                          r.joint.placement), r.inertia)

        # Merge fixed joints: each merged body maps to (surviving ancestor, ancestor_T_body).
        alias: dict[str, tuple[str | None, np.ndarray]] = {}
        kept: list[str] = []
        inertias: dict[str, Inertia] = {}
        placements: dict[str, np.ndarray] = {}
        parents: dict[str, str | None] = {}
        merged_frames: list[tuple[str, str | None, np.ndarray, str]] = []
        for n in order:
            s = specs[n]
            if s.parent is None:
                anc, T_anc_parent = None, np.eye(4)
            else:
                anc, T_anc_parent = alias[s.parent]
            if merge_fixed and s.joint.type == JointType.FIXED:
                T = T_anc_parent @ s.joint.placement
                alias[n] = (anc, T)
                if anc is not None:
                    C, r = T[:3, :3], T[:3, 3]
                    inertias[anc] = inertias[anc] + s.inertia.transformed(C, r)
                merged_frames.append((n, anc, T, "body"))
                merged_frames.append((s.joint.name, anc, T, "joint"))
            else:
                alias[n] = (n, np.eye(4))
                kept.append(n)
                inertias[n] = s.inertia
                placements[n] = T_anc_parent @ s.joint.placement
                parents[n] = anc
        index = {n: i for i, n in enumerate(kept)}
        bodies = []
        for n in kept:
            j = specs[n].joint
            if not np.array_equal(placements[n], j.placement):
                j = Joint(j.name, j.type, placements[n], j.axis, j.lower, j.upper, j.velocity,
                          j.effort, j.armature, j.damping)
            p = parents[n]
            bodies.append(Body(n, -1 if p is None else index[p], j, inertias[n]))
        frames = []
        for n in kept:
            frames.append(Frame(n, index[n], np.eye(4), "body"))
        for n, anc, T, kind in merged_frames:
            frames.append(Frame(n, -1 if anc is None else index[anc], T, kind))
        for n in kept:
            frames.append(Frame(specs[n].joint.name, index[n], np.eye(4), "joint"))
        names = {f.name for f in frames}
        for name, body, T in self._frames:
            if name in names:
                raise ModelError(f"frame name {name!r} is already used by a body or joint")
            if body is None:
                anc, T_anc = None, np.eye(4)
            elif body in alias:
                anc, T_anc = alias[body]
            else:
                raise ModelError(f"frame {name!r} is attached to unknown body {body!r}")
            names.add(name)
            frames.append(Frame(name, -1 if anc is None else index[anc], T_anc @ T,
                                _check_kind("op")))
        return Model(self.name, bodies, frames, self.gravity)
