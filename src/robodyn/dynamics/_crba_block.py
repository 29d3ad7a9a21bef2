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
from robodyn.dynamics._crba import _minv_chunk, axis6, dof_parents, meet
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

NC = 32  # rows per body: C, p (12), composite m, h, Θ_O (10), its increment to the parent's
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
    """_crba.composite_to_parent in lanes: W[pb : pb + 10] += body b0's composite moved (the
    increments go to rows 22 … 31 of the body first, then row by row into the parent's rows:
    a loop that touches other rows than those at fixed distances stays scalar)."""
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
        W[b0 + 22, b] = m
        W[b0 + 23, b] = hr0 + m * p0
        W[b0 + 24, b] = hr1 + m * p1
        W[b0 + 25, b] = hr2 + m * p2
        W[b0 + 26, b] = xx + s - 2.0 * p0 * hr0 - m * p0 * p0
        W[b0 + 27, b] = yy + s - 2.0 * p1 * hr1 - m * p1 * p1
        W[b0 + 28, b] = zz + s - 2.0 * p2 * hr2 - m * p2 * p2
        W[b0 + 29, b] = xy - p0 * hr1 - hr0 * p1 - m * p0 * p1
        W[b0 + 30, b] = xz - p0 * hr2 - hr0 * p2 - m * p0 * p2
        W[b0 + 31, b] = yz - p1 * hr2 - hr1 * p2 - m * p1 * p2
    for k in range(10):
        for b in range(cb):
            W[pb + k, b] += W[b0 + 22 + k, b]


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
    """The six entries S_jᵀ F of a free ancestor j and their mirror images (the linear three
    into Fs[6:9] first, then copied row by row)."""
    e00, e01, e02 = P[oj + 6], P[oj + 7], P[oj + 8]
    e10, e11, e12, e20, e21, e22 = P[oj + 9], P[oj + 10], P[oj + 11], P[oj + 12], \
        P[oj + 13], P[oj + 14]
    for b in range(cb):
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = lin_axes(
            e00, e01, e02, e10, e11, e12, e20, e21, e22, W[bj, b], W[bj + 1, b],
            W[bj + 2, b], W[bj + 3, b], W[bj + 4, b], W[bj + 5, b], W[bj + 6, b],
            W[bj + 7, b], W[bj + 8, b])
        f0, f1, f2 = Fs[0, b], Fs[1, b], Fs[2, b]
        Fs[6, b] = r00 * f0 + r01 * f1 + r02 * f2
        Fs[7, b] = r10 * f0 + r11 * f1 + r12 * f2
        Fs[8, b] = r20 * f0 + r21 * f1 + r22 * f2
    for r in range(6):
        k = 6 + r if r < 3 else r
        r1, r2 = nv * (jv + r) + iv, nv * iv + jv + r
        for b in range(cb):
            Ms[r1, b] = Fs[k, b]
        for b in range(cb):
            Ms[r2, b] = Fs[k, b]


@njit(**OPTS)
def _free_diag(P, o, nv, iv, cb, W, b0, Ms, GS, GX):
    """The 6 × 6 block of a free joint (no ancestor with dofs): M = Sᵀ I^c S. The columns
    of S go to GS, the entries to GX (column k at 6 k), then row by row into Ms."""
    e00, e01, e02 = P[o + 6], P[o + 7], P[o + 8]
    e10, e11, e12, e20, e21, e22 = P[o + 9], P[o + 10], P[o + 11], P[o + 12], P[o + 13], \
        P[o + 14]
    for b in range(cb):
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = lin_axes(
            e00, e01, e02, e10, e11, e12, e20, e21, e22, W[b0, b], W[b0 + 1, b],
            W[b0 + 2, b], W[b0 + 3, b], W[b0 + 4, b], W[b0 + 5, b], W[b0 + 6, b],
            W[b0 + 7, b], W[b0 + 8, b])
        GS[0, b], GS[1, b], GS[2, b] = r00, r01, r02
        GS[6, b], GS[7, b], GS[8, b] = r10, r11, r12
        GS[12, b], GS[13, b], GS[14, b] = r20, r21, r22
    for k in range(3):
        for r in range(3):
            for b in range(cb):
                GS[6 * k + 3 + r, b] = 0.0
                GS[6 * (k + 3) + r, b] = 0.0
                GS[6 * (k + 3) + 3 + r, b] = 1.0 if k == r else 0.0
    for k in range(6):
        g = 6 * k
        for b in range(cb):
            s0, s1, s2 = GS[g, b], GS[g + 1, b], GS[g + 2, b]
            s3, s4, s5 = GS[g + 3, b], GS[g + 4, b], GS[g + 5, b]
            f0, f1, f2, f3, f4, f5 = inertia_mul(
                W[b0 + 12, b], W[b0 + 13, b], W[b0 + 14, b], W[b0 + 15, b], W[b0 + 16, b],
                W[b0 + 17, b], W[b0 + 18, b], W[b0 + 19, b], W[b0 + 20, b], W[b0 + 21, b],
                s0, s1, s2, s3, s4, s5)
            GX[g, b] = GS[0, b] * f0 + GS[1, b] * f1 + GS[2, b] * f2
            GX[g + 1, b] = GS[6, b] * f0 + GS[7, b] * f1 + GS[8, b] * f2
            GX[g + 2, b] = GS[12, b] * f0 + GS[13, b] * f1 + GS[14, b] * f2
            GX[g + 3, b], GX[g + 4, b], GX[g + 5, b] = f3, f4, f5
    for k in range(6):
        for r in range(k + 1):
            r1, r2 = nv * (iv + r) + iv + k, nv * (iv + k) + iv + r
            for b in range(cb):
                Ms[r1, b] = GX[6 * k + r, b]
            for b in range(cb):
                Ms[r2, b] = GX[6 * k + r, b]


