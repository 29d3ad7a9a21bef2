"""Joint-agnostic kinematics kernels on the named layout (:mod:`robodyn.model.joints`).

Every joint quantity comes from the joint interface (``jcalc``: X_λi and S_i); these
loops never look at a joint's kind. World poses compose along the tree,

    C_Ii = C_Iλ C_λi,   I_r_Ii = I_r_Iλ + C_Iλ λ_r_λi,

and the world-aligned geometric Jacobian of a frame F has, for every dof k of every body j
on F's chain (S_k = (s_lin, s_ang) in j's coordinates),

    J_R[:, k] = C_Ij s_ang,   J_P[:, k] = C_Ij s_lin + J_R[:, k] × (I_r_IF − I_r_Ij).

A frame is a row fr of the model array d (``layout.model_array``): its body's row
``FS_ROW`` and placement ``FS_C``, ``FS_R``; the chain (the body's ancestors, root first)
is walked through the parents and listed in the ``W_NEXT`` column by the joint pass. Kernels
return a status (``OK``, ``BAD_KIND``).
"""

from __future__ import annotations

from numba import njit

from robodyn.model.joints._joint import IOPTS, OPTS, joint_transforms
from robodyn.model.joints.layout import (
    D_I,
    D_NR,
    FS_C,
    FS_R,
    FS_ROW,
    I_IV,
    I_NV,
    I_PARENT,
    OK,
    W_C,
    W_NEXT,
    W_P,
    W_PW,
    W_RW,
    W_S,
)


@njit(**IOPTS)
def world_pose(mi, ws, i):
    """C_Ii, I_r_Ii → ws[i, W_RW:], ws[i, W_PW:] from the parent's world pose and X_λi."""
    par = int(mi[i, D_I + I_PARENT])
    for r in range(3):
        a0, a1, a2 = ws[par, W_RW + 3 * r], ws[par, W_RW + 3 * r + 1], ws[par, W_RW + 3 * r + 2]
        for c in range(3):
            ws[i, W_RW + 3 * r + c] = (a0 * ws[i, W_C + c] + a1 * ws[i, W_C + 3 + c]
                                       + a2 * ws[i, W_C + 6 + c])
        ws[i, W_PW + r] = ws[par, W_PW + r] + a0 * ws[i, W_P] + a1 * ws[i, W_P + 1] \
            + a2 * ws[i, W_P + 2]


@njit(**OPTS)
def forward_kinematics(d, q):
    """World poses of every body → ws[:, W_RW], ws[:, W_PW] (row 0: the world)."""
    mi, ws = d, d
    st = joint_transforms(d, q, False, -1)
    if st != OK:
        return st
    for i in range(1, int(mi[0, D_NR])):
        world_pose(mi, ws, i)
    return OK


@njit(**IOPTS)
def chain_poses(mi, ws, fr, q, want_s):
    """X_λi, world poses (and S_i if ``want_s``) of the bodies on the chain of the frame at
    row fr of the model array ws, root first (listed in the ``W_NEXT`` column)."""
    st = joint_transforms(ws, q, want_s, int(ws[fr, FS_ROW]))
    if st != OK:
        return st
    for k in range(1, int(ws[0, W_NEXT]) + 1):
        world_pose(mi, ws, int(ws[k, W_NEXT]))
    return OK


