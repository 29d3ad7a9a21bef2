"""MJCF loader: MuJoCo compiles the file, robodyn converts the compiled ``mjModel``.

Going through MuJoCo's own compiler (``mujoco.MjModel.from_xml_path``) gets
includes, defaults, ``<frame>`` elements and inertia-from-geoms right. The
conversion:

- each MuJoCo body becomes a body; a body without joints is welded to its
  parent (a fixed joint, merged when ``merge_fixed``);
- hinge and slide joints map to revolute and prismatic joints, the free joint
  of a top-level body to the floating base (MuJoCo's qpos (r, w, x, y, z) and
  qvel (world linear, body angular) are robodyn's layout); ball joints are
  rejected (robodyn has no spherical joint type);
- a hinge whose anchor ``pos`` p is not the body origin rotates the body about
  the axis through p: B = P · Trans(p) Rot(a, q) Trans(−p). robodyn puts the
  joint frame at the anchor — a massless intermediate body named after the
  joint — and hangs the MuJoCo body from it by a fixed Trans(−p), so the frame
  named after the MuJoCo body is exactly MuJoCo's ``xpos``/``xmat``. Bodies with
  several joints become the same kind of chain, joint by joint, in MuJoCo's
  order;
- ``jnt_range`` (where ``jnt_limited``), ``jnt_actfrcrange`` (where
  ``jnt_actfrclimited``, as effort limit), ``dof_armature`` and ``dof_damping``
  are kept in the joints; sites become operational frames (a site whose name
  is taken by a body or joint gets the suffix ``_site``).

Joints with a non-zero reference position (``ref``, MuJoCo's ``qpos0``) are
rejected: robodyn's q = 0 is the model's pose.
"""

from __future__ import annotations

import math
import os
from typing import Any

import numpy as np

from robodyn import spatial
from robodyn.errors import InputError, ModelError, ModelFileError
from robodyn.model.builder import ModelBuilder
from robodyn.model.inertia import Inertia
from robodyn.model.joint import Joint, JointType
from robodyn.model.model import Model
from robodyn.model.urdf import parse_xml, read_model_text

__all__ = ["from_mjmodel", "load_mjcf", "quat_to_rotmat"]

_FREE, _BALL, _SLIDE, _HINGE = 0, 1, 2, 3


def quat_to_rotmat(q) -> np.ndarray:
    """Rotation matrix of a unit quaternion (w, x, y, z) (normalized first).

    >>> np.round(quat_to_rotmat((np.cos(np.pi / 4), 0, 0, np.sin(np.pi / 4))), 12).tolist()
    [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    """
    return spatial.quat_to_rotmat(spatial.quat_normalize(q))


def _T(pos=None, quat=None) -> np.ndarray:
    T = np.eye(4)
    if quat is not None:
        T[:3, :3] = quat_to_rotmat(quat)
    if pos is not None:
        T[:3, 3] = pos
    return T


def _import_mujoco():
    try:
        import mujoco
    except ImportError:
        raise ModelFileError("loading MJCF needs MuJoCo: pip install robodyn[mjcf]") from None
    return mujoco


def load_mjcf(source: str | bytes | os.PathLike[str], floating_base: bool = False,
              merge_fixed: bool = True, *,
              name: str | None = None, strict: bool = False) -> Model:
    """Load an MJCF file (or XML string) through MuJoCo's compiler as a :class:`Model`.

    ``floating_base``: a single top-level body without a joint gets a free joint
    (one with a ``<freejoint/>`` already has it). ``merge_fixed``: welded bodies
    are merged into their parent and kept as frames. ``strict`` is accepted for symmetry
    with :func:`~robodyn.model.urdf.load_urdf`: MuJoCo's compiler itself refuses inertias
    that violate the triangle inequality (unless the file asks for ``balanceinertia``), so
    MJCF loading is always strict about them.

    >>> m = load_mjcf('''<mujoco><compiler angle="radian"/>
    ...   <worldbody><body name="link" pos="0 0 1"><joint name="hinge" axis="0 1 0" range="-1 1"/>
    ...   <geom type="sphere" size="0.1" pos="0.5 0 0" mass="2"/></body></worldbody></mujoco>''')
    >>> m.joint_names, m.total_mass, m.lower.tolist()
    (('hinge',), 2.0, [-1.0])
    """
    mujoco = _import_mujoco()
    data, path = read_model_text(source, "MJCF")
    root = parse_xml(data, "MJCF")  # rejects DTDs / entities before MuJoCo sees the text
    if root.tag != "mujoco":
        raise ModelFileError(f"MJCF: the root element must be <mujoco>, got <{root.tag}>")
    try:
        if path is not None:
            m = mujoco.MjModel.from_xml_path(str(path))
        else:
            m = mujoco.MjModel.from_xml_string(data.decode("utf-8"))
    except (ValueError, UnicodeDecodeError) as exc:
        raise ModelFileError(f"MJCF: MuJoCo could not compile the model: {exc}") from None
    return from_mjmodel(m, floating_base, merge_fixed,
                        name=name or root.get("model") or (path.stem if path else "mjcf"))


