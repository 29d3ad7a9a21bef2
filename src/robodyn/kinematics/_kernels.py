"""Joint-agnostic kinematics kernels on the named layout (:mod:`robodyn.model.joints`).

Every joint quantity comes from the joint interface (``jcalc``: X_λi and S_i); these
loops never look at a joint's kind. World poses compose along the tree,

    C_Ii = C_Iλ C_λi,   I_r_Ii = I_r_Iλ + C_Iλ λ_r_λi,

and the world-aligned geometric Jacobian of a frame F has, for every dof k of every body j
on F's chain (S_k = (s_lin, s_ang) in j's coordinates),

    J_R[:, k] = C_Ij s_ang,   J_P[:, k] = C_Ij s_lin + J_R[:, k] × (I_r_IF − I_r_Ij).

A frame is a row fr of the model array d (``layout.model_array``): its body's row
``FS_ROW`` and placement ``FS_C``, ``FS_R``; the chain (the body's ancestors, root first)
is walked through the parents and linked through ``W_NEXT`` by the joint pass. Kernels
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
    row fr of the model array ws, root first (linked through ``W_NEXT``)."""
    st = joint_transforms(ws, q, want_s, int(ws[fr, FS_ROW]))
    if st != OK:
        return st
    i = int(ws[0, W_NEXT])
    while i > 0:
        world_pose(mi, ws, i)
        i = int(ws[i, W_NEXT])
    return OK


@njit(**OPTS)
def frame_pose(d, fr, q, out):
    """world_T_frame (4 × 4) → out: T_IB T_BF along the frame's chain only."""
    mi = ws = d
    st = chain_poses(mi, ws, fr, q, False)
    if st != OK:
        return st
    b = int(ws[fr, FS_ROW])
    for r in range(3):
        a0, a1, a2 = ws[b, W_RW + 3 * r], ws[b, W_RW + 3 * r + 1], ws[b, W_RW + 3 * r + 2]
        for c in range(3):
            out[r, c] = (a0 * ws[fr, FS_C + c] + a1 * ws[fr, FS_C + 3 + c]
                         + a2 * ws[fr, FS_C + 6 + c])
        out[r, 3] = (ws[b, W_PW + r] + a0 * ws[fr, FS_R] + a1 * ws[fr, FS_R + 1]
                     + a2 * ws[fr, FS_R + 2])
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
    i = int(ws[0, W_NEXT])
    while i > 0:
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
        i = int(ws[i, W_NEXT])
    return OK