@njit(**OPTS)
def frame_pose(d, fr, q, out):
    """world_T_frame (4 × 4) → out: T_IB T_BF along the frame's chain only, the running
    pose C_Ii, I_r_Ii kept in registers (no world pose is stored)."""
    ws = d
    st = joint_transforms(ws, q, False, int(ws[fr, FS_ROW]))
    if st != OK:
        return st
    m00, m01, m02, m10, m11, m12, m20, m21, m22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    r0 = r1 = r2 = 0.0
    for k in range(1, int(ws[0, W_NEXT]) + 1):  # C_Ii = C_Iλ C_λi, I_r_Ii = I_r_Iλ + C_Iλ λ_r_λi
        i = int(ws[k, W_NEXT])
        p0, p1, p2 = ws[i, W_P], ws[i, W_P + 1], ws[i, W_P + 2]
        r0 = r0 + m00 * p0 + m01 * p1 + m02 * p2
        r1 = r1 + m10 * p0 + m11 * p1 + m12 * p2
        r2 = r2 + m20 * p0 + m21 * p1 + m22 * p2
        x00, x01, x02 = ws[i, W_C], ws[i, W_C + 1], ws[i, W_C + 2]
        x10, x11, x12 = ws[i, W_C + 3], ws[i, W_C + 4], ws[i, W_C + 5]
        x20, x21, x22 = ws[i, W_C + 6], ws[i, W_C + 7], ws[i, W_C + 8]
        m00, m01, m02 = (m00 * x00 + m01 * x10 + m02 * x20, m00 * x01 + m01 * x11 + m02 * x21,
                         m00 * x02 + m01 * x12 + m02 * x22)
        m10, m11, m12 = (m10 * x00 + m11 * x10 + m12 * x20, m10 * x01 + m11 * x11 + m12 * x21,
                         m10 * x02 + m11 * x12 + m12 * x22)
        m20, m21, m22 = (m20 * x00 + m21 * x10 + m22 * x20, m20 * x01 + m21 * x11 + m22 * x21,
                         m20 * x02 + m21 * x12 + m22 * x22)
    for r in range(3):
        if r == 0:
            a0, a1, a2, t = m00, m01, m02, r0
        elif r == 1:
            a0, a1, a2, t = m10, m11, m12, r1
        else:
            a0, a1, a2, t = m20, m21, m22, r2
        for c in range(3):
            out[r, c] = (a0 * ws[fr, FS_C + c] + a1 * ws[fr, FS_C + 3 + c]
                         + a2 * ws[fr, FS_C + 6 + c])
        out[r, 3] = t + a0 * ws[fr, FS_R] + a1 * ws[fr, FS_R + 1] + a2 * ws[fr, FS_R + 2]
        out[3, r] = 0.0
    out[3, 3] = 1.0
    return OK


@njit(**OPTS)
def frame_jacobian(d, fr, q, J):
    """J = [J_P; J_R] (6 × nv), world-aligned, of the frame origin → J (zeros elsewhere)."""
    mi = ws = d
    st = chain_poses(mi, ws, fr, q, True)
    if st != OK:
        return st
    b = int(ws[fr, FS_ROW])
    f0 = ws[b, W_PW] + ws[b, W_RW] * ws[fr, FS_R] + ws[b, W_RW + 1] * ws[fr, FS_R + 1] \
        + ws[b, W_RW + 2] * ws[fr, FS_R + 2]
    f1 = ws[b, W_PW + 1] + ws[b, W_RW + 3] * ws[fr, FS_R] + ws[b, W_RW + 4] * ws[fr, FS_R + 1] \
        + ws[b, W_RW + 5] * ws[fr, FS_R + 2]
    f2 = ws[b, W_PW + 2] + ws[b, W_RW + 6] * ws[fr, FS_R] + ws[b, W_RW + 7] * ws[fr, FS_R + 1] \
        + ws[b, W_RW + 8] * ws[fr, FS_R + 2]
    for r in range(6):
        for c in range(J.shape[1]):
            J[r, c] = 0.0
    for m in range(1, int(ws[0, W_NEXT]) + 1):
        i = int(ws[m, W_NEXT])
        d0, d1, d2 = f0 - ws[i, W_PW], f1 - ws[i, W_PW + 1], f2 - ws[i, W_PW + 2]
        iv = int(mi[i, D_I + I_IV])
        for k in range(int(mi[i, D_I + I_NV])):
            o = W_S + 6 * k
            l0, l1, l2 = ws[i, o], ws[i, o + 1], ws[i, o + 2]
            s0, s1, s2 = ws[i, o + 3], ws[i, o + 4], ws[i, o + 5]
            w0 = ws[i, W_RW] * s0 + ws[i, W_RW + 1] * s1 + ws[i, W_RW + 2] * s2
            w1 = ws[i, W_RW + 3] * s0 + ws[i, W_RW + 4] * s1 + ws[i, W_RW + 5] * s2
            w2 = ws[i, W_RW + 6] * s0 + ws[i, W_RW + 7] * s1 + ws[i, W_RW + 8] * s2
            c = iv + k
            J[0, c] = (ws[i, W_RW] * l0 + ws[i, W_RW + 1] * l1 + ws[i, W_RW + 2] * l2
                       + w1 * d2 - w2 * d1)
            J[1, c] = (ws[i, W_RW + 3] * l0 + ws[i, W_RW + 4] * l1 + ws[i, W_RW + 5] * l2
                       + w2 * d0 - w0 * d2)
            J[2, c] = (ws[i, W_RW + 6] * l0 + ws[i, W_RW + 7] * l1 + ws[i, W_RW + 8] * l2
                       + w0 * d1 - w1 * d0)
            J[3, c] = w0
            J[4, c] = w1
            J[5, c] = w2
    return OK
