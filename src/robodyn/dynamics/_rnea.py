"""Compiled recursive Newton-Euler (inverse dynamics) kernels on the packed model vector.

Body-coordinate formulation (Featherstone, RBDA ch. 5) with (linear, angular) spatial
vectors. Forward pass, i = 0 … nb−1 (a_world = (−g, 0) adds gravity):

    v_i = X_iλ v_λ + S_i q̇_i
    a_i = X_iλ a_λ + S_i q̈_i + c_J + v_i × (S_i q̇_i)
    f_i = I_i a_i + v_i ×* I_i v_i − f_ext,i

backward pass, i = nb−1 … 0:  τ_i = S_iᵀ f_i (+ armature q̈_i + damping q̇_i),
f_λ += X_iλᵀ f_i. For the free joint c_J = (−ω × (S_lin ṙ), 0), the derivative of
the body-frame image of the world-frame linear velocity u_lin. Gravity alone
(g(q)) has no angular accelerations and no velocities: its own, shorter kernel.

Single-call kernels take 1-D arrays of any layout; batch kernels take flat
C-contiguous arrays with a per-input stride (0: the same row for every state).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from robodyn.dynamics._spatial import (
    BAD_A,
    BAD_FEXT,
    BAD_V,
    IOPTS,
    K_FREE,
    K_PRI,
    K_REV,
    K_RX,
    K_RY,
    K_RZ,
    OK,
    OPTS,
    OVERFLOW,
    POPTS,
    USE_A,
    USE_DAMPING,
    USE_FEXT,
    USE_GRAVITY,
    USE_V,
    WB,
    WORLD_OUT,
    H,
    R,
    bad,
    check_q,
    cross_force,
    cross_motion,
    force_to_parent,
    free_lin_axes,
    inertia_mul,
    joint_transform,
    motion_to_child,
    store12,
    world_rotation,
)


@njit(**OPTS)
def rnea_state(P, w, wb, q, qo, v, vo, a, ao, fe, fo, tau, to, W, wo, mode):
    """One state: τ → tau[to:], and the joint wrenches → W[wo:] when ``wo >= 0``.

    q = q[qo:], v = v[vo:], a = a[ao:], f_ext = fe[fo:] (nb × 6, world coordinates at the
    body origins); the workspace is w[wb:]. Per body: C, p (12), v (6), a (6), f (6), C_Ii (9).
    """
    nb = int(P[0])
    use_v = (mode & USE_V) != 0
    use_a = (mode & USE_A) != 0
    use_fext = (mode & USE_FEXT) != 0
    need_rw = use_fext or (wo >= 0 and (mode & WORLD_OUT) != 0)
    g0 = g1 = g2 = 0.0
    if mode & USE_GRAVITY:
        g0, g1, g2 = -P[4], -P[5], -P[6]
    for i in range(nb):
        o = H + R * i
        kind = int(P[o])
        par = int(P[o + 2])
        iv = int(P[o + 4])
        c00, c01, c02, c10, c11, c12, c20, c21, c22, p0, p1, p2 = joint_transform(
            P, o, kind, q, qo + int(P[o + 3]))
        b = wb + WB * i
        store12(w, b, c00, c01, c02, c10, c11, c12, c20, c21, c22, p0, p1, p2)
        if par < 0:
            v0 = v1 = v2 = v3 = v4 = v5 = 0.0
            a0, a1, a2, a3, a4, a5 = motion_to_child(
                c00, c01, c02, c10, c11, c12, c20, c21, c22, p0, p1, p2,
                g0, g1, g2, 0.0, 0.0, 0.0)
        else:
            pb = wb + WB * par
            if use_v:
                v0, v1, v2, v3, v4, v5 = motion_to_child(
                    c00, c01, c02, c10, c11, c12, c20, c21, c22, p0, p1, p2,
                    w[pb + 12], w[pb + 13], w[pb + 14], w[pb + 15], w[pb + 16], w[pb + 17])
            else:
                v0 = v1 = v2 = v3 = v4 = v5 = 0.0
            a0, a1, a2, a3, a4, a5 = motion_to_child(
                c00, c01, c02, c10, c11, c12, c20, c21, c22, p0, p1, p2,
                w[pb + 18], w[pb + 19], w[pb + 20], w[pb + 21], w[pb + 22], w[pb + 23])
        # joint velocity and acceleration terms
        if kind == K_RZ or kind == K_RX or kind == K_RY or kind == K_REV:
            if kind == K_RZ:
                n0, n1, n2 = 0.0, 0.0, P[o + 1]
            elif kind == K_RX:
                n0, n1, n2 = P[o + 1], 0.0, 0.0
            elif kind == K_RY:
                n0, n1, n2 = 0.0, P[o + 1], 0.0
            else:
                n0, n1, n2 = P[o + 18], P[o + 19], P[o + 20]
            if use_v:
                qd = v[vo + iv]
                x0, x1, x2 = n0 * qd, n1 * qd, n2 * qd
                v3 += x0
                v4 += x1
                v5 += x2
                # a += v × (0, x) = (v_lin × x, ω × x)
                a0 += v1 * x2 - v2 * x1
                a1 += v2 * x0 - v0 * x2
                a2 += v0 * x1 - v1 * x0
                a3 += v4 * x2 - v5 * x1
                a4 += v5 * x0 - v3 * x2
                a5 += v3 * x1 - v4 * x0
            if use_a:
                qdd = a[ao + iv]
                a3 += n0 * qdd
                a4 += n1 * qdd
                a5 += n2 * qdd
        elif kind == K_PRI:
            n0, n1, n2 = P[o + 18], P[o + 19], P[o + 20]
            if use_v:
                qd = v[vo + iv]
                x0, x1, x2 = n0 * qd, n1 * qd, n2 * qd
                v0 += x0
                v1 += x1
                v2 += x2
                a0 += v4 * x2 - v5 * x1  # v × (x, 0) = (ω × x, 0)
                a1 += v5 * x0 - v3 * x2
                a2 += v3 * x1 - v4 * x0
            if use_a:
                qdd = a[ao + iv]
                a0 += n0 * qdd
                a1 += n1 * qdd
                a2 += n2 * qdd
        elif kind == K_FREE:
            r00, r01, r02, r10, r11, r12, r20, r21, r22 = free_lin_axes(
                P, o, c00, c01, c02, c10, c11, c12, c20, c21, c22)
            if use_v:
                k = vo + iv
                u0, u1, u2 = v[k], v[k + 1], v[k + 2]
                j0 = r00 * u0 + r10 * u1 + r20 * u2  # Rᵀ u_lin
                j1 = r01 * u0 + r11 * u1 + r21 * u2
                j2 = r02 * u0 + r12 * u1 + r22 * u2
                j3, j4, j5 = v[k + 3], v[k + 4], v[k + 5]
                v0 += j0
                v1 += j1
                v2 += j2
                v3 += j3
                v4 += j4
                v5 += j5
                y0, y1, y2, y3, y4, y5 = cross_motion(v0, v1, v2, v3, v4, v5,
                                                      j0, j1, j2, j3, j4, j5)
                a0 += y0 - (j4 * j2 - j5 * j1)  # c_J = (−ω × v_J,lin, 0)
                a1 += y1 - (j5 * j0 - j3 * j2)
                a2 += y2 - (j3 * j1 - j4 * j0)
                a3 += y3
                a4 += y4
                a5 += y5
            if use_a:
                k = ao + iv
                u0, u1, u2 = a[k], a[k + 1], a[k + 2]
                a0 += r00 * u0 + r10 * u1 + r20 * u2
                a1 += r01 * u0 + r11 * u1 + r21 * u2
                a2 += r02 * u0 + r12 * u1 + r22 * u2
                a3 += a[k + 3]
                a4 += a[k + 4]
                a5 += a[k + 5]
        # f = I a + v ×* I v
        m, h0, h1, h2 = P[o + 21], P[o + 22], P[o + 23], P[o + 24]
        xx, yy, zz, xy, xz, yz = P[o + 25], P[o + 26], P[o + 27], P[o + 28], P[o + 29], P[o + 30]
        f0, f1, f2, f3, f4, f5 = inertia_mul(m, h0, h1, h2, xx, yy, zz, xy, xz, yz,
                                             a0, a1, a2, a3, a4, a5)
        if use_v:
            y0, y1, y2, y3, y4, y5 = inertia_mul(m, h0, h1, h2, xx, yy, zz, xy, xz, yz,
                                                 v0, v1, v2, v3, v4, v5)
            y0, y1, y2, y3, y4, y5 = cross_force(v0, v1, v2, v3, v4, v5,
                                                 y0, y1, y2, y3, y4, y5)
            f0 += y0
            f1 += y1
            f2 += y2
            f3 += y3
            f4 += y4
            f5 += y5
        if need_rw:
            world_rotation(w, b + 30, wb + WB * par + 30 if par >= 0 else -1,
                           c00, c01, c02, c10, c11, c12, c20, c21, c22)
        if use_fext:  # world-aligned wrench at the body origin → body coordinates
            rb = b + 30
            k = fo + 6 * i
            for c in range(3):
                f0c = w[rb + c] * fe[k] + w[rb + 3 + c] * fe[k + 1] + w[rb + 6 + c] * fe[k + 2]
                n0c = (w[rb + c] * fe[k + 3] + w[rb + 3 + c] * fe[k + 4]
                       + w[rb + 6 + c] * fe[k + 5])
                if c == 0:
                    f0 -= f0c
                    f3 -= n0c
                elif c == 1:
                    f1 -= f0c
                    f4 -= n0c
                else:
                    f2 -= f0c
                    f5 -= n0c
        w[b + 12], w[b + 13], w[b + 14], w[b + 15], w[b + 16], w[b + 17] = v0, v1, v2, v3, v4, v5
        w[b + 18], w[b + 19], w[b + 20], w[b + 21], w[b + 22], w[b + 23] = a0, a1, a2, a3, a4, a5
        w[b + 24], w[b + 25], w[b + 26], w[b + 27], w[b + 28], w[b + 29] = f0, f1, f2, f3, f4, f5
    # backward pass
    use_d = use_v and (mode & USE_DAMPING) != 0
    for i in range(nb - 1, -1, -1):
        o = H + R * i
        kind = int(P[o])
        par = int(P[o + 2])
        iv = int(P[o + 4])
        b = wb + WB * i
        f0, f1, f2 = w[b + 24], w[b + 25], w[b + 26]
        f3, f4, f5 = w[b + 27], w[b + 28], w[b + 29]
        if kind != 0:
            t = to + iv
            if kind == K_RZ:
                tau[t] = P[o + 1] * f5
            elif kind == K_RX:
                tau[t] = P[o + 1] * f3
            elif kind == K_RY:
                tau[t] = P[o + 1] * f4
            elif kind == K_REV:
                tau[t] = P[o + 18] * f3 + P[o + 19] * f4 + P[o + 20] * f5
            elif kind == K_PRI:
                tau[t] = P[o + 18] * f0 + P[o + 19] * f1 + P[o + 20] * f2
            if kind != K_FREE:
                if use_a:
                    tau[t] += P[o + 31] * a[ao + iv]
                if use_d:
                    tau[t] += P[o + 32] * v[vo + iv]
            else:
                r00, r01, r02, r10, r11, r12, r20, r21, r22 = free_lin_axes(
                    P, o, w[b], w[b + 1], w[b + 2], w[b + 3], w[b + 4], w[b + 5],
                    w[b + 6], w[b + 7], w[b + 8])
                tau[t] = r00 * f0 + r01 * f1 + r02 * f2  # S_linᵀ f = R f
                tau[t + 1] = r10 * f0 + r11 * f1 + r12 * f2
                tau[t + 2] = r20 * f0 + r21 * f1 + r22 * f2
                tau[t + 3], tau[t + 4], tau[t + 5] = f3, f4, f5
        if par >= 0:
            y0, y1, y2, y3, y4, y5 = force_to_parent(
                w[b], w[b + 1], w[b + 2], w[b + 3], w[b + 4], w[b + 5], w[b + 6], w[b + 7],
                w[b + 8], w[b + 9], w[b + 10], w[b + 11], f0, f1, f2, f3, f4, f5)
            pb = wb + WB * par + 24
            w[pb] += y0
            w[pb + 1] += y1
            w[pb + 2] += y2
            w[pb + 3] += y3
            w[pb + 4] += y4
            w[pb + 5] += y5
    if wo >= 0:
        world = (mode & WORLD_OUT) != 0
        for i in range(nb):
            b = wb + WB * i
            k = wo + 6 * i
            if world:
                rb = b + 30
                for r in range(3):
                    W[k + r] = (w[rb + 3 * r] * w[b + 24] + w[rb + 3 * r + 1] * w[b + 25]
                                + w[rb + 3 * r + 2] * w[b + 26])
                    W[k + 3 + r] = (w[rb + 3 * r] * w[b + 27] + w[rb + 3 * r + 1] * w[b + 28]
                                    + w[rb + 3 * r + 2] * w[b + 29])
            else:
                for r in range(6):
                    W[k + r] = w[b + 24 + r]


@njit(**OPTS)
def gravity_state(P, w, wb, q, qo, tau, to):
    """g(q) → tau[to:]: the RNEA with v = 0, q̈ = 0 (linear accelerations only).

    Per body: C, p (12), a_lin (3), f (6) in the workspace.
    """
    nb = int(P[0])
    for i in range(nb):
        o = H + R * i
        kind = int(P[o])
        par = int(P[o + 2])
        c00, c01, c02, c10, c11, c12, c20, c21, c22, p0, p1, p2 = joint_transform(
            P, o, kind, q, qo + int(P[o + 3]))
        b = wb + WB * i
        store12(w, b, c00, c01, c02, c10, c11, c12, c20, c21, c22, p0, p1, p2)
        if par < 0:
            u0, u1, u2 = -P[4], -P[5], -P[6]
        else:
            pb = wb + WB * par
            u0, u1, u2 = w[pb + 12], w[pb + 13], w[pb + 14]
        a0 = c00 * u0 + c10 * u1 + c20 * u2
        a1 = c01 * u0 + c11 * u1 + c21 * u2
        a2 = c02 * u0 + c12 * u1 + c22 * u2
        m, h0, h1, h2 = P[o + 21], P[o + 22], P[o + 23], P[o + 24]
        w[b + 12], w[b + 13], w[b + 14] = a0, a1, a2
        w[b + 15], w[b + 16], w[b + 17] = m * a0, m * a1, m * a2
        w[b + 18], w[b + 19], w[b + 20] = h1 * a2 - h2 * a1, h2 * a0 - h0 * a2, h0 * a1 - h1 * a0
    for i in range(nb - 1, -1, -1):
        o = H + R * i
        kind = int(P[o])
        par = int(P[o + 2])
        b = wb + WB * i
        f0, f1, f2 = w[b + 15], w[b + 16], w[b + 17]
        f3, f4, f5 = w[b + 18], w[b + 19], w[b + 20]
        if kind != 0:
            t = to + int(P[o + 4])
            if kind == K_RZ:
                tau[t] = P[o + 1] * f5
            elif kind == K_RX:
                tau[t] = P[o + 1] * f3
            elif kind == K_RY:
                tau[t] = P[o + 1] * f4
            elif kind == K_REV:
                tau[t] = P[o + 18] * f3 + P[o + 19] * f4 + P[o + 20] * f5
            elif kind == K_PRI:
                tau[t] = P[o + 18] * f0 + P[o + 19] * f1 + P[o + 20] * f2
            else:
                r00, r01, r02, r10, r11, r12, r20, r21, r22 = free_lin_axes(
                    P, o, w[b], w[b + 1], w[b + 2], w[b + 3], w[b + 4], w[b + 5],
                    w[b + 6], w[b + 7], w[b + 8])
                tau[t] = r00 * f0 + r01 * f1 + r02 * f2
                tau[t + 1] = r10 * f0 + r11 * f1 + r12 * f2
                tau[t + 2] = r20 * f0 + r21 * f1 + r22 * f2
                tau[t + 3], tau[t + 4], tau[t + 5] = f3, f4, f5
        if par >= 0:
            y0, y1, y2, y3, y4, y5 = force_to_parent(
                w[b], w[b + 1], w[b + 2], w[b + 3], w[b + 4], w[b + 5], w[b + 6], w[b + 7],
                w[b + 8], w[b + 9], w[b + 10], w[b + 11], f0, f1, f2, f3, f4, f5)
            pb = wb + WB * par + 15
            w[pb] += y0
            w[pb + 1] += y1
            w[pb + 2] += y2
            w[pb + 3] += y3
            w[pb + 4] += y4
            w[pb + 5] += y5


@njit(**IOPTS)
def check_inputs(P, q, qo, v, vo, a, ao, fe, fo, mode):
    st = check_q(P, q, qo)
    if st != OK:
        return st
    nv = int(P[2])
    if mode & USE_V and bad(v, vo, nv):
        return BAD_V
    if mode & USE_A and bad(a, ao, nv):
        return BAD_A
    if mode & USE_FEXT and bad(fe, fo, 6 * int(P[0])):
        return BAD_FEXT
    return OK


# -- single calls (1-D q, v, a of any layout; the workspace is P's scratch) -----------------
@njit(**OPTS)
def rnea1(P, q, v, a, tau, mode):
    """τ of one state without external wrenches; returns a status code (0 = fine)."""
    st = check_inputs(P, q, 0, v, 0, a, 0, q, 0, mode)
    if st != OK:
        return st
    rnea_state(P, P, int(P[3]), q, 0, v, 0, a, 0, q, 0, tau, 0, tau, -1, mode)
    return OVERFLOW if bad(tau, 0, int(P[2])) else OK


@njit(**OPTS)
def gravity1(P, q, tau):
    st = check_q(P, q, 0)
    if st != OK:
        return st
    gravity_state(P, P, int(P[3]), q, 0, tau, 0)
    return OK


# -- batches: flat C arrays, strides sq, sv, sa, sf per state (0: broadcast) ---------------
@njit(**OPTS)
def _rnea_range(P, Q, sq, V, sv, A, sa, FE, sf, TAU, W, sw, mode, lo, hi):
    w = np.empty(WB * int(P[0]) + 16)
    nv = int(P[2])
    for k in range(lo, hi):
        st = check_inputs(P, Q, k * sq, V, k * sv, A, k * sa, FE, k * sf, mode)
        if st != OK:
            return st
        rnea_state(P, w, 0, Q, k * sq, V, k * sv, A, k * sa, FE, k * sf, TAU, k * nv,
                   W, k * sw if sw > 0 else -1, mode)
    return OK


@njit(**OPTS)
def rnea_many(P, Q, sq, V, sv, A, sa, FE, sf, TAU, W, sw, mode, B, nc):
    """B states serially (nc is ignored); W (B × nb × 6) is filled when sw > 0."""
    return _rnea_range(P, Q, sq, V, sv, A, sa, FE, sf, TAU, W, sw, mode, 0, B)


@njit(**POPTS)
def rnea_many_par(P, Q, sq, V, sv, A, sa, FE, sf, TAU, W, sw, mode, B, nc):
    """B states in nc chunks over the threads."""
    st = np.zeros(nc, dtype=np.int64)
    for c in prange(nc):
        st[c] = _rnea_range(P, Q, sq, V, sv, A, sa, FE, sf, TAU, W, sw, mode,
                            c * B // nc, (c + 1) * B // nc)
    for c in range(nc):
        if st[c] != OK:
            return st[c]
    return OK


@njit(**OPTS)
def _gravity_range(P, Q, sq, TAU, lo, hi):
    w = np.empty(WB * int(P[0]) + 16)
    nv = int(P[2])
    for k in range(lo, hi):
        st = check_q(P, Q, k * sq)
        if st != OK:
            return st
        gravity_state(P, w, 0, Q, k * sq, TAU, k * nv)
    return OK


@njit(**OPTS)
def gravity_many(P, Q, sq, TAU, B, nc):
    return _gravity_range(P, Q, sq, TAU, 0, B)


@njit(**POPTS)
def gravity_many_par(P, Q, sq, TAU, B, nc):
    st = np.zeros(nc, dtype=np.int64)
    for c in prange(nc):
        st[c] = _gravity_range(P, Q, sq, TAU, c * B // nc, (c + 1) * B // nc)
    for c in range(nc):
        if st[c] != OK:
            return st[c]
    return OK
