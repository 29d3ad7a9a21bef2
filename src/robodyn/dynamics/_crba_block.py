"""Structure-of-arrays CRBA (the mass matrix of a batch), SOA states at a time.

The layout of ``_blocks``: per body rows C, p (12) and the composite inertia (m, h, Θ_O)
(10) × SOA lanes; M as nv² rows × lanes. Each lane does exactly the arithmetic of
``_crba.crba_state``, so a batch equals the loop of single calls bit for bit. A model
with a free joint below a joint with dofs (none of the bundled robots) takes the
per-state kernel (the block kernel returns ``PER_STATE``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from robodyn.dynamics._blocks import SOA, _gather, _suspect, _transforms
from robodyn.dynamics._crba import axis6
from robodyn.dynamics._spatial import (
    IOPTS,
    K_FREE,
    K_PRI,
    K_REV,
    K_RX,
    K_RY,
    K_RZ,
    OK,
    OPTS,
    H,
    R,
    check_q,
    force_to_parent,
    inertia_mul,
    lin_axes,
    rot_sym,
)

NC = 22  # rows per body: C, p (12), composite m, h, Θ_O (10)
PER_STATE = -1
"""Returned by :func:`crba_block` for a model it does not handle (use the per-state kernel)."""


@njit(**IOPTS)
def _sdot(kind, sg, x, y, z, f0, f1, f2, f3, f4, f5):
    """_crba.sdot with the record's constants passed in."""
    if kind == K_RZ:
        return sg * f5
    if kind == K_RX:
        return sg * f3
    if kind == K_RY:
        return sg * f4
    if kind == K_REV:
        return x * f3 + y * f4 + z * f5
    return x * f0 + y * f1 + z * f2


@njit(**IOPTS)
def _composite_to_parent(cb, W, b0, pb):
    """_crba.composite_to_parent in lanes: W[pb : pb + 10] += body b0's composite moved."""
    for b in range(cb):
        c00, c01, c02 = W[b0, b], W[b0 + 1, b], W[b0 + 2, b]
        c10, c11, c12 = W[b0 + 3, b], W[b0 + 4, b], W[b0 + 5, b]
        c20, c21, c22 = W[b0 + 6, b], W[b0 + 7, b], W[b0 + 8, b]
        p0, p1, p2 = W[b0 + 9, b], W[b0 + 10, b], W[b0 + 11, b]
        m, h0, h1, h2 = W[b0 + 12, b], W[b0 + 13, b], W[b0 + 14, b], W[b0 + 15, b]
        hr0 = c00 * h0 + c01 * h1 + c02 * h2
        hr1 = c10 * h0 + c11 * h1 + c12 * h2
        hr2 = c20 * h0 + c21 * h1 + c22 * h2
        xx, yy, zz, xy, xz, yz = rot_sym(c00, c01, c02, c10, c11, c12, c20, c21, c22,
                                         W[b0 + 16, b], W[b0 + 17, b], W[b0 + 18, b],
                                         W[b0 + 19, b], W[b0 + 20, b], W[b0 + 21, b])
        s = 2.0 * (hr0 * p0 + hr1 * p1 + hr2 * p2) + m * (p0 * p0 + p1 * p1 + p2 * p2)
        W[pb, b] += m
        W[pb + 1, b] += hr0 + m * p0
        W[pb + 2, b] += hr1 + m * p1
        W[pb + 3, b] += hr2 + m * p2
        W[pb + 4, b] += xx + s - 2.0 * p0 * hr0 - m * p0 * p0
        W[pb + 5, b] += yy + s - 2.0 * p1 * hr1 - m * p1 * p1
        W[pb + 6, b] += zz + s - 2.0 * p2 * hr2 - m * p2 * p2
        W[pb + 7, b] += xy - p0 * hr1 - hr0 * p1 - m * p0 * p1
        W[pb + 8, b] += xz - p0 * hr2 - hr0 * p2 - m * p0 * p2
        W[pb + 9, b] += yz - p1 * hr2 - hr1 * p2 - m * p1 * p2


@njit(**IOPTS)
def _diag(kind, P, o, kk, cb, W, b0, Fs, Ms):
    """F = I^c_i S_i → Fs, M_ii = S_iᵀ F + armature → Ms[kk] (a 1-dof joint)."""
    s0, s1, s2, s3, s4, s5 = axis6(P, o, kind)
    arm = P[o + 31]
    for b in range(cb):
        f0, f1, f2, f3, f4, f5 = inertia_mul(
            W[b0 + 12, b], W[b0 + 13, b], W[b0 + 14, b], W[b0 + 15, b], W[b0 + 16, b],
            W[b0 + 17, b], W[b0 + 18, b], W[b0 + 19, b], W[b0 + 20, b], W[b0 + 21, b],
            s0, s1, s2, s3, s4, s5)
        Fs[0, b], Fs[1, b], Fs[2, b], Fs[3, b], Fs[4, b], Fs[5, b] = f0, f1, f2, f3, f4, f5
        Ms[kk, b] = s0 * f0 + s1 * f1 + s2 * f2 + s3 * f3 + s4 * f4 + s5 * f5 + arm


