"""Trees with every joint type built in code, and the same trees as Pinocchio models.

Pinocchio's free flyer and planar joints take the linear velocity in the child frame;
robodyn's take it in the parent (world) frame: v_pin = T(q) u, T = blockdiag(C_Jᵀ, 1), and
then a_pin = T u̇ + Ṫ u, τ = Tᵀ τ_pin, M = Tᵀ M_pin T, J = J_pin T.
"""

from __future__ import annotations

import numpy as np

from robodyn.model.joints import JointSpec, JointTree, TreeBody
from robodyn.model.joints import layout as L


def _rot(rng) -> np.ndarray:
    x = rng.normal(size=4)
    w, a, b, c = x / np.linalg.norm(x)
    return np.array([[1 - 2 * (b * b + c * c), 2 * (a * b - w * c), 2 * (a * c + w * b)],
                     [2 * (a * b + w * c), 1 - 2 * (a * a + c * c), 2 * (b * c - w * a)],
                     [2 * (a * c - w * b), 2 * (b * c + w * a), 1 - 2 * (a * a + b * b)]])


def _placement(rng) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = _rot(rng)
    T[:3, 3] = rng.uniform(-0.4, 0.4, 3)
    return T


def _unit(rng) -> np.ndarray:
    a = rng.normal(size=3)
    return a / np.linalg.norm(a)


def _inertia(rng):
    m = rng.uniform(0.5, 3.0)
    c = rng.uniform(-0.2, 0.2, 3)
    R = _rot(rng)
    I = R @ np.diag(rng.uniform(0.02, 0.2, 3)) @ R.T
    return m, c, I


ALL_KINDS = ("revolute", "prismatic", "spherical", "planar", "translation", "universal",
             "helical", "fixed", "revolute")


def random_tree(rng, floating: bool, kinds=ALL_KINDS, armature: bool = False,
                damping: bool = False, branch: bool = True) -> JointTree:
    """A tree (a chain that branches) with one body per kind, on a free base if asked."""
    bodies = []
    if floating:
        m, c, I = _inertia(rng)
        bodies.append(TreeBody("base", -1, JointSpec("free", _placement(rng)), m, c, I))
    for n, kind in enumerate(kinds):
        nb = len(bodies)
        parent = nb - 1
        if branch and nb >= 2:  # an ancestor of the last body: depth-first order, as
            path = [nb - 1]     # Pinocchio's CRBA needs (contiguous subtrees)
            while path[-1] >= 0:
                path.append(bodies[path[-1]].parent)
            if floating:
                path = path[:-1]
            parent = path[int(rng.integers(0, min(3, len(path))))]
        a1 = _unit(rng)
        a2 = np.cross(a1, _unit(rng))
        a2 /= np.linalg.norm(a2)
        k = L.KIND_NV[L.K_REVOLUTE if kind == "fixed" else
                      {"revolute": 1, "prismatic": 2, "free": 3, "spherical": 4, "planar": 5,
                       "translation": 6, "universal": 7, "helical": 8}[kind]]
        j = JointSpec(kind, _placement(rng), a1, a2, pitch=rng.uniform(-0.3, 0.3),
                      # (armature on planar and free joints: Pinocchio's acts on the local
                      # velocity)
                      armature=rng.uniform(0.01, 0.1, k)
                      if armature and kind not in ("fixed", "planar", "free") else None,
                      damping=rng.uniform(0.01, 0.1, k) if damping and kind != "fixed"
                      else None)
        m, c, I = _inertia(rng)
        bodies.append(TreeBody(f"b{n}_{kind}", parent, j, m, c, I))
    frames = [(f"f_{b.name}", i, _placement(rng)) for i, b in enumerate(bodies)]
    frames.append(("world_frame", -1, _placement(rng)))
    return JointTree(bodies, frames)


