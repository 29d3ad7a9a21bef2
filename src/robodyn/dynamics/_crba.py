"""Compiled composite-rigid-body algorithm (mass matrix) and the inverse mass matrix.

CRBA (RBDA ch. 6), body coordinates, (linear, angular) order:

    I^c_i = I_i + Σ_{children j} X_jiᵀ I^c_j X_ji          (backward pass)
    F = I^c_i S_i;  M_ii = S_iᵀ F (+ armature)
    M_ji = S_jᵀ (X_…ᵀ F) walking F up to every ancestor j;  M_ij = M_jiᵀ

Composite inertias stay rigid-body inertias, kept as (m, h = m c, Θ_O) (10 floats).
M⁻¹ from the branch-sparse factorization M = Lᵀ L (RBDA §6.5, no fill-in on a
tree): M⁻¹ = L⁻¹ L⁻ᵀ. Matrices are flat row-major (nv × nv) in the output arrays.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from robodyn.dynamics._spatial import (
    IOPTS,
    K_FREE,
    K_REV,
    K_RX,
    K_RY,
    K_RZ,
    NOT_PD,
    OK,
    OPTS,
    POPTS,
    WB,
    WSH,
    H,
    R,
    check_q,
    force_to_parent,
    free_lin_axes,
    inertia_mul,
    joint_transform,
    rot_sym,
    store12,
)


@njit(**IOPTS)
def axis6(P, o, kind):
    """S of a 1-dof joint (6 scalars, (linear, angular)) in body coordinates."""
    if kind == K_RZ:
        return 0.0, 0.0, 0.0, 0.0, 0.0, P[o + 1]
    if kind == K_RX:
        return 0.0, 0.0, 0.0, P[o + 1], 0.0, 0.0
    if kind == K_RY:
        return 0.0, 0.0, 0.0, 0.0, P[o + 1], 0.0
    if kind == K_REV:
        return 0.0, 0.0, 0.0, P[o + 18], P[o + 19], P[o + 20]
    return P[o + 18], P[o + 19], P[o + 20], 0.0, 0.0, 0.0  # prismatic


@njit(**IOPTS)
def sdot(P, o, kind, f0, f1, f2, f3, f4, f5):
    """S_iᵀ F for a 1-dof joint."""
    if kind == K_RZ:
        return P[o + 1] * f5
    if kind == K_RX:
        return P[o + 1] * f3
    if kind == K_RY:
        return P[o + 1] * f4
    if kind == K_REV:
        return P[o + 18] * f3 + P[o + 19] * f4 + P[o + 20] * f5
    return P[o + 18] * f0 + P[o + 19] * f1 + P[o + 20] * f2


@njit(**IOPTS)
def composite_to_parent(w, b, pb):
    """w[pb:] += the composite (m, h, Θ_O) at w[b + 12:] moved about the parent origin.

    h' = C h + m p,  Θ' = C Θ Cᵀ + (2 h_r·p + m p·p) 1 − p h_rᵀ − h_r pᵀ − m p pᵀ (h_r = C h).
    """
    c00, c01, c02 = w[b], w[b + 1], w[b + 2]
    c10, c11, c12 = w[b + 3], w[b + 4], w[b + 5]
    c20, c21, c22 = w[b + 6], w[b + 7], w[b + 8]
    p0, p1, p2 = w[b + 9], w[b + 10], w[b + 11]
    m, h0, h1, h2 = w[b + 12], w[b + 13], w[b + 14], w[b + 15]
    hr0 = c00 * h0 + c01 * h1 + c02 * h2
    hr1 = c10 * h0 + c11 * h1 + c12 * h2
    hr2 = c20 * h0 + c21 * h1 + c22 * h2
    xx, yy, zz, xy, xz, yz = rot_sym(c00, c01, c02, c10, c11, c12, c20, c21, c22,
                                     w[b + 16], w[b + 17], w[b + 18], w[b + 19], w[b + 20],
                                     w[b + 21])
    s = 2.0 * (hr0 * p0 + hr1 * p1 + hr2 * p2) + m * (p0 * p0 + p1 * p1 + p2 * p2)
    w[pb] += m
    w[pb + 1] += hr0 + m * p0
    w[pb + 2] += hr1 + m * p1
    w[pb + 3] += hr2 + m * p2
    w[pb + 4] += xx + s - 2.0 * p0 * hr0 - m * p0 * p0
    w[pb + 5] += yy + s - 2.0 * p1 * hr1 - m * p1 * p1
    w[pb + 6] += zz + s - 2.0 * p2 * hr2 - m * p2 * p2
    w[pb + 7] += xy - p0 * hr1 - hr0 * p1 - m * p0 * p1
    w[pb + 8] += xz - p0 * hr2 - hr0 * p2 - m * p0 * p2
    w[pb + 9] += yz - p1 * hr2 - hr1 * p2 - m * p1 * p2


@njit(**OPTS)
def crba_state(P, w, wb, q, qo, M, mo):
    """M[mo : mo + nv²] (row-major) ← the joint-space inertia matrix at q[qo:].

    Per body: C, p (12), composite inertia (10); shared: 36 floats of force columns.
    """
    nb = int(P[0])
    nv = int(P[2])
    fb = wb + WB * nb  # the free joint's six force columns
    for i in range(nb):
        o = H + R * i
        c00, c01, c02, c10, c11, c12, c20, c21, c22, p0, p1, p2 = joint_transform(
            P, o, int(P[o]), q, qo + int(P[o + 3]))
        b = wb + WB * i
        store12(w, b, c00, c01, c02, c10, c11, c12, c20, c21, c22, p0, p1, p2)
        for k in range(10):
            w[b + 12 + k] = P[o + 21 + k]
    for i in range(nb - 1, 0, -1):
        par = int(P[H + R * i + 2])
        if par >= 0:
            composite_to_parent(w, wb + WB * i, wb + WB * par + 12)
    for k in range(mo, mo + nv * nv):
        M[k] = 0.0
    for i in range(nb):
        o = H + R * i
        kind = int(P[o])
        if kind == 0:
            continue
        iv = int(P[o + 4])
        b = wb + WB * i
        m, h0, h1, h2 = w[b + 12], w[b + 13], w[b + 14], w[b + 15]
        xx, yy, zz, xy, xz, yz = w[b + 16], w[b + 17], w[b + 18], w[b + 19], w[b + 20], w[b + 21]
        if kind != K_FREE:
            s0, s1, s2, s3, s4, s5 = axis6(P, o, kind)
            f0, f1, f2, f3, f4, f5 = inertia_mul(m, h0, h1, h2, xx, yy, zz, xy, xz, yz,
                                                 s0, s1, s2, s3, s4, s5)
            M[mo + (nv + 1) * iv] = (s0 * f0 + s1 * f1 + s2 * f2 + s3 * f3 + s4 * f4 + s5 * f5
                                     + P[o + 31])
            j = i
            while True:
                oj = H + R * j
                par = int(P[oj + 2])
                if par < 0:
                    break
                bj = wb + WB * j
                f0, f1, f2, f3, f4, f5 = force_to_parent(
                    w[bj], w[bj + 1], w[bj + 2], w[bj + 3], w[bj + 4], w[bj + 5], w[bj + 6],
                    w[bj + 7], w[bj + 8], w[bj + 9], w[bj + 10], w[bj + 11],
                    f0, f1, f2, f3, f4, f5)
                j = par
                oj = H + R * j
                kj = int(P[oj])
                if kj == 0:
                    continue
                jv = int(P[oj + 4])
                if kj != K_FREE:
                    x = sdot(P, oj, kj, f0, f1, f2, f3, f4, f5)
                    M[mo + nv * jv + iv] = x
                    M[mo + nv * iv + jv] = x
                else:
                    bj = wb + WB * j
                    r00, r01, r02, r10, r11, r12, r20, r21, r22 = free_lin_axes(
                        P, oj, w[bj], w[bj + 1], w[bj + 2], w[bj + 3], w[bj + 4], w[bj + 5],
                        w[bj + 6], w[bj + 7], w[bj + 8])
                    x0 = r00 * f0 + r01 * f1 + r02 * f2
                    x1 = r10 * f0 + r11 * f1 + r12 * f2
                    x2 = r20 * f0 + r21 * f1 + r22 * f2
                    for r, x in enumerate((x0, x1, x2, f3, f4, f5)):
                        M[mo + nv * (jv + r) + iv] = x
                        M[mo + nv * iv + jv + r] = x
        else:
            r00, r01, r02, r10, r11, r12, r20, r21, r22 = free_lin_axes(
                P, o, w[b], w[b + 1], w[b + 2], w[b + 3], w[b + 4], w[b + 5],
                w[b + 6], w[b + 7], w[b + 8])
            for k in range(6):  # F_k = I^c S_k, S_k = (row k of R, 0) or (0, e_k)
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
                f0, f1, f2, f3, f4, f5 = inertia_mul(m, h0, h1, h2, xx, yy, zz, xy, xz, yz,
                                                     s0, s1, s2, s3, s4, s5)
                fk = fb + 6 * k
                w[fk], w[fk + 1], w[fk + 2], w[fk + 3], w[fk + 4], w[fk + 5] = (
                    f0, f1, f2, f3, f4, f5)
                xs = (r00 * f0 + r01 * f1 + r02 * f2, r10 * f0 + r11 * f1 + r12 * f2,
                      r20 * f0 + r21 * f1 + r22 * f2, f3, f4, f5)
                for r in range(k + 1):
                    M[mo + nv * (iv + r) + iv + k] = xs[r]
                    M[mo + nv * (iv + k) + iv + r] = xs[r]
            j = i
            while True:
                par = int(P[H + R * j + 2])
                if par < 0:
                    break
                bj = wb + WB * j
                for k in range(6):
                    fk = fb + 6 * k
                    y = force_to_parent(
                        w[bj], w[bj + 1], w[bj + 2], w[bj + 3], w[bj + 4], w[bj + 5],
                        w[bj + 6], w[bj + 7], w[bj + 8], w[bj + 9], w[bj + 10], w[bj + 11],
                        w[fk], w[fk + 1], w[fk + 2], w[fk + 3], w[fk + 4], w[fk + 5])
                    w[fk], w[fk + 1], w[fk + 2], w[fk + 3], w[fk + 4], w[fk + 5] = y
                j = par
                oj = H + R * j
                kj = int(P[oj])
                if kj == 0:
                    continue
                jv = int(P[oj + 4])
                bj = wb + WB * j
                for k in range(6):
                    fk = fb + 6 * k
                    f0, f1, f2 = w[fk], w[fk + 1], w[fk + 2]
                    f3, f4, f5 = w[fk + 3], w[fk + 4], w[fk + 5]
                    if kj != K_FREE:
                        x = sdot(P, oj, kj, f0, f1, f2, f3, f4, f5)
                        M[mo + nv * jv + iv + k] = x
                        M[mo + nv * (iv + k) + jv] = x
                    else:
                        r00, r01, r02, r10, r11, r12, r20, r21, r22 = free_lin_axes(
                            P, oj, w[bj], w[bj + 1], w[bj + 2], w[bj + 3], w[bj + 4],
                            w[bj + 5], w[bj + 6], w[bj + 7], w[bj + 8])
                        xs = (r00 * f0 + r01 * f1 + r02 * f2, r10 * f0 + r11 * f1 + r12 * f2,
                              r20 * f0 + r21 * f1 + r22 * f2, f3, f4, f5)
                        for r in range(6):
                            M[mo + nv * (jv + r) + iv + k] = xs[r]
                            M[mo + nv * (iv + k) + jv + r] = xs[r]


@njit(**IOPTS)
def dof_parents(P, lam):
    """lam[k] = the nearest ancestor dof of dof k (−1: none), the tree of the dofs."""
    for i in range(int(P[0])):
        o = H + R * i
        nvi = int(P[o + 5])
        if nvi == 0:
            continue
        iv = int(P[o + 4])
        pd = -1
        par = int(P[o + 2])
        while par >= 0:
            op = H + R * par
            nvp = int(P[op + 5])
            if nvp > 0:
                pd = int(P[op + 4]) + nvp - 1
                break
            par = int(P[op + 2])
        lam[iv] = pd
        for k in range(1, nvi):
            lam[iv + k] = iv + k - 1


@njit(**IOPTS)
def meet(lam, r, c):
    """The deepest common ancestor-or-self of dofs r and c (−1: none; ancestors come first).
    Used by the block kernels' sparse L⁻¹ L⁻ᵀ (``_crba_block._ltl_lanes``)."""
    while r != c and r >= 0 and c >= 0:
        if r > c:
            r = lam[r]
        else:
            c = lam[c]
    return r if r == c else -1


