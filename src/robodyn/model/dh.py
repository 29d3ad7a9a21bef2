"""Serial chains from Denavit–Hartenberg tables and from the course's "axis + offset" form.

Standard DH (Denavit–Hartenberg, as in Spong / Siciliano):
T_{i-1,i} = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i). Modified DH (Craig):
T_{i-1,i} = Rx(α_{i-1}) Tx(a_{i-1}) Rz(θ_i) Tz(d_i). In both, the joint
variable adds to θ_i (revolute) or d_i (prismatic); the table's θ and d are the
offsets at q = 0.

Models built here have bodies ``link1`` … ``linkn`` (joints ``joint1`` …
``jointn``), the DH frames ``frame0`` … ``framen`` and the end-effector frame
``ee`` = frame n · ``tool``. In standard DH the body ``link i`` sits on joint
axis i (z_{i-1}) and frame i is on the same body, Tx(a_i) Rx(α_i) further
out; in modified DH body ``link i`` *is* frame i.

>>> import numpy as np
>>> from robodyn.model.dh import from_dh
>>> m = from_dh([[0, 0, 1.0, 0], [0, 0, 1.0, 0]])       # planar 2R, link lengths 1
>>> m.nq, m.frame("ee").body, np.round(m.frame("ee").placement[:3, 3], 12).tolist()
(2, 1, [1.0, 0.0, 0.0])
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from robodyn._typing import ArrayLike
from robodyn.errors import InputError
from robodyn.model.builder import _AXES, ModelBuilder
from robodyn.model.inertia import Inertia
from robodyn.model.joint import Joint, JointType
from robodyn.model.model import Model
from robodyn.spatial import homogeneous, rotx, rotz

__all__ = ["from_axis_offsets", "from_dh"]


def _rz(t: float) -> np.ndarray:
    return homogeneous(rotz(t), np.zeros(3))


def _rx(t: float) -> np.ndarray:
    return homogeneous(rotx(t), np.zeros(3))


def _tr(x=0.0, y=0.0, z=0.0) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def _per_joint(x, n: int, what: str):
    if x is None:
        return [None] * n
    a = np.asarray(x, dtype=float).reshape(-1)
    if a.size == 1:
        a = np.full(n, a[0])
    if a.shape != (n,):
        raise InputError(f"{what} must have {n} entries, got {a.shape[0]}")
    return [float(v) for v in a]


def _types(joint_types, n: int) -> list[JointType]:
    if joint_types is None:
        return [JointType.REVOLUTE] * n
    if isinstance(joint_types, str):
        joint_types = list(joint_types)
    if len(joint_types) != n:
        raise InputError(f"joint_types must have {n} entries, got {len(joint_types)}")
    out = []
    for t in joint_types:
        key = str(t).upper()
        out.append({"R": JointType.REVOLUTE, "P": JointType.PRISMATIC}.get(key)
                   or JointType.parse(t))
        if out[-1] not in (JointType.REVOLUTE, JointType.PRISMATIC):
            raise InputError(f"joint_types entries must be 'R' or 'P', got {t!r}")
    return out


def _inertias(inertias, n: int) -> list[Inertia]:
    if inertias is None:
        return [Inertia.zero()] * n
    inertias = list(inertias)
    if len(inertias) != n:
        raise InputError(f"inertias must have {n} entries, got {len(inertias)}")
    out = []
    for x in inertias:
        if x is None:
            x = Inertia.zero()
        if not isinstance(x, Inertia):
            raise InputError(f"inertias entries must be Inertia or None, got {type(x).__name__}")
        out.append(x)
    return out


def _transform(T, what: str) -> np.ndarray:
    if T is None:
        return np.eye(4)
    T = np.array(T, dtype=float)
    if T.shape != (4, 4):
        raise InputError(f"{what} must be a 4x4 transform, got shape {T.shape}")
    return T


def from_dh(table: ArrayLike, convention: str = "standard",
            joint_types: str | Sequence[str] | None = None,
            *, base: ArrayLike | None = None, tool: ArrayLike | None = None,
            inertias: Sequence[Inertia | None] | None = None,
            lower: ArrayLike | None = None, upper: ArrayLike | None = None,
            velocity: ArrayLike | None = None, effort: ArrayLike | None = None,
            damping: ArrayLike | None = None, armature: ArrayLike | None = None,
            name: str = "dh_robot") -> Model:
    """A serial chain from an (n, 4) DH table with columns (θ, d, a, α) [rad, m, m, rad].

    ``convention="standard"``: row i holds (θ_i, d_i, a_i, α_i) of
    T_{i-1,i} = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i). ``"modified"`` (Craig): row i
    holds (θ_i, d_i, a_{i-1}, α_{i-1}) of T_{i-1,i} = Rx(α_{i-1}) Tx(a_{i-1})
    Rz(θ_i) Tz(d_i). ``joint_types``: a string like ``"RRP"`` (default all
    revolute). ``base`` = T_I0, ``tool`` = T_nE (4×4). ``inertias[i]`` is link
    i+1's inertia in DH frame i+1. Limits and damping/armature: one value per
    joint (or a scalar).

    >>> m = from_dh([[0.0, 0.0, 0.5, 0.0]], convention="modified")
    >>> np.round(m.frame("frame1").placement[:3, 3], 12).tolist()
    [0.0, 0.0, 0.0]
    """
    tab = np.asarray(table, dtype=float)
    if tab.ndim != 2 or tab.shape[1] != 4 or not np.isfinite(tab).all():
        raise InputError(f"table must be a finite (n, 4) array of (theta, d, a, alpha), "
                         f"got shape {tab.shape}")
    if convention not in ("standard", "modified"):
        raise InputError(f"convention must be 'standard' or 'modified', got {convention!r}")
    n = tab.shape[0]
    types = _types(joint_types, n)
    inert = _inertias(inertias, n)
    lims = [_per_joint(x, n, w) for x, w in ((lower, "lower"), (upper, "upper"),
                                             (velocity, "velocity"), (effort, "effort"),
                                             (damping, "damping"), (armature, "armature"))]
    b = ModelBuilder(name)
    b.add_frame("frame0", None, placement=_transform(base, "base"))
    pre = _transform(base, "base")  # constant transform from the previous body to this joint
    parent = None
    for i in range(n):
        th, d, a, al = tab[i]
        if convention == "standard":
            placement = pre @ _rz(th) @ _tr(z=d)
            tail = _tr(x=a) @ _rx(al)  # body i → DH frame i
        else:
            placement = pre @ _rx(al) @ _tr(x=a) @ _rz(th) @ _tr(z=d)
            tail = np.eye(4)
        lo, hi, vel, eff, dmp, arm = (lim[i] for lim in lims)
        body = f"link{i + 1}"
        joint = Joint(f"joint{i + 1}", types[i], placement, (0.0, 0.0, 1.0), lo, hi, vel, eff,
                      arm, dmp)
        I = inert[i].transformed(tail[:3, :3], tail[:3, 3])  # DH frame i → body i
        b.add_body(body, parent, joint, inertia=I)
        b.add_frame(f"frame{i + 1}", body, placement=tail)
        parent, pre = body, tail
    b.add_frame("ee", parent, placement=pre @ _transform(tool, "tool"))
    return b.build()


def from_axis_offsets(axes: Sequence, offsets: ArrayLike,
                      joint_types: str | Sequence[str] | None = None,
                      *, base: ArrayLike | None = None, tool: ArrayLike | None = None,
                      inertias: Sequence[Inertia | None] | None = None,
                      lower: ArrayLike | None = None, upper: ArrayLike | None = None,
                      velocity: ArrayLike | None = None, effort: ArrayLike | None = None,
                      damping: ArrayLike | None = None,
                      armature: ArrayLike | None = None, name: str = "serial_robot",
                      ee: str = "ee") -> Model:
    """The course's description of a serial chain: per joint an axis and an offset.

    Step k: translate by r_{k-1,k} (``offsets[k-1]``, in frame k-1), then
    rotate about (or slide along) ``axes[k-1]`` ("x", "-y", … or a 3-vector)
    expressed in frame k: T_{k-1,k}(q_k) = Trans(r_{k-1,k}) · Rot(n_k, q_k).
    Bodies ``link1`` … ``linkn`` are the frames k; ``base`` = T_I0,
    ``tool`` = T_nE gives the frame ``ee``. ``inertias[k-1]`` is in frame k.

    >>> m = from_axis_offsets(["z", "y"], [(0, 0, 0.1), (0, 0, 0.2)], tool=np.eye(4))
    >>> m.joint_names, m.joint("joint2").axis.tolist()
    (('joint1', 'joint2'), [0.0, 1.0, 0.0])
    """
    axes = list(axes)
    n = len(axes)
    r = np.asarray(offsets, dtype=float)
    if r.shape != (n, 3) or not np.isfinite(r).all():
        raise InputError(f"offsets must be a finite ({n}, 3) array, got shape {r.shape}")
    types = _types(joint_types, n)
    inert = _inertias(inertias, n)
    lims = [_per_joint(x, n, w) for x, w in ((lower, "lower"), (upper, "upper"),
                                             (velocity, "velocity"), (effort, "effort"),
                                             (damping, "damping"), (armature, "armature"))]
    b = ModelBuilder(name)
    parent = None
    for k in range(n):
        ax = axes[k]
        if isinstance(ax, str):
            if ax not in _AXES:
                raise InputError(f"axes entries must be one of {sorted(_AXES)} or 3-vectors, "
                                 f"got {ax!r}")
            ax = _AXES[ax]
        placement = _tr(*r[k])
        if k == 0:
            placement = _transform(base, "base") @ placement
        lo, hi, vel, eff, dmp, arm = (lim[k] for lim in lims)
        body = f"link{k + 1}"
        b.add_body(body, parent, Joint(f"joint{k + 1}", types[k], placement, ax, lo, hi, vel,
                                       eff, arm, dmp), inertia=inert[k])
        parent = body
    b.add_frame(ee, parent, placement=_transform(tool, "tool"))
    return b.build()