# -- Pinocchio twin ------------------------------------------------------------------------------
def pin_model(tree: JointTree):
    """The Pinocchio model of ``tree`` (fixed joints merged into their parent joint)."""
    import pinocchio as pin

    model = pin.Model()
    jid, T_jb = [], []  # per body: pinocchio joint, joint_T_body
    for i, b in enumerate(tree.bodies):
        j = b.joint
        pj = 0 if b.parent < 0 else jid[b.parent]
        T_pj = np.eye(4) if b.parent < 0 else T_jb[b.parent]
        T = T_pj @ j.placement
        k = j.kind
        if k == L.K_FIXED:
            jid.append(pj)
            T_jb.append(T)
        else:
            jm = {L.K_REVOLUTE: lambda j: pin.JointModelRevoluteUnaligned(j.axis),
                  L.K_PRISMATIC: lambda j: pin.JointModelPrismaticUnaligned(j.axis),
                  L.K_FREE: lambda j: pin.JointModelFreeFlyer(),
                  L.K_SPHERICAL: lambda j: pin.JointModelSpherical(),
                  L.K_PLANAR: lambda j: pin.JointModelPlanar(),
                  L.K_TRANSLATION: lambda j: pin.JointModelTranslation(),
                  L.K_UNIVERSAL: lambda j: pin.JointModelUniversal(j.axis, j.axis2),
                  L.K_HELICAL: lambda j: pin.JointModelHelicalUnaligned(j.axis, j.pitch)}[k](j)
            new = model.addJoint(pj, jm, pin.SE3(T[:3, :3], T[:3, 3]), f"j{i}")
            jid.append(new)
            T_jb.append(np.eye(4))
        Tb = T_jb[-1]
        inertia = pin.Inertia(b.mass, np.asarray(b.com, float), np.asarray(b.inertia, float))
        model.appendBodyToJoint(jid[-1], inertia, pin.SE3(Tb[:3, :3], Tb[:3, 3]))
    for name, bi, T in tree.frames:
        pj = 0 if bi < 0 else jid[bi]
        Tf = (np.eye(4) if bi < 0 else T_jb[bi]) @ T
        model.addFrame(pin.Frame(name, pj, 0, pin.SE3(Tf[:3, :3], Tf[:3, 3]),
                                 pin.FrameType.OP_FRAME))
    arm = np.concatenate([b.joint.armature for b in tree.bodies] or [np.zeros(0)])
    model.armature = arm
    model.gravity = pin.Motion(np.concatenate((tree.gravity, np.zeros(3))))
    return model


def to_pin(tree: JointTree, q, u=None, du=None):
    """(q_pin, v_pin, a_pin, T) of robodyn's (q, u, u̇)."""
    qp, T = [], np.eye(tree.nv)
    vp = None if u is None else np.array(u, dtype=float)
    ap = None if du is None else np.array(du, dtype=float)
    for i, b in enumerate(tree.bodies):
        k, iq, iv = b.joint.kind, tree.idx_q[i], tree.idx_v[i]
        x = q[iq:iq + b.joint.nq]
        if k == L.K_FREE:
            w, *v3 = x[3:7]
            qp.append(np.concatenate((x[:3], v3, [w])))
            n = np.linalg.norm(x[3:7])
            w, a, bb, c = x[3:7] / n
            R = np.array([[1 - 2 * (bb * bb + c * c), 2 * (a * bb - w * c), 2 * (a * c + w * bb)],
                          [2 * (a * bb + w * c), 1 - 2 * (a * a + c * c), 2 * (bb * c - w * a)],
                          [2 * (a * c - w * bb), 2 * (bb * c + w * a), 1 - 2 * (a * a + bb * bb)]])
            sl, om = slice(iv, iv + 3), (slice(iv + 3, iv + 6))
        elif k == L.K_SPHERICAL:
            qp.append(np.concatenate((x[1:4], x[:1])))
            continue
        elif k == L.K_PLANAR:
            qp.append(np.array([x[0], x[1], np.cos(x[2]), np.sin(x[2])]))
            c, s = np.cos(x[2]), np.sin(x[2])
            R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            sl, om = slice(iv, iv + 2), None
        else:
            qp.append(np.asarray(x, dtype=float))
            continue
        n = sl.stop - sl.start
        Rt = R.T[:n, :n]
        T[sl, sl] = Rt
        if u is not None:
            w = u[om] if om is not None else np.array([0.0, 0.0, u[iv + 2]])
            vl = np.zeros(3)
            vl[:n] = u[sl]
            vloc = R.T @ vl
            vp[sl] = vloc[:n]
            if du is not None:
                al = np.zeros(3)
                al[:n] = du[sl]
                aloc = R.T @ al - np.cross(w, vloc)
                ap[sl] = aloc[:n]
    return np.concatenate(qp) if qp else np.zeros(0), vp, ap, T