@njit(**IOPTS)
def ltl_inverse(Hm, n, lam, Li, out, oo):
    """out[oo : oo + n²] ← Hm⁻¹ (both n × n row-major) from Hm = Lᵀ L (L in Hm's lower
    triangle, in place; Li: n² scratch). Returns False when Hm is not positive definite."""
    for k in range(n - 1, -1, -1):
        d = Hm[k * n + k]
        if not d > 0.0:
            return False
        d = np.sqrt(d)
        Hm[k * n + k] = d
        i = lam[k]
        while i >= 0:
            Hm[k * n + i] /= d
            i = lam[i]
        i = lam[k]
        while i >= 0:
            lki = Hm[k * n + i]
            j = i
            while j >= 0:
                Hm[i * n + j] -= lki * Hm[k * n + j]
                j = lam[j]
            i = lam[i]
    # Li = L⁻¹ (lower triangular, same ancestor pattern):
    # Li[k] = (e_k − Σ_j L[k, j] Li[j]) / L[k, k]
    for k in range(n * n):
        Li[k] = 0.0
    for k in range(n):
        j = lam[k]
        while j >= 0:
            lkj = Hm[k * n + j]
            for c in range(j + 1):
                Li[k * n + c] -= lkj * Li[j * n + c]
            j = lam[j]
        Li[k * n + k] += 1.0
        d = 1.0 / Hm[k * n + k]
        for c in range(k + 1):
            Li[k * n + c] *= d
    # Hm = Lᵀ L, so Hm⁻¹ = L⁻¹ L⁻ᵀ = Li Liᵀ
    for r in range(n):
        for c in range(r + 1):
            s = 0.0
            for k in range(c + 1):
                s += Li[r * n + k] * Li[c * n + k]
            out[oo + r * n + c] = s
            out[oo + c * n + r] = s
    return True


