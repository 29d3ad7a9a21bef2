"""Joint-agnostic kinematics kernels on the named layout (:mod:`robodyn.model.joints`).

Every joint quantity comes from the joint interface (``jcalc``: X_λi and S_i); these
loops never look at a joint's kind. World poses compose along the tree,

    C_Ii = C_Iλ C_λi,   I_r_Ii = I_r_Iλ + C_Iλ λ_r_λi,

and the world-aligned geometric Jacobian of a frame F has, for every dof k of every body j
on F's chain (S_k = (s_lin, s_ang) in j's coordinates),

    J_R[:, k] = C_Ij s_ang,   J_P[:, k] = C_Ij s_lin + J_R[:, k] × (I_r_IF − I_r_Ij).

A frame spec ``fs`` is (row, C_BF (9), B_r_BF (3), n, the n chain rows root → body), from
:meth:`JointTree.frame_spec`. Kernels return a status (``OK``, ``BAD_KIND``).
"""

from __future__ import annotations

from numba import njit

from robodyn.model.joints._joint import IOPTS, OPTS, frame_at, joint_transforms, model_ints
from robodyn.model.joints.layout import (
    I_IV,
    I_NV,
    I_PARENT,
    OK,
    W_C,
    W_P,
    W_PW,
    W_RW,
    W_S,
)

FS_ROW, FS_C, FS_R, FS_N, FS_CHAIN = 0, 1, 10, 13, 14  # frame-spec fields


@njit(**IOPTS)
def world_pose(mi, ws, i):
    """C_Ii, I_r_Ii → ws[i, W_RW:], ws[i, W_PW:] from the parent's world pose and X_λi."""
    par = mi[i, I_PARENT]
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
    mi, ws = model_ints(d), d
    st = joint_transforms(d, q, False, 0, -1)
    if st != OK:
        return st
    for i in range(1, mi.shape[0]):
        world_pose(mi, ws, i)
    return OK


@njit(**IOPTS)
def chain_poses(mi, ws, fs, fo, q, want_s):
    """X_λi, world poses (and S_i if ``want_s``) of the bodies on a frame's chain (its spec
    fs at flat offset fo of the model array ws)."""
    n = int(fs[FS_N])
    st = joint_transforms(ws, q, want_s, fo + FS_CHAIN, n)
    if st != OK:
        return st
    for k in range(n):
        world_pose(mi, ws, int(fs[FS_CHAIN + k]))
    return OK


@njit(**OPTS)
def frame_pose(d, fo, q, out):
    """world_T_frame (4 × 4) → out: T_IB T_BF along the frame's chain only."""
    mi, fs, ws = model_ints(d), frame_at(d, fo), d
    st = chain_poses(mi, ws, fs, fo, q, False)
    if st != OK:
        return st
    b = int(fs[FS_ROW])
    for r in range(3):
        a0, a1, a2 = ws[b, W_RW + 3 * r], ws[b, W_RW + 3 * r + 1], ws[b, W_RW + 3 * r + 2]
        for c in range(3):
            out[r, c] = a0 * fs[FS_C + c] + a1 * fs[FS_C + 3 + c] + a2 * fs[FS_C + 6 + c]
        out[r, 3] = ws[b, W_PW + r] + a0 * fs[FS_R] + a1 * fs[FS_R + 1] + a2 * fs[FS_R + 2]
        out[3, r] = 0.0
    out[3, 3] = 1.0
    return OK


@njit(**OPTS)
def frame_jacobian(d, fo, q, J):
    """J = [J_P; J_R] (6 × nv), world-aligned, of the frame origin → J (zeros elsewhere)."""
    mi, fs, ws = model_ints(d), frame_at(d, fo), d
    st = chain_poses(mi, ws, fs, fo, q, True)
    if st != OK:
        return st
    b = int(fs[FS_ROW])
    f0 = ws[b, W_PW] + ws[b, W_RW] * fs[FS_R] + ws[b, W_RW + 1] * fs[FS_R + 1] \
        + ws[b, W_RW + 2] * fs[FS_R + 2]
    f1 = ws[b, W_PW + 1] + ws[b, W_RW + 3] * fs[FS_R] + ws[b, W_RW + 4] * fs[FS_R + 1] \
        + ws[b, W_RW + 5] * fs[FS_R + 2]
    f2 = ws[b, W_PW + 2] + ws[b, W_RW + 6] * fs[FS_R] + ws[b, W_RW + 7] * fs[FS_R + 1] \
        + ws[b, W_RW + 8] * fs[FS_R + 2]
    for r in range(6):
        for c in range(J.shape[1]):
            J[r, c] = 0.0
    for m in range(int(fs[FS_N])):
        i = int(fs[FS_CHAIN + m])
        d0, d1, d2 = f0 - ws[i, W_PW], f1 - ws[i, W_PW + 1], f2 - ws[i, W_PW + 2]
        iv = mi[i, I_IV]
        for k in range(mi[i, I_NV]):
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
