"""A kinematic tree with every joint type, and its packing into the named layout.

:class:`JointTree` is the description the joint-agnostic kernels are built from: bodies in
topological order, each hanging from its parent by a :class:`JointSpec`. A robodyn
:class:`~robodyn.model.Model` converts with :func:`from_model`; trees with the joint types
``Model`` does not carry yet (spherical, planar, translation, universal, helical) are built
in code. :meth:`JointTree.pack` gives the ``(mi, mf)`` arrays of :mod:`.layout`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robodyn.errors import ModelError, UnknownNameError
from robodyn.model.joints import layout as L

__all__ = ["JointSpec", "JointTree", "TreeBody", "from_model", "parse_kind"]

def parse_kind(kind) -> int:
    """The ``K_*`` kind of a name or integer; unknown ones raise :class:`ModelError`."""
    if isinstance(kind, str):
        k = L.KIND_ALIASES.get(kind.lower())
        if k is None:
            raise ModelError(f"unknown joint kind {kind!r}; choose one of: "
                             + ", ".join(sorted(L.KIND_ALIASES)))
        return k
    k = int(kind)
    if not 0 <= k < L.N_KINDS:
        raise ModelError(f"unknown joint kind {kind!r}; the kinds are 0..{L.N_KINDS - 1} "
                         f"({', '.join(L.KIND_NAMES)})")
    return k


def _unit(a, what: str) -> np.ndarray:
    a = np.asarray(a, dtype=float).reshape(-1)
    n = float(np.linalg.norm(a)) if a.shape == (3,) and np.isfinite(a).all() else 0.0
    if n < 1e-12:
        raise ModelError(f"{what} must be a non-zero 3-vector, got {a!r}")
    return a / n


@dataclass(frozen=True, eq=False)
class JointSpec:
    """A joint: kind, placement parent_T_joint (4×4, at q = 0) and its parameters.

    ``axis`` (revolute, prismatic, helical, first universal axis), ``axis2`` (second
    universal axis), ``pitch`` (helical, m/rad: translation = pitch θ along the axis);
    ``lower``/``upper`` per coordinate (nq), ``armature``/``damping`` per dof (nv).
    """

    kind: int | str
    placement: np.ndarray = field(default_factory=lambda: np.eye(4))
    axis: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    axis2: np.ndarray = field(default_factory=lambda: np.array([0.0, 1.0, 0.0]))
    pitch: float = 0.0
    lower: np.ndarray | None = None
    upper: np.ndarray | None = None
    armature: np.ndarray | None = None
    damping: np.ndarray | None = None

    def __post_init__(self):
        k = parse_kind(self.kind)
        object.__setattr__(self, "kind", k)
        T = np.array(self.placement, dtype=float)
        if T.shape != (4, 4) or not np.isfinite(T).all():
            raise ModelError("joint placement must be a finite 4x4 transform")
        object.__setattr__(self, "placement", T)
        object.__setattr__(self, "axis", _unit(self.axis, "joint axis"))
        object.__setattr__(self, "axis2", _unit(self.axis2, "second joint axis"))
        if k == L.K_UNIVERSAL and np.linalg.norm(np.cross(self.axis, self.axis2)) < 1e-9:
            raise ModelError("universal joint axes must not be parallel")
        object.__setattr__(self, "pitch", float(self.pitch))
        nq, nv = L.KIND_NQ[k], L.KIND_NV[k]
        for name, n, default in (("lower", nq, -np.inf), ("upper", nq, np.inf),
                                 ("armature", nv, 0.0), ("damping", nv, 0.0)):
            x = getattr(self, name)
            v = np.full(n, default) if x is None else np.array(x, dtype=float).reshape(-1)
            if v.size == 1 and n > 1:
                v = np.full(n, v[0])
            if v.shape != (n,):
                raise ModelError(f"joint {name} must have {n} entries, got {v.shape}")
            object.__setattr__(self, name, v)

    @property
    def nq(self) -> int:
        return L.KIND_NQ[self.kind]

    @property
    def nv(self) -> int:
        return L.KIND_NV[self.kind]


@dataclass(frozen=True, eq=False)
class TreeBody:
    """Body ``name`` on ``parent`` (-1: world) by ``joint``; mass, com B_r_BS, Θ_S (3×3)."""

    name: str
    parent: int
    joint: JointSpec
    mass: float = 0.0
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))


class JointTree:
    """Bodies (topological order), frames (name, body, body_T_frame) and gravity."""

    def __init__(self, bodies, frames=(), gravity=(0.0, 0.0, -9.81), name: str = "tree"):
        self.name = name
        self.bodies: tuple[TreeBody, ...] = tuple(bodies)
        self.gravity = np.array(gravity, dtype=float).reshape(3)
        iq = iv = 0
        self.idx_q: list[int] = []
        self.idx_v: list[int] = []
        for i, b in enumerate(self.bodies):
            if not -1 <= b.parent < i:
                raise ModelError(f"body {b.name!r}: parent {b.parent} must come before it")
            self.idx_q.append(iq)
            self.idx_v.append(iv)
            iq += b.joint.nq
            iv += b.joint.nv
        self.nq, self.nv = iq, iv
        self.frames = tuple((str(n), int(b), np.array(T, dtype=float)) for n, b, T in frames)
        self._frame_index = {}
        for i, (n, _, _) in enumerate(self.frames):
            self._frame_index.setdefault(n, i)

    @property
    def nb(self) -> int:
        return len(self.bodies)

    @property
    def kinds(self) -> np.ndarray:
        return np.array([b.joint.kind for b in self.bodies], dtype=np.int64)

    @property
    def lower(self) -> np.ndarray:
        return np.concatenate([b.joint.lower for b in self.bodies] or [np.zeros(0)])

    @property
    def upper(self) -> np.ndarray:
        return np.concatenate([b.joint.upper for b in self.bodies] or [np.zeros(0)])

    def pack(self) -> tuple[np.ndarray, np.ndarray]:
        """(mi, mf): the world row 0, then one record per body (see :mod:`.layout`)."""
        nb = self.nb
        mi = np.zeros((nb + 1, L.NI), dtype=np.int64)
        mf = np.zeros((nb + 1, L.NF))
        mi[0, L.I_PARENT] = mi[0, L.I_MIMIC] = -1
        mf[0, L.F_GRAVITY:L.F_GRAVITY + 3] = self.gravity
        for i0, b in enumerate(self.bodies):
            i = i0 + 1
            j = b.joint
            mi[i, [L.I_KIND, L.I_PARENT, L.I_IQ, L.I_IV, L.I_NQ, L.I_NV, L.I_MIMIC]] = (
                j.kind, b.parent + 1, self.idx_q[i0], self.idx_v[i0], j.nq, j.nv, -1)
            mf[i, L.F_E:L.F_E + 9] = j.placement[:3, :3].reshape(9)
            mf[i, L.F_T:L.F_T + 3] = j.placement[:3, 3]
            mf[i, L.F_AX1:L.F_AX1 + 3] = j.axis
            mf[i, L.F_AX2:L.F_AX2 + 3] = j.axis2
            mf[i, L.F_PITCH] = j.pitch
            m, c = float(b.mass), np.asarray(b.com, dtype=float)
            ThO = np.asarray(b.inertia, dtype=float) + m * (c @ c * np.eye(3) - np.outer(c, c))
            mf[i, L.F_MASS] = m
            mf[i, L.F_H:L.F_H + 3] = m * c
            mf[i, L.F_THO:L.F_THO + 6] = (ThO[0, 0], ThO[1, 1], ThO[2, 2], ThO[0, 1],
                                          ThO[0, 2], ThO[1, 2])
            mf[i, L.F_ARM:L.F_ARM + j.nv] = j.armature
            mf[i, L.F_DAMP:L.F_DAMP + j.nv] = j.damping
            mf[i, L.F_MIMIC_A] = 1.0
            E, a = j.placement[:3, :3], j.axis
            K = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
            mf[i, L.F_K1:L.F_K1 + 9] = (E @ K).reshape(9)
            mf[i, L.F_K2:L.F_K2 + 9] = (E @ K @ K).reshape(9)
            mf[i, L.F_EA:L.F_EA + 3] = E @ a
        return mi, mf

    def frame_index(self, name: str | int) -> int:
        if isinstance(name, int | np.integer):
            return int(name)
        try:
            return self._frame_index[name]
        except KeyError:
            raise UnknownNameError(f"unknown frame {name!r}") from None

    def frame_spec(self, name: str | int) -> np.ndarray:
        """The frame kernels' spec: (row, C_BF (9), B_r_BF (3), n, the n rows root → body).

        ``row`` = body + 1 (0: a frame on the world); the chain lists the body's ancestors.
        Fixed joints between the frame and its last moving ancestor are folded into the
        frame's placement (their transform is constant), so the kernels skip them.
        """
        _, b, T = self.frames[self.frame_index(name)]
        T = np.array(T, dtype=float)
        while b >= 0 and self.bodies[b].joint.kind == L.K_FIXED:
            T = self.bodies[b].joint.placement @ T
            b = self.bodies[b].parent
        chain = []
        j = b
        while j >= 0:
            chain.append(j + 1)
            j = self.bodies[j].parent
        chain.reverse()
        return np.array([b + 1, *T[:3, :3].reshape(9), *T[:3, 3], len(chain), *chain],
                        dtype=float)


def from_model(model) -> JointTree:
    """The :class:`JointTree` of a robodyn Model (fixed, revolute, prismatic, free joints)."""
    bodies = []
    for b in model.bodies:
        j = b.joint
        axis = j.axis if np.linalg.norm(j.axis) > 0 else (0.0, 0.0, 1.0)
        spec = JointSpec(int(j.type), j.placement, axis, lower=j.lower, upper=j.upper,
                         armature=j.armature, damping=j.damping)
        bodies.append(TreeBody(b.name, b.parent, spec, b.inertia.mass, b.inertia.com,
                               b.inertia.inertia))
    frames = [(f.name, f.body, f.placement) for f in model.frames]
    return JointTree(bodies, frames, model.gravity, model.name)