# -- single calls ---------------------------------------------------------------------------
@njit(**OPTS)
def crba1(P, q, M):
    """M (nv, nv) at the 1-D q; returns a status code."""
    st = check_q(P, q, 0)
    if st != OK:
        return st
    crba_state(P, P, int(P[3]), q, 0, M.reshape(M.size), 0)
    return OK


@njit(**OPTS)
def _minv_range(P, w, Q, sq, MI, lo, hi):
    nb, nv = int(P[0]), int(P[2])
    hb = WB * nb + WSH
    Hm = w[hb : hb + nv * nv]
    Li = w[hb + nv * nv : hb + 2 * nv * nv]
    lam = np.empty(nv, dtype=np.int64)
    dof_parents(P, lam)
    for k in range(lo, hi):
        st = check_q(P, Q, k * sq)
        if st != OK:
            return st
        crba_state(P, w, 0, Q, k * sq, Hm, 0)
        if not ltl_inverse(Hm, nv, lam, Li, MI, k * nv * nv):
            return NOT_PD
    return OK


@njit(**OPTS)
def minv1(P, q, MI):
    st = check_q(P, q, 0)
    if st != OK:
        return st
    wb = int(P[3])
    return _minv_range(P, P[wb:], q, 0, MI.reshape(MI.size), 0, 1)


