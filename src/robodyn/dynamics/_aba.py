"""Compiled articulated-body algorithm (forward dynamics) on the packed model vector.

RBDA ch. 7, body coordinates, (linear, angular) order, a_world = (−g, 0):

    pass 1 (i ↑):  v_i = X_iλ v_λ + S_i q̇_i,  c_i = c_J + v_i × S_i q̇_i,
                   I^A_i = I_i,  p^A_i = v_i ×* I_i v_i − f_ext,i
    pass 2 (i ↓):  U_i = I^A_i S_i,  D_i = S_iᵀ U_i + armature,  u_i = τ_i − d_i q̇_i − S_iᵀ p^A_i
                   I^a = I^A_i − U_i D_i⁻¹ U_iᵀ,  p^a = p^A_i + I^a c_i + U_i D_i⁻¹ u_i
                   I^A_λ += X_iλᵀ I^a X_iλ,  p^A_λ += X_iλᵀ p^a
    pass 3 (i ↑):  a'_i = X_iλ a_λ + c_i,  q̈_i = D_i⁻¹ (u_i − U_iᵀ a'_i),  a_i = a'_i + S_i q̈_i

An articulated inertia is kept as its three 3×3 blocks [[A11, A12], [A12ᵀ, A22]] (A11 and
A22 symmetric, 6 floats each; A12 row-major, 9). X_iλᵀ I X_iλ rotates the blocks into the
parent's orientation and then shifts them by p (P = [p]×):
A11' = A11, A12' = A12 − A11 P, A22' = A22 + P A12 + (P A12)ᵀ − P A11 P.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from robodyn.dynamics._crba import axis6
from robodyn.dynamics._rnea import check_inputs
from robodyn.dynamics._spatial import (
    IOPTS,
    K_FREE,
    NOT_PD,
    OK,
    OPTS,
    OVERFLOW,
    POPTS,
    USE_DAMPING,
    USE_FEXT,
    USE_GRAVITY,
    WB,
    H,
    R,
    bad,
    cross_force,
    cross_motion,
    force_to_parent,
    free_lin_axes,
    inertia_mul,
    joint_transform,
    motion_to_child,
    rot_full,
    rot_sym,
    store12,
    world_rotation,
)

# offsets inside a body's workspace block
_V, _CB, _IA, _PA, _U, _DI, _UU, _ACC, _RW = 12, 18, 24, 45, 51, 87, 123, 129, 135


@njit(**IOPTS)
def ia_mul(w, b, x0, x1, x2, x3, x4, x5):
    """I^A x for the articulated inertia at w[b:] (A11 sym 6, A12 9, A22 sym 6)."""
    a = w[b], w[b + 1], w[b + 2], w[b + 3], w[b + 4], w[b + 5]
    c00, c01, c02 = w[b + 6], w[b + 7], w[b + 8]
    c10, c11, c12 = w[b + 9], w[b + 10], w[b + 11]
    c20, c21, c22 = w[b + 12], w[b + 13], w[b + 14]
    d = w[b + 15], w[b + 16], w[b + 17], w[b + 18], w[b + 19], w[b + 20]
    return (a[0] * x0 + a[3] * x1 + a[4] * x2 + c00 * x3 + c01 * x4 + c02 * x5,
            a[3] * x0 + a[1] * x1 + a[5] * x2 + c10 * x3 + c11 * x4 + c12 * x5,
            a[4] * x0 + a[5] * x1 + a[2] * x2 + c20 * x3 + c21 * x4 + c22 * x5,
            c00 * x0 + c10 * x1 + c20 * x2 + d[0] * x3 + d[3] * x4 + d[4] * x5,
            c01 * x0 + c11 * x1 + c21 * x2 + d[3] * x3 + d[1] * x4 + d[5] * x5,
            c02 * x0 + c12 * x1 + c22 * x2 + d[4] * x3 + d[5] * x4 + d[2] * x5)


@njit(**IOPTS)
def ia_sub_outer(w, b, s, u0, u1, u2, u3, u4, u5, z0, z1, z2, z3, z4, z5):
    """I^A at w[b:] −= s u zᵀ in its symmetric part (u zᵀ + z uᵀ)/2 packing (z = u for rank 1)."""
    # A11 (xx, yy, zz, xy, xz, yz)
    w[b] -= s * u0 * z0
    w[b + 1] -= s * u1 * z1
    w[b + 2] -= s * u2 * z2
    w[b + 3] -= s * 0.5 * (u0 * z1 + z0 * u1)
    w[b + 4] -= s * 0.5 * (u0 * z2 + z0 * u2)
    w[b + 5] -= s * 0.5 * (u1 * z2 + z1 * u2)
    # A12[r, c] = (u_lin[r] z_ang[c] + z_lin[r] u_ang[c]) / 2
    ul = (u0, u1, u2)
    zl = (z0, z1, z2)
    ua = (u3, u4, u5)
    za = (z3, z4, z5)
    for r in range(3):
        for c in range(3):
            w[b + 6 + 3 * r + c] -= s * 0.5 * (ul[r] * za[c] + zl[r] * ua[c])
    w[b + 15] -= s * u3 * z3
    w[b + 16] -= s * u4 * z4
    w[b + 17] -= s * u5 * z5
    w[b + 18] -= s * 0.5 * (u3 * z4 + z3 * u4)
    w[b + 19] -= s * 0.5 * (u3 * z5 + z3 * u5)
    w[b + 20] -= s * 0.5 * (u4 * z5 + z4 * u5)


@njit(**IOPTS)
def ia_to_parent(w, b, pb):
    """w[pb:] += Xᵀ I^a X: the articulated inertia at w[b + _IA:] about the parent origin."""
    c00, c01, c02 = w[b], w[b + 1], w[b + 2]
    c10, c11, c12 = w[b + 3], w[b + 4], w[b + 5]
    c20, c21, c22 = w[b + 6], w[b + 7], w[b + 8]
    p0, p1, p2 = w[b + 9], w[b + 10], w[b + 11]
    a = b + _IA
    sxx, syy, szz, sxy, sxz, syz = rot_sym(c00, c01, c02, c10, c11, c12, c20, c21, c22,
                                           w[a], w[a + 1], w[a + 2], w[a + 3], w[a + 4],
                                           w[a + 5])
    b00, b01, b02, b10, b11, b12, b20, b21, b22 = rot_full(
        c00, c01, c02, c10, c11, c12, c20, c21, c22,
        w[a + 6], w[a + 7], w[a + 8], w[a + 9], w[a + 10], w[a + 11], w[a + 12], w[a + 13],
        w[a + 14])
    dxx, dyy, dzz, dxy, dxz, dyz = rot_sym(c00, c01, c02, c10, c11, c12, c20, c21, c22,
                                           w[a + 15], w[a + 16], w[a + 17], w[a + 18],
                                           w[a + 19], w[a + 20])
    # W = A11 P: row r = (row r of A11) × p
    w00, w01, w02 = sxy * p2 - sxz * p1, sxz * p0 - sxx * p2, sxx * p1 - sxy * p0
    w10, w11, w12 = syy * p2 - syz * p1, syz * p0 - sxy * p2, sxy * p1 - syy * p0
    w20, w21, w22 = syz * p2 - szz * p1, szz * p0 - sxz * p2, sxz * p1 - syz * p0
    # Y = P A12: column c = p × A12[:, c]
    y00, y01, y02 = p1 * b20 - p2 * b10, p1 * b21 - p2 * b11, p1 * b22 - p2 * b12
    y10, y11, y12 = p2 * b00 - p0 * b20, p2 * b01 - p0 * b21, p2 * b02 - p0 * b22
    y20, y21, y22 = p0 * b10 - p1 * b00, p0 * b11 - p1 * b01, p0 * b12 - p1 * b02
    # Z = P W (symmetric)
    z00 = p1 * w20 - p2 * w10
    z11 = p2 * w01 - p0 * w21
    z22 = p0 * w12 - p1 * w02
    z01 = p1 * w21 - p2 * w11
    z02 = p1 * w22 - p2 * w12
    z12 = p2 * w02 - p0 * w22
    t = pb + _IA
    w[t] += sxx
    w[t + 1] += syy
    w[t + 2] += szz
    w[t + 3] += sxy
    w[t + 4] += sxz
    w[t + 5] += syz
    w[t + 6] += b00 - w00
    w[t + 7] += b01 - w01
    w[t + 8] += b02 - w02
    w[t + 9] += b10 - w10
    w[t + 10] += b11 - w11
    w[t + 11] += b12 - w12
    w[t + 12] += b20 - w20
    w[t + 13] += b21 - w21
    w[t + 14] += b22 - w22
    w[t + 15] += dxx + 2.0 * y00 - z00
    w[t + 16] += dyy + 2.0 * y11 - z11
    w[t + 17] += dzz + 2.0 * y22 - z22
    w[t + 18] += dxy + y01 + y10 - z01
    w[t + 19] += dxz + y02 + y20 - z02
    w[t + 20] += dyz + y12 + y21 - z12


@njit(**OPTS)
def free_axes(r00, r01, r02, r10, r11, r12, r20, r21, r22, k):
    """Column k of a free joint's S: (row k of R, 0) for k < 3, (0, e_{k−3}) after."""
    if k == 0:
        return r00, r01, r02, 0.0, 0.0, 0.0
    if k == 1:
        return r10, r11, r12, 0.0, 0.0, 0.0
    if k == 2:
        return r20, r21, r22, 0.0, 0.0, 0.0
    if k == 3:
        return 0.0, 0.0, 0.0, 1.0, 0.0, 0.0
    if k == 4:
        return 0.0, 0.0, 0.0, 0.0, 1.0, 0.0
    return 0.0, 0.0, 0.0, 0.0, 0.0, 1.0