@njit(**IOPTS)
def zero_rows(P, zr):
    """zr[:n] = the entries r = nv a + c of M that the CRBA never writes (dofs a, c on
    different branches); returns n."""
    nv = int(P[2])
    lam = np.empty(max(nv, 1), dtype=np.int64)
    dof_parents(P, lam)
    n = 0
    for a in range(nv):
        for c in range(nv):
            hi, lo = max(a, c), min(a, c)
            j = hi
            while j > lo:
                j = lam[j]
            if j != lo:
                zr[n] = nv * a + c
                n += 1
    return n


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


@njit(**IOPTS)
def _mass_lanes(P, Qs, cb, W, Ms, Fs, G, GX, SC, zr, nz):
    """M of the block's states (configurations in Qs) into Ms (nv² rows × lanes)."""
    nb, nv = int(P[0]), int(P[2])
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
    for k in range(nz):  # entries the passes below leave alone (the others are written)
        r = zr[k]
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
            _free_diag(P, o, nv, iv, cb, W, b0, Ms, G, GX)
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


@njit(**IOPTS)
def _write(Ms, nn, n0, cb, M):
    """M[(n0 + b) nn + r] = Ms[r, b]: state after state (the block's output is one
    contiguous stretch, written in order). Ms has SOA + 1 columns: with rows 512 bytes
    apart the column reads alias the sequential stores modulo 4 KiB, and this loop ran
    2.7× slower (ANYmal C, 324 rows)."""
    for b in range(cb):
        k = (n0 + b) * nn
        for r in range(nn):
            M[k + r] = Ms[r, b]


@njit(**OPTS)
def crba_block(P, Q, sq, M, B):
    """crba_many SOA states at a time; returns the first failing state's status, or
    PER_STATE for a model with a free joint below a joint with dofs."""
    nb, nq, nv = int(P[0]), int(P[1]), int(P[2])
    if not _handled(P):
        return PER_STATE
    W = np.empty((NC * nb + 1, SOA))
    Qs = np.empty((max(nq, 1), SOA))
    Ms = np.empty((max(nv * nv, 1), SOA + 1))  # + 1: see _write
    Fs = np.empty((9, SOA))
    G = np.empty((36, SOA))
    GX = np.empty((36, SOA))
    SC = np.empty((2, SOA))
    zr = np.empty(max(nv * nv, 1), dtype=np.int64)
    nz = zero_rows(P, zr)
    for n0 in range(0, B, SOA):
        cb = min(SOA, B - n0)
        _gather(Q, sq, nq, n0, cb, Qs)
        if _suspect(P, Qs, nq, cb, SC):
            for k in range(n0, n0 + cb):
                st = check_q(P, Q, k * sq)
                if st != OK:
                    return st
        _mass_lanes(P, Qs, cb, W, Ms, Fs, G, GX, SC, zr, nz)
        _write(Ms, nv * nv, n0, cb, M)
    return OK