# -- batches --------------------------------------------------------------------------------
@njit(**OPTS)
def _crba_range(P, Q, sq, M, lo, hi):
    w = np.empty(WB * int(P[0]) + WSH)
    nv = int(P[2])
    for k in range(lo, hi):
        st = check_q(P, Q, k * sq)
        if st != OK:
            return st
        crba_state(P, w, 0, Q, k * sq, M, k * nv * nv)
    return OK


@njit(**OPTS)
def crba_many(P, Q, sq, M, B, nc):
    return _crba_range(P, Q, sq, M, 0, B)


@njit(**POPTS)
def crba_many_par(P, Q, sq, M, B, nc):
    st = np.zeros(nc, dtype=np.int64)
    for c in prange(nc):
        st[c] = _crba_range(P, Q, sq, M, c * B // nc, (c + 1) * B // nc)
    for c in range(nc):
        if st[c] != OK:
            return st[c]
    return OK


@njit(**OPTS)
def _minv_chunk(P, Q, sq, MI, lo, hi):
    nb, nv = int(P[0]), int(P[2])
    w = np.empty(WB * nb + WSH + 2 * nv * nv)
    return _minv_range(P, w, Q, sq, MI, lo, hi)


@njit(**OPTS)
def minv_many(P, Q, sq, MI, B, nc):
    return _minv_chunk(P, Q, sq, MI, 0, B)


@njit(**POPTS)
def minv_many_par(P, Q, sq, MI, B, nc):
    st = np.zeros(nc, dtype=np.int64)
    for c in prange(nc):
        st[c] = _minv_chunk(P, Q, sq, MI, c * B // nc, (c + 1) * B // nc)
    for c in range(nc):
        if st[c] != OK:
            return st[c]
    return OK