@njit(**OPTS)
def aba_state(P, w, wb, q, qo, v, vo, tau, to, fe, fo, qdd, do, mode):
    """One state: q = q[qo:], v = v[vo:], τ = tau[to:], f_ext = fe[fo:] → q̈ in qdd[do:].

    Returns a status code (NOT_PD when a joint's articulated inertia D_i is singular).
    """
    nb = int(P[0])
    use_fext = (mode & USE_FEXT) != 0
    sh = wb + WB * nb  # shared scratch: 36 (6×6 D) + 36 (Cholesky factor)
    # pass 1: velocities, bias accelerations and bias forces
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
        else:
            pb = wb + WB * par + _V
            v0, v1, v2, v3, v4, v5 = motion_to_child(
                c00, c01, c02, c10, c11, c12, c20, c21, c22, p0, p1, p2,
                w[pb], w[pb + 1], w[pb + 2], w[pb + 3], w[pb + 4], w[pb + 5])
        j0 = j1 = j2 = j3 = j4 = j5 = 0.0
        if kind == K_FREE:
            r00, r01, r02, r10, r11, r12, r20, r21, r22 = free_lin_axes(
                P, o, c00, c01, c02, c10, c11, c12, c20, c21, c22)
            k = vo + iv
            u0, u1, u2 = v[k], v[k + 1], v[k + 2]
            j0 = r00 * u0 + r10 * u1 + r20 * u2
            j1 = r01 * u0 + r11 * u1 + r21 * u2
            j2 = r02 * u0 + r12 * u1 + r22 * u2
            j3, j4, j5 = v[k + 3], v[k + 4], v[k + 5]
        elif kind != 0:
            s0, s1, s2, s3, s4, s5 = axis6(P, o, kind)
            qd = v[vo + iv]
            j0, j1, j2, j3, j4, j5 = s0 * qd, s1 * qd, s2 * qd, s3 * qd, s4 * qd, s5 * qd
        v0 += j0
        v1 += j1
        v2 += j2
        v3 += j3
        v4 += j4
        v5 += j5
        y0, y1, y2, y3, y4, y5 = cross_motion(v0, v1, v2, v3, v4, v5, j0, j1, j2, j3, j4, j5)
        if kind == K_FREE:  # c_J = (−ω × v_J,lin, 0)
            y0 -= j4 * j2 - j5 * j1
            y1 -= j5 * j0 - j3 * j2
            y2 -= j3 * j1 - j4 * j0
        w[b + _V], w[b + _V + 1], w[b + _V + 2] = v0, v1, v2
        w[b + _V + 3], w[b + _V + 4], w[b + _V + 5] = v3, v4, v5
        w[b + _CB], w[b + _CB + 1], w[b + _CB + 2] = y0, y1, y2
        w[b + _CB + 3], w[b + _CB + 4], w[b + _CB + 5] = y3, y4, y5
        m, h0, h1, h2 = P[o + 21], P[o + 22], P[o + 23], P[o + 24]
        xx, yy, zz, xy, xz, yz = P[o + 25], P[o + 26], P[o + 27], P[o + 28], P[o + 29], P[o + 30]
        a = b + _IA
        w[a], w[a + 1], w[a + 2], w[a + 3], w[a + 4], w[a + 5] = m, m, m, 0.0, 0.0, 0.0
        w[a + 6], w[a + 7], w[a + 8] = 0.0, h2, -h1  # A12 = −[h]×
        w[a + 9], w[a + 10], w[a + 11] = -h2, 0.0, h0
        w[a + 12], w[a + 13], w[a + 14] = h1, -h0, 0.0
        w[a + 15], w[a + 16], w[a + 17] = xx, yy, zz
        w[a + 18], w[a + 19], w[a + 20] = xy, xz, yz
        y0, y1, y2, y3, y4, y5 = inertia_mul(m, h0, h1, h2, xx, yy, zz, xy, xz, yz,
                                             v0, v1, v2, v3, v4, v5)
        y0, y1, y2, y3, y4, y5 = cross_force(v0, v1, v2, v3, v4, v5, y0, y1, y2, y3, y4, y5)
        if use_fext:
            rb = b + _RW
            world_rotation(w, rb, wb + WB * par + _RW if par >= 0 else -1,
                           c00, c01, c02, c10, c11, c12, c20, c21, c22)
            k = fo + 6 * i
            y0 -= w[rb] * fe[k] + w[rb + 3] * fe[k + 1] + w[rb + 6] * fe[k + 2]
            y1 -= w[rb + 1] * fe[k] + w[rb + 4] * fe[k + 1] + w[rb + 7] * fe[k + 2]
            y2 -= w[rb + 2] * fe[k] + w[rb + 5] * fe[k + 1] + w[rb + 8] * fe[k + 2]
            y3 -= w[rb] * fe[k + 3] + w[rb + 3] * fe[k + 4] + w[rb + 6] * fe[k + 5]
            y4 -= w[rb + 1] * fe[k + 3] + w[rb + 4] * fe[k + 4] + w[rb + 7] * fe[k + 5]
            y5 -= w[rb + 2] * fe[k + 3] + w[rb + 5] * fe[k + 4] + w[rb + 8] * fe[k + 5]
        w[b + _PA], w[b + _PA + 1], w[b + _PA + 2] = y0, y1, y2
        w[b + _PA + 3], w[b + _PA + 4], w[b + _PA + 5] = y3, y4, y5
    # pass 2: articulated inertias and bias forces, leaves to root
    use_d = (mode & USE_DAMPING) != 0
    for i in range(nb - 1, -1, -1):
        o = H + R * i
        kind = int(P[o])
        par = int(P[o + 2])
        iv = int(P[o + 4])
        b = wb + WB * i
        a = b + _IA
        pa = b + _PA
        if kind == K_FREE:
            r00, r01, r02, r10, r11, r12, r20, r21, r22 = free_lin_axes(
                P, o, w[b], w[b + 1], w[b + 2], w[b + 3], w[b + 4], w[b + 5],
                w[b + 6], w[b + 7], w[b + 8])
            for k in range(6):  # U_k = I^A S_k, u_k = τ_k − S_kᵀ p^A
                s0, s1, s2, s3, s4, s5 = free_axes(r00, r01, r02, r10, r11, r12, r20, r21,
                                                   r22, k)
                uk6 = ia_mul(w, a, s0, s1, s2, s3, s4, s5)
                for r in range(6):
                    w[b + _U + 6 * k + r] = uk6[r]
                w[b + _UU + k] = tau[to + iv + k] - (
                    s0 * w[pa] + s1 * w[pa + 1] + s2 * w[pa + 2] + s3 * w[pa + 3]
                    + s4 * w[pa + 4] + s5 * w[pa + 5])
            for r in range(6):  # D = Sᵀ U (symmetric) in the shared scratch
                s0, s1, s2, s3, s4, s5 = free_axes(r00, r01, r02, r10, r11, r12, r20, r21,
                                                   r22, r)
                for k in range(6):
                    uo = b + _U + 6 * k
                    w[sh + 6 * r + k] = (s0 * w[uo] + s1 * w[uo + 1] + s2 * w[uo + 2]
                                         + s3 * w[uo + 3] + s4 * w[uo + 4] + s5 * w[uo + 5])
            if not spd_inverse6(w, sh, w, b + _DI, sh + 36):
                return NOT_PD
            if par < 0:
                continue
            # I^a = I^A − U D⁻¹ Uᵀ, p^a = p^A + I^a c + U D⁻¹ u  (generic, rarely used)
            for r in range(6):
                ur = b + _U + 6 * r
                for k in range(6):
                    uk = b + _U + 6 * k
                    d = w[b + _DI + 6 * r + k]
                    ia_sub_outer(w, a, d, w[ur], w[ur + 1], w[ur + 2], w[ur + 3], w[ur + 4],
                                 w[ur + 5], w[uk], w[uk + 1], w[uk + 2], w[uk + 3],
                                 w[uk + 4], w[uk + 5])
            cb = b + _CB
            yc = ia_mul(w, a, w[cb], w[cb + 1], w[cb + 2], w[cb + 3], w[cb + 4], w[cb + 5])
            for r in range(6):
                w[pa + r] += yc[r]
            for k in range(6):
                s = 0.0
                for r in range(6):
                    s += w[b + _DI + 6 * k + r] * w[b + _UU + r]
                uk = b + _U + 6 * k
                for r in range(6):
                    w[pa + r] += w[uk + r] * s
        else:
            u0 = u1 = u2 = u3 = u4 = u5 = uu = d = 0.0
            if kind == 0:
                if par < 0:
                    continue
            else:
                s0, s1, s2, s3, s4, s5 = axis6(P, o, kind)
                u0, u1, u2, u3, u4, u5 = ia_mul(w, a, s0, s1, s2, s3, s4, s5)
                D = s0 * u0 + s1 * u1 + s2 * u2 + s3 * u3 + s4 * u4 + s5 * u5 + P[o + 31]
                uu = tau[to + iv] - (s0 * w[pa] + s1 * w[pa + 1] + s2 * w[pa + 2]
                                     + s3 * w[pa + 3] + s4 * w[pa + 4] + s5 * w[pa + 5])
                if use_d:
                    uu -= P[o + 32] * v[vo + iv]
                if not D > 0.0:
                    return NOT_PD
                d = 1.0 / D
                w[b + _U], w[b + _U + 1], w[b + _U + 2] = u0, u1, u2
                w[b + _U + 3], w[b + _U + 4], w[b + _U + 5] = u3, u4, u5
                w[b + _DI] = d
                w[b + _UU] = uu
                if par < 0:
                    continue
                ia_sub_outer(w, a, d, u0, u1, u2, u3, u4, u5, u0, u1, u2, u3, u4, u5)
            cb = b + _CB
            y0, y1, y2, y3, y4, y5 = ia_mul(w, a, w[cb], w[cb + 1], w[cb + 2], w[cb + 3],
                                            w[cb + 4], w[cb + 5])
            y0 += w[pa]
            y1 += w[pa + 1]
            y2 += w[pa + 2]
            y3 += w[pa + 3]
            y4 += w[pa + 4]
            y5 += w[pa + 5]
            if kind != 0:
                x = d * uu
                y0 += u0 * x
                y1 += u1 * x
                y2 += u2 * x
                y3 += u3 * x
                y4 += u4 * x
                y5 += u5 * x
            w[pa], w[pa + 1], w[pa + 2], w[pa + 3], w[pa + 4], w[pa + 5] = (
                y0, y1, y2, y3, y4, y5)
        ia_to_parent(w, b, wb + WB * par)
        y0, y1, y2, y3, y4, y5 = force_to_parent(
            w[b], w[b + 1], w[b + 2], w[b + 3], w[b + 4], w[b + 5], w[b + 6], w[b + 7],
            w[b + 8], w[b + 9], w[b + 10], w[b + 11],
            w[pa], w[pa + 1], w[pa + 2], w[pa + 3], w[pa + 4], w[pa + 5])
        pp = wb + WB * par + _PA
        w[pp] += y0
        w[pp + 1] += y1
        w[pp + 2] += y2
        w[pp + 3] += y3
        w[pp + 4] += y4
        w[pp + 5] += y5
    # pass 3: accelerations, root to leaves
    g0 = g1 = g2 = 0.0
    if mode & USE_GRAVITY:
        g0, g1, g2 = -P[4], -P[5], -P[6]
    for i in range(nb):
        o = H + R * i
        kind = int(P[o])
        par = int(P[o + 2])
        iv = int(P[o + 4])
        b = wb + WB * i
        if par < 0:
            x0, x1, x2, x3, x4, x5 = g0, g1, g2, 0.0, 0.0, 0.0
        else:
            pb = wb + WB * par + _ACC
            x0, x1, x2 = w[pb], w[pb + 1], w[pb + 2]
            x3, x4, x5 = w[pb + 3], w[pb + 4], w[pb + 5]
        a0, a1, a2, a3, a4, a5 = motion_to_child(
            w[b], w[b + 1], w[b + 2], w[b + 3], w[b + 4], w[b + 5], w[b + 6], w[b + 7],
            w[b + 8], w[b + 9], w[b + 10], w[b + 11], x0, x1, x2, x3, x4, x5)
        cb = b + _CB
        a0 += w[cb]
        a1 += w[cb + 1]
        a2 += w[cb + 2]
        a3 += w[cb + 3]
        a4 += w[cb + 4]
        a5 += w[cb + 5]
        if kind == K_FREE:
            r00, r01, r02, r10, r11, r12, r20, r21, r22 = free_lin_axes(
                P, o, w[b], w[b + 1], w[b + 2], w[b + 3], w[b + 4], w[b + 5],
                w[b + 6], w[b + 7], w[b + 8])
            for k in range(6):  # T = u − Uᵀ a' into the shared scratch
                uo = b + _U + 6 * k
                w[sh + k] = w[b + _UU + k] - (
                    w[uo] * a0 + w[uo + 1] * a1 + w[uo + 2] * a2 + w[uo + 3] * a3
                    + w[uo + 4] * a4 + w[uo + 5] * a5)
            for r in range(6):
                s = 0.0
                for k in range(6):
                    s += w[b + _DI + 6 * r + k] * w[sh + k]
                qdd[do + iv + r] = s
                s0, s1, s2, s3, s4, s5 = free_axes(r00, r01, r02, r10, r11, r12, r20, r21,
                                                   r22, r)
                a0 += s0 * s
                a1 += s1 * s
                a2 += s2 * s
                a3 += s3 * s
                a4 += s4 * s
                a5 += s5 * s
        elif kind != 0:
            uo = b + _U
            x = w[b + _DI] * (w[b + _UU] - (w[uo] * a0 + w[uo + 1] * a1 + w[uo + 2] * a2
                                            + w[uo + 3] * a3 + w[uo + 4] * a4 + w[uo + 5] * a5))
            qdd[do + iv] = x
            s0, s1, s2, s3, s4, s5 = axis6(P, o, kind)
            a0 += s0 * x
            a1 += s1 * x
            a2 += s2 * x
            a3 += s3 * x
            a4 += s4 * x
            a5 += s5 * x
        pb = b + _ACC
        w[pb], w[pb + 1], w[pb + 2], w[pb + 3], w[pb + 4], w[pb + 5] = a0, a1, a2, a3, a4, a5
    return OK