@njit(**IOPTS)
def _up(cb, W, bj, Fs, fo):
    """Fs[fo : fo + 6] = X_jλᵀ Fs[fo : fo + 6] (C, p of body j at W[bj:])."""
    for b in range(cb):
        y0, y1, y2, y3, y4, y5 = force_to_parent(
            W[bj, b], W[bj + 1, b], W[bj + 2, b], W[bj + 3, b], W[bj + 4, b], W[bj + 5, b],
            W[bj + 6, b], W[bj + 7, b], W[bj + 8, b], W[bj + 9, b], W[bj + 10, b],
            W[bj + 11, b], Fs[fo, b], Fs[fo + 1, b], Fs[fo + 2, b], Fs[fo + 3, b],
            Fs[fo + 4, b], Fs[fo + 5, b])
        Fs[fo, b], Fs[fo + 1, b], Fs[fo + 2, b] = y0, y1, y2
        Fs[fo + 3, b], Fs[fo + 4, b], Fs[fo + 5, b] = y3, y4, y5


@njit(**IOPTS)
def _offdiag(kind, P, oj, r1, r2, cb, Fs, Ms):
    """M_ji = M_ij = S_jᵀ F → Ms[r1], Ms[r2] (a 1-dof ancestor j)."""
    sg, x, y, z = P[oj + 1], P[oj + 18], P[oj + 19], P[oj + 20]
    for b in range(cb):
        t = _sdot(kind, sg, x, y, z, Fs[0, b], Fs[1, b], Fs[2, b], Fs[3, b], Fs[4, b], Fs[5, b])
        Ms[r1, b] = t
        Ms[r2, b] = t


@njit(**IOPTS)
def _offdiag_free(P, oj, nv, iv, jv, cb, W, bj, Fs, Ms):
    """The six entries S_jᵀ F of a free ancestor j and their mirror images."""
    e00, e01, e02 = P[oj + 6], P[oj + 7], P[oj + 8]
    e10, e11, e12, e20, e21, e22 = P[oj + 9], P[oj + 10], P[oj + 11], P[oj + 12], \
        P[oj + 13], P[oj + 14]
    for b in range(cb):
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = lin_axes(
            e00, e01, e02, e10, e11, e12, e20, e21, e22, W[bj, b], W[bj + 1, b],
            W[bj + 2, b], W[bj + 3, b], W[bj + 4, b], W[bj + 5, b], W[bj + 6, b],
            W[bj + 7, b], W[bj + 8, b])
        f0, f1, f2 = Fs[0, b], Fs[1, b], Fs[2, b]
        x0 = r00 * f0 + r01 * f1 + r02 * f2
        x1 = r10 * f0 + r11 * f1 + r12 * f2
        x2 = r20 * f0 + r21 * f1 + r22 * f2
        Ms[nv * jv + iv, b] = Ms[nv * iv + jv, b] = x0
        Ms[nv * (jv + 1) + iv, b] = Ms[nv * iv + jv + 1, b] = x1
        Ms[nv * (jv + 2) + iv, b] = Ms[nv * iv + jv + 2, b] = x2
        Ms[nv * (jv + 3) + iv, b] = Ms[nv * iv + jv + 3, b] = Fs[3, b]
        Ms[nv * (jv + 4) + iv, b] = Ms[nv * iv + jv + 4, b] = Fs[4, b]
        Ms[nv * (jv + 5) + iv, b] = Ms[nv * iv + jv + 5, b] = Fs[5, b]


@njit(**IOPTS)
def _free_diag(P, o, nv, iv, cb, W, b0, Ms):
    """The 6 × 6 block of a free joint (no ancestor with dofs): M = S^T I^c S."""
    e00, e01, e02 = P[o + 6], P[o + 7], P[o + 8]
    e10, e11, e12, e20, e21, e22 = P[o + 9], P[o + 10], P[o + 11], P[o + 12], P[o + 13], \
        P[o + 14]
    for k in range(6):
        for b in range(cb):
            r00, r01, r02, r10, r11, r12, r20, r21, r22 = lin_axes(
                e00, e01, e02, e10, e11, e12, e20, e21, e22, W[b0, b], W[b0 + 1, b],
                W[b0 + 2, b], W[b0 + 3, b], W[b0 + 4, b], W[b0 + 5, b], W[b0 + 6, b],
                W[b0 + 7, b], W[b0 + 8, b])
            if k == 0:
                s0, s1, s2, s3, s4, s5 = r00, r01, r02, 0.0, 0.0, 0.0
            elif k == 1:
                s0, s1, s2, s3, s4, s5 = r10, r11, r12, 0.0, 0.0, 0.0
            elif k == 2:
                s0, s1, s2, s3, s4, s5 = r20, r21, r22, 0.0, 0.0, 0.0
            else:
                s0 = s1 = s2 = s3 = s4 = s5 = 0.0
                if k == 3:
                    s3 = 1.0
                elif k == 4:
                    s4 = 1.0
                else:
                    s5 = 1.0
            f0, f1, f2, f3, f4, f5 = inertia_mul(
                W[b0 + 12, b], W[b0 + 13, b], W[b0 + 14, b], W[b0 + 15, b], W[b0 + 16, b],
                W[b0 + 17, b], W[b0 + 18, b], W[b0 + 19, b], W[b0 + 20, b], W[b0 + 21, b],
                s0, s1, s2, s3, s4, s5)
            xs = (r00 * f0 + r01 * f1 + r02 * f2, r10 * f0 + r11 * f1 + r12 * f2,
                  r20 * f0 + r21 * f1 + r22 * f2, f3, f4, f5)
            for r in range(k + 1):
                Ms[nv * (iv + r) + iv + k, b] = xs[r]
                Ms[nv * (iv + k) + iv + r, b] = xs[r]