def from_mjmodel(m: Any, floating_base: bool = False, merge_fixed: bool = True, *,
                 name: str = "mjcf") -> Model:
    """Convert a compiled ``mujoco.MjModel`` into a :class:`Model` (see the module notes)."""
    mujoco = _import_mujoco()
    if not isinstance(m, mujoco.MjModel):
        raise InputError(f"m must be a mujoco.MjModel, got {type(m).__name__}")

    def objname(kind, i, fallback):
        n = mujoco.mj_id2name(m, kind, i)
        return n if n else fallback

    bnames = [objname(mujoco.mjtObj.mjOBJ_BODY, i, f"body{i}") for i in range(m.nbody)]
    jnames = [objname(mujoco.mjtObj.mjOBJ_JOINT, j, f"{bnames[m.jnt_bodyid[j]]}_joint{j}")
              for j in range(m.njnt)]
    used = set(bnames) | set(jnames)

    def fresh(base: str) -> str:
        n, k = base, 1
        while n in used:
            n, k = f"{base}_{k}", k + 1
        used.add(n)
        return n

    b = ModelBuilder(name, gravity=np.array(m.opt.gravity, dtype=float))
    for i in range(1, m.nbody):
        bn = bnames[i]
        pid = int(m.body_parentid[i])
        parent = None if pid == 0 else bnames[pid]
        R = quat_to_rotmat(m.body_iquat[i])
        try:
            inertia = Inertia(float(m.body_mass[i]), m.body_ipos[i].copy(),
                              R @ np.diag(m.body_inertia[i]) @ R.T)
        except ModelError as exc:
            raise ModelFileError(f"MJCF body {bn!r}: {exc}") from None
        P = _T(m.body_pos[i], m.body_quat[i])
        adr, num = int(m.body_jntadr[i]), int(m.body_jntnum[i])
        if num == 0:
            b.add_body(bn, parent, Joint(fresh(f"{bn}_weld"), JointType.FIXED, P),
                       inertia=inertia)
            continue
        prev, T_pre, done = parent, P, False
        for k, j in enumerate(range(adr, adr + num)):
            jt, jn = int(m.jnt_type[j]), jnames[j]
            where = f"MJCF joint {jn!r} (body {bn!r})"
            if jt == _BALL:
                raise ModelFileError(f"{where}: ball joints are not supported (robodyn has no "
                                     f"spherical joint type; use three hinges)")
            if jt == _FREE:
                if pid != 0 or num != 1:
                    raise ModelFileError(f"{where}: a free joint must be the only joint of a "
                                         f"top-level body")
                b.add_body(bn, None, Joint(jn, JointType.FREE, np.eye(4)), inertia=inertia)
                done = True
                break
            qa, da = int(m.jnt_qposadr[j]), int(m.jnt_dofadr[j])
            if m.qpos0[qa] != 0.0:
                raise ModelFileError(f"{where}: a non-zero joint reference (ref={m.qpos0[qa]}) "
                                     f"is not supported")
            p = np.array(m.jnt_pos[j], dtype=float) if jt == _HINGE else np.zeros(3)
            lo, hi = (m.jnt_range[j] if m.jnt_limited[j] else (-math.inf, math.inf))
            eff = (float(np.abs(m.jnt_actfrcrange[j]).max()) if m.jnt_actfrclimited[j]
                   else math.inf)
            try:
                joint = Joint(jn, JointType.REVOLUTE if jt == _HINGE else JointType.PRISMATIC,
                              T_pre @ _T(p), m.jnt_axis[j].copy(), float(lo), float(hi), None,
                              eff, float(m.dof_armature[da]), float(m.dof_damping[da]))
            except ModelError as exc:
                raise ModelFileError(f"{where}: {exc}") from None
            if k == num - 1 and not p.any():
                b.add_body(bn, prev, joint, inertia=inertia)
                done = True
            else:
                inter = jn if jn not in bnames else fresh(f"{bn}_{jn}")
                b.add_body(inter, prev, joint)
                prev, T_pre = inter, _T(-p)
        if not done:
            b.add_body(bn, prev, Joint(fresh(f"{bn}_anchor"), JointType.FIXED, T_pre),
                       inertia=inertia)

    for s in range(m.nsite):
        sn = objname(mujoco.mjtObj.mjOBJ_SITE, s, f"site{s}")
        if sn in used:
            sn = fresh(f"{sn}_site")
        used.add(sn)
        bid = int(m.site_bodyid[s])
        b.add_frame(sn, None if bid == 0 else bnames[bid],
                    placement=_T(m.site_pos[s], m.site_quat[s]))
    try:
        return b.build(floating_base=floating_base, merge_fixed=merge_fixed)
    except ModelError as exc:
        raise ModelFileError(f"MJCF: {exc}") from None