@njit(**IOPTS)
def spd_inverse6(D, do, out, oo, lo):
    """out[oo:] (6×6) = D[do:]⁻¹ (6×6 row-major, symmetric positive definite) by Cholesky,
    the factor in out-adjacent scratch D[lo : lo + 36]. False when D is not positive definite."""
    n = 6
    for j in range(n):
        s = D[do + 7 * j]
        for k in range(j):
            s -= D[lo + 6 * j + k] ** 2
        if not s > 0.0:
            return False
        ljj = np.sqrt(s)
        D[lo + 7 * j] = ljj
        for r in range(j + 1, n):
            s = D[do + 6 * r + j]
            for k in range(j):
                s -= D[lo + 6 * r + k] * D[lo + 6 * j + k]
            D[lo + 6 * r + j] = s / ljj
    for c in range(n):  # solve L Lᵀ x = e_c column by column
        for r in range(n):
            s = 1.0 if r == c else 0.0
            for k in range(r):
                s -= D[lo + 6 * r + k] * out[oo + 6 * k + c]
            out[oo + 6 * r + c] = s / D[lo + 7 * r]
        for r in range(n - 1, -1, -1):
            s = out[oo + 6 * r + c]
            for k in range(r + 1, n):
                s -= D[lo + 6 * k + r] * out[oo + 6 * k + c]
            out[oo + 6 * r + c] = s / D[lo + 7 * r]
    return True