@njit(**IOPTS)
def _ltl_lanes(Ms, n, lam, Li, cb, SC):
    """_crba.ltl_inverse in lanes: Ms (M, n² rows × lanes) ← M⁻¹, Li: n² rows of scratch,
    lam: the dof tree (2 n long); SC[0] += 1 in a lane where M is not positive definite.

    The single call's factorization, each operation a loop over the lanes; L⁻¹ and
    L⁻¹ L⁻ᵀ walk ancestor chains (L⁻¹ has entries only at (k, ancestor-or-self of k), and
    (L⁻¹ L⁻ᵀ)[r, c] sums over the common ancestors of r and c, root first). The terms the
    single call's dense loops add on top are exact zeros (±0 times a finite number), so
    the result has the same bits."""
    for b in range(cb):
        SC[0, b] = 0.0
    for k in range(n - 1, -1, -1):
        kk = k * n + k
        for b in range(cb):
            d = Ms[kk, b]
            SC[0, b] += 0.0 if d > 0.0 else 1.0
            Ms[kk, b] = np.sqrt(d)
        i = lam[k]
        while i >= 0:
            ki = k * n + i
            for b in range(cb):
                Ms[ki, b] /= Ms[kk, b]
            i = lam[i]
        i = lam[k]
        while i >= 0:
            ki = k * n + i
            j = i
            while j >= 0:
                ij, kj = i * n + j, k * n + j
                for b in range(cb):
                    Ms[ij, b] -= Ms[ki, b] * Ms[kj, b]
                j = lam[j]
            i = lam[i]
    for k in range(n):
        kk = k * n + k
        c = k
        while c >= 0:
            for b in range(cb):
                Li[k * n + c, b] = 0.0
            c = lam[c]
        j = lam[k]
        while j >= 0:
            kj = k * n + j
            c = j
            while c >= 0:
                kc, jc = k * n + c, j * n + c
                for b in range(cb):
                    Li[kc, b] -= Ms[kj, b] * Li[jc, b]
                c = lam[c]
            j = lam[j]
        for b in range(cb):
            Li[kk, b] += 1.0
        for b in range(cb):
            SC[1, b] = 1.0 / Ms[kk, b]
        c = k
        while c >= 0:
            kc = k * n + c
            for b in range(cb):
                Li[kc, b] *= SC[1, b]
            c = lam[c]
    for r in range(n):
        for c in range(r + 1):
            m = meet(lam, r, c)
            t = 0
            while m >= 0:
                lam[n + t] = m
                t += 1
                m = lam[m]
            for b in range(cb):
                SC[1, b] = 0.0
            for u in range(t - 1, -1, -1):
                k = lam[n + u]
                rk, ck = r * n + k, c * n + k
                for b in range(cb):
                    SC[1, b] += Li[rk, b] * Li[ck, b]
            rc, cr = r * n + c, c * n + r
            for b in range(cb):
                Ms[rc, b] = SC[1, b]
            for b in range(cb):
                Ms[cr, b] = SC[1, b]


@njit(**OPTS)
def minv_block(P, Q, sq, MI, B):
    """minv_many SOA states at a time (CRBA and the sparse Lᵀ L inverse in lanes); returns
    the first failing state's status, or PER_STATE for a model it does not handle."""
    nb, nq, nv = int(P[0]), int(P[1]), int(P[2])
    if not _handled(P):
        return PER_STATE
    nn = nv * nv
    W = np.empty((NC * nb + 1, SOA))
    Qs = np.empty((max(nq, 1), SOA))
    Ms = np.empty((max(nn, 1), SOA + 1))  # + 1: see _write
    Li = np.empty((max(nn, 1), SOA))
    Fs = np.empty((9, SOA))
    G = np.empty((36, SOA))
    GX = np.empty((36, SOA))
    SC = np.empty((2, SOA))
    zr = np.empty(max(nn, 1), dtype=np.int64)
    nz = zero_rows(P, zr)
    lam = np.empty(2 * max(nv, 1), dtype=np.int64)
    dof_parents(P, lam)
    for n0 in range(0, B, SOA):
        cb = min(SOA, B - n0)
        _gather(Q, sq, nq, n0, cb, Qs)
        if not _suspect(P, Qs, nq, cb, SC):
            _mass_lanes(P, Qs, cb, W, Ms, Fs, G, GX, SC, zr, nz)
            _ltl_lanes(Ms, nv, lam, Li, cb, SC)
            t = 0.0
            for b in range(cb):
                t += SC[0, b]
            if t == 0.0:
                _write(Ms, nn, n0, cb, MI)
                continue
        # a bad input or a singular M in the block: the per-state kernel says where
        st = _minv_chunk(P, Q, sq, MI, n0, n0 + cb)
        if st != OK:
            return st
    return OK