@njit(**IOPTS)
def _handled(P):
    """False if a free joint has an ancestor with dofs."""
    for i in range(int(P[0])):
        o = H + R * i
        if P[o] == K_FREE:
            par = int(P[o + 2])
            while par >= 0:
                if P[H + R * par + 5] > 0:
                    return False
                par = int(P[H + R * par + 2])
    return True


@njit(**OPTS)
def crba_block(P, Q, sq, M, B):
    """crba_many SOA states at a time; returns the first failing state's status, or
    PER_STATE for a model with a free joint below a joint with dofs."""
    nb, nq, nv = int(P[0]), int(P[1]), int(P[2])
    if not _handled(P):
        return PER_STATE
    W = np.empty((NC * nb + 1, SOA))
    Qs = np.empty((max(nq, 1), SOA))
    Ms = np.empty((max(nv * nv, 1), SOA))
    Fs = np.empty((6, SOA))
    SC = np.empty((2, SOA))
    for n0 in range(0, B, SOA):
        cb = min(SOA, B - n0)
        _gather(Q, sq, nq, n0, cb, Qs)
        if _suspect(P, Qs, nq, cb, SC):
            for k in range(n0, n0 + cb):
                st = check_q(P, Q, k * sq)
                if st != OK:
                    return st
        _transforms(P, Qs, cb, W, NC, SC)
        for i in range(nb):
            o = H + R * i
            b0 = NC * i
            for k in range(10):
                x = P[o + 21 + k]
                for b in range(cb):
                    W[b0 + 12 + k, b] = x
        for i in range(nb - 1, 0, -1):
            par = int(P[H + R * i + 2])
            if par >= 0:
                _composite_to_parent(cb, W, NC * i, NC * par + 12)
        for r in range(nv * nv):
            for b in range(cb):
                Ms[r, b] = 0.0
        for i in range(nb):
            o = H + R * i
            kind = int(P[o])
            if kind == 0:
                continue
            iv = int(P[o + 4])
            b0 = NC * i
            if kind == K_FREE:
                _free_diag(P, o, nv, iv, cb, W, b0, Ms)
                continue  # no ancestor with dofs (_handled)
            kk = (nv + 1) * iv
            if kind == K_RZ:
                _diag(K_RZ, P, o, kk, cb, W, b0, Fs, Ms)
            elif kind == K_RX:
                _diag(K_RX, P, o, kk, cb, W, b0, Fs, Ms)
            elif kind == K_RY:
                _diag(K_RY, P, o, kk, cb, W, b0, Fs, Ms)
            elif kind == K_REV:
                _diag(K_REV, P, o, kk, cb, W, b0, Fs, Ms)
            else:
                _diag(K_PRI, P, o, kk, cb, W, b0, Fs, Ms)
            j = i
            while True:
                par = int(P[H + R * j + 2])
                if par < 0:
                    break
                _up(cb, W, NC * j, Fs, 0)
                j = par
                oj = H + R * j
                kj = int(P[oj])
                if kj == 0:
                    continue
                jv = int(P[oj + 4])
                r1, r2 = nv * jv + iv, nv * iv + jv
                if kj == K_RZ:
                    _offdiag(K_RZ, P, oj, r1, r2, cb, Fs, Ms)
                elif kj == K_RX:
                    _offdiag(K_RX, P, oj, r1, r2, cb, Fs, Ms)
                elif kj == K_RY:
                    _offdiag(K_RY, P, oj, r1, r2, cb, Fs, Ms)
                elif kj == K_REV:
                    _offdiag(K_REV, P, oj, r1, r2, cb, Fs, Ms)
                elif kj == K_PRI:
                    _offdiag(K_PRI, P, oj, r1, r2, cb, Fs, Ms)
                else:
                    _offdiag_free(P, oj, nv, iv, jv, cb, W, NC * j, Fs, Ms)
        nn = nv * nv
        for r in range(nn):  # row after row: the block's 64 output lines stay in L1
            for b in range(cb):
                M[(n0 + b) * nn + r] = Ms[r, b]
    return OK