# -- single calls and batches ---------------------------------------------------------------
@njit(**OPTS)
def aba1(P, q, v, tau, qdd, mode):
    st = check_inputs(P, q, 0, v, 0, tau, 0, q, 0, mode)
    if st != OK:
        return st
    st = aba_state(P, P, int(P[3]), q, 0, v, 0, tau, 0, q, 0, qdd, 0, mode)
    return OVERFLOW if st == OK and bad(qdd, 0, int(P[2])) else st


@njit(**OPTS)
def _aba_range(P, Q, sq, V, sv, T, st_, FE, sf, QDD, mode, lo, hi):
    w = np.empty(WB * int(P[0]) + 96)
    nv = int(P[2])
    for k in range(lo, hi):
        st = check_inputs(P, Q, k * sq, V, k * sv, T, k * st_, FE, k * sf, mode)
        if st != OK:
            return st
        st = aba_state(P, w, 0, Q, k * sq, V, k * sv, T, k * st_, FE, k * sf, QDD, k * nv,
                       mode)
        if st != OK:
            return st
    return OK


@njit(**OPTS)
def aba_many(P, Q, sq, V, sv, T, st_, FE, sf, QDD, mode, B, nc):
    return _aba_range(P, Q, sq, V, sv, T, st_, FE, sf, QDD, mode, 0, B)


@njit(**POPTS)
def aba_many_par(P, Q, sq, V, sv, T, st_, FE, sf, QDD, mode, B, nc):
    st = np.zeros(nc, dtype=np.int64)
    for c in prange(nc):
        st[c] = _aba_range(P, Q, sq, V, sv, T, st_, FE, sf, QDD, mode,
                           c * B // nc, (c + 1) * B // nc)
    for c in range(nc):
        if st[c] != OK:
            return st[c]
    return OK
