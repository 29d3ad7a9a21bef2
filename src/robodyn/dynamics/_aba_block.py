"""Structure-of-arrays ABA (forward dynamics of a batch), SOA states at a time.

The layout of ``_blocks``: per body rows C, p (12), v (6; the acceleration a in pass 3),
the bias acceleration c (6), the articulated inertia I^A (21: A11 sym 6, A12 9, A22 sym 6),
p^A (6), U = I^A S (6), D⁻¹ and u (1 each) × SOA lanes; row block ``nb`` is the world
(a = (−g, 0)). The three passes of ``_aba.aba_state`` run body after body, each step a
loop over the block's states:

    pass 1 (i ↑):  v_i = X_iλ v_λ + S_i q̇_i,  c_i = v_i × S_i q̇_i,  p^A_i = v_i ×* I_i v_i
    pass 2 (i ↓):  U_i = I^A_i S_i,  D_i = S_iᵀ U_i + armature,  u_i = τ_i − d_i q̇_i − S_iᵀ p^A_i
                   I^A_λ += X_iλᵀ (I^A_i − U_i D_i⁻¹ U_iᵀ) X_iλ,
                   p^A_λ += X_iλᵀ (p^A_i + I^a_i c_i + U_i D_i⁻¹ u_i)
    pass 3 (i ↑):  a'_i = X_iλ a_λ + c_i,  q̈_i = D_i⁻¹ (u_i − U_iᵀ a'_i),  a_i = a'_i + S_i q̈_i

A floating base (a free joint at the root, the only one the kernel takes: otherwise it
returns ``PER_STATE``) keeps its 6 × 6 U, D⁻¹ (a Cholesky inverse in lanes) and u in rows
of their own. Each lane does exactly the arithmetic of ``aba_state`` (the same scalar
helpers in the same order, no fast-math), so a batch equals the loop of single calls bit
for bit. A block whose inputs fail the lane test, or in which some D_i is not positive,
is redone state by state by the per-state kernel (which returns the first failing
state's status). External wrenches take the per-state kernels.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from robodyn.dynamics._aba import _aba_range
from robodyn.dynamics._blocks import SOA, _gather, _nonfinite, _scatter, _suspect, _transforms
from robodyn.dynamics._crba import axis6
from robodyn.dynamics._spatial import (
    IOPTS,
    K_FREE,
    OK,
    OPTS,
    USE_DAMPING,
    USE_GRAVITY,
    H,
    R,
    cross_force,
    cross_motion,
    force_to_parent,
    inertia_mul,
    lin_axes,
    motion_to_child,
    rot_full,
    rot_sym,
)

PER_STATE = -1
"""Returned by :func:`aba_block` for a model it does not handle (use the per-state kernel)."""
NA = 59  # rows per body
_V, _CB, _IA, _PA, _U, _DI, _UU = 12, 18, 24, 45, 51, 57, 58
# rows of the floating base: U (6 × 6, column k at 6 k), D⁻¹ (36), u (6), D (36), L (36),
# S (6 × 6, column k at 6 k)
_FU, _FDI, _FUU, _FD, _FL, _FS = 0, 36, 72, 78, 114, 150
NF = 186


@njit(**OPTS)
def _ia_mul(a0, a1, a2, a3, a4, a5, c00, c01, c02, c10, c11, c12, c20, c21, c22,
            d0, d1, d2, d3, d4, d5, x0, x1, x2, x3, x4, x5):
    """_aba.ia_mul on scalars (A11 = a, A12 = c, A22 = d)."""
    return (a0 * x0 + a3 * x1 + a4 * x2 + c00 * x3 + c01 * x4 + c02 * x5,
            a3 * x0 + a1 * x1 + a5 * x2 + c10 * x3 + c11 * x4 + c12 * x5,
            a4 * x0 + a5 * x1 + a2 * x2 + c20 * x3 + c21 * x4 + c22 * x5,
            c00 * x0 + c10 * x1 + c20 * x2 + d0 * x3 + d3 * x4 + d4 * x5,
            c01 * x0 + c11 * x1 + c21 * x2 + d3 * x3 + d1 * x4 + d5 * x5,
            c02 * x0 + c12 * x1 + c22 * x2 + d4 * x3 + d5 * x4 + d2 * x5)


@njit(**IOPTS)
def _ia_mul_rows(W, a, b, x0, x1, x2, x3, x4, x5):
    """I^A x for the articulated inertia at rows a … a + 20 of lane b."""
    return _ia_mul(W[a, b], W[a + 1, b], W[a + 2, b], W[a + 3, b], W[a + 4, b], W[a + 5, b],
                   W[a + 6, b], W[a + 7, b], W[a + 8, b], W[a + 9, b], W[a + 10, b],
                   W[a + 11, b], W[a + 12, b], W[a + 13, b], W[a + 14, b], W[a + 15, b],
                   W[a + 16, b], W[a + 17, b], W[a + 18, b], W[a + 19, b], W[a + 20, b],
                   x0, x1, x2, x3, x4, x5)


@njit(**IOPTS)
def _fetch(cb, W, pb, G):
    """G[0:6] = the parent's rows pb + _V … pb + _V + 5 (one small loop per row: a loop
    that reads another body's rows at a run-time distance stays scalar)."""
    for k in range(6):
        for b in range(cb):
            G[k, b] = W[pb + _V + k, b]


@njit(**IOPTS)
def _axis(P, o, kind):
    """S of the record (zero for a fixed joint)."""
    if kind == 0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    return axis6(P, o, kind)


@njit(**IOPTS)
def _inertia_init(P, o, cb, W, wb):
    """I^A_i = I_i and p^A_i = v_i ×* I_i v_i."""
    m, h0, h1, h2 = P[o + 21], P[o + 22], P[o + 23], P[o + 24]
    xx, yy, zz, xy, xz, yz = P[o + 25], P[o + 26], P[o + 27], P[o + 28], P[o + 29], P[o + 30]
    nh0, nh1, nh2 = -h0, -h1, -h2
    a = wb + _IA
    for b in range(cb):
        W[a, b], W[a + 1, b], W[a + 2, b] = m, m, m
        W[a + 3, b], W[a + 4, b], W[a + 5, b] = 0.0, 0.0, 0.0
        W[a + 6, b], W[a + 7, b], W[a + 8, b] = 0.0, h2, nh1  # A12 = −[h]×
        W[a + 9, b], W[a + 10, b], W[a + 11, b] = nh2, 0.0, h0
        W[a + 12, b], W[a + 13, b], W[a + 14, b] = h1, nh0, 0.0
        W[a + 15, b], W[a + 16, b], W[a + 17, b] = xx, yy, zz
        W[a + 18, b], W[a + 19, b], W[a + 20, b] = xy, xz, yz
    for b in range(cb):
        v0, v1, v2 = W[wb + _V, b], W[wb + _V + 1, b], W[wb + _V + 2, b]
        v3, v4, v5 = W[wb + _V + 3, b], W[wb + _V + 4, b], W[wb + _V + 5, b]
        y0, y1, y2, y3, y4, y5 = inertia_mul(m, h0, h1, h2, xx, yy, zz, xy, xz, yz,
                                             v0, v1, v2, v3, v4, v5)
        y0, y1, y2, y3, y4, y5 = cross_force(v0, v1, v2, v3, v4, v5, y0, y1, y2, y3, y4, y5)
        W[wb + _PA, b], W[wb + _PA + 1, b], W[wb + _PA + 2, b] = y0, y1, y2
        W[wb + _PA + 3, b], W[wb + _PA + 4, b], W[wb + _PA + 5, b] = y3, y4, y5


@njit(**IOPTS)
def _p1_dof(P, o, kind, root, iv, cb, W, wb, pb, Vs, G):
    """Pass 1 of a body with a 1-dof or fixed joint (iv: a zero row of Vs when fixed)."""
    s0, s1, s2, s3, s4, s5 = _axis(P, o, kind)
    _fetch(cb, W, pb, G)
    for b in range(cb):
        v0, v1, v2, v3, v4, v5 = motion_to_child(
            W[wb, b], W[wb + 1, b], W[wb + 2, b], W[wb + 3, b], W[wb + 4, b], W[wb + 5, b],
            W[wb + 6, b], W[wb + 7, b], W[wb + 8, b], W[wb + 9, b], W[wb + 10, b],
            W[wb + 11, b], G[0, b], G[1, b], G[2, b], G[3, b], G[4, b], G[5, b])
        if root:
            v0 = v1 = v2 = v3 = v4 = v5 = 0.0
        qd = Vs[iv, b]
        j0, j1, j2, j3, j4, j5 = s0 * qd, s1 * qd, s2 * qd, s3 * qd, s4 * qd, s5 * qd
        v0 += j0
        v1 += j1
        v2 += j2
        v3 += j3
        v4 += j4
        v5 += j5
        y0, y1, y2, y3, y4, y5 = cross_motion(v0, v1, v2, v3, v4, v5, j0, j1, j2, j3, j4, j5)
        W[wb + _V, b], W[wb + _V + 1, b], W[wb + _V + 2, b] = v0, v1, v2
        W[wb + _V + 3, b], W[wb + _V + 4, b], W[wb + _V + 5, b] = v3, v4, v5
        W[wb + _CB, b], W[wb + _CB + 1, b], W[wb + _CB + 2, b] = y0, y1, y2
        W[wb + _CB + 3, b], W[wb + _CB + 4, b], W[wb + _CB + 5, b] = y3, y4, y5
    _inertia_init(P, o, cb, W, wb)


@njit(**IOPTS)
def _p1_free(P, o, iv, cb, W, wb, Vs, F):
    """Pass 1 of the floating base (the root): v = S q̇, c = (−ω × v_J,lin, 0) + v × S q̇;
    S (columns (row k of R, 0), then (0, e_k)) into F."""
    e00, e01, e02 = P[o + 6], P[o + 7], P[o + 8]
    e10, e11, e12, e20, e21, e22 = P[o + 9], P[o + 10], P[o + 11], P[o + 12], P[o + 13], \
        P[o + 14]
    for b in range(cb):
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = lin_axes(
            e00, e01, e02, e10, e11, e12, e20, e21, e22,
            W[wb, b], W[wb + 1, b], W[wb + 2, b], W[wb + 3, b], W[wb + 4, b], W[wb + 5, b],
            W[wb + 6, b], W[wb + 7, b], W[wb + 8, b])
        F[_FS, b], F[_FS + 1, b], F[_FS + 2, b] = r00, r01, r02
        F[_FS + 6, b], F[_FS + 7, b], F[_FS + 8, b] = r10, r11, r12
        F[_FS + 12, b], F[_FS + 13, b], F[_FS + 14, b] = r20, r21, r22
        u0, u1, u2 = Vs[iv, b], Vs[iv + 1, b], Vs[iv + 2, b]
        j0 = r00 * u0 + r10 * u1 + r20 * u2
        j1 = r01 * u0 + r11 * u1 + r21 * u2
        j2 = r02 * u0 + r12 * u1 + r22 * u2
        j3, j4, j5 = Vs[iv + 3, b], Vs[iv + 4, b], Vs[iv + 5, b]
        v0 = v1 = v2 = v3 = v4 = v5 = 0.0
        v0 += j0
        v1 += j1
        v2 += j2
        v3 += j3
        v4 += j4
        v5 += j5
        y0, y1, y2, y3, y4, y5 = cross_motion(v0, v1, v2, v3, v4, v5, j0, j1, j2, j3, j4, j5)
        y0 -= j4 * j2 - j5 * j1
        y1 -= j5 * j0 - j3 * j2
        y2 -= j3 * j1 - j4 * j0
        W[wb + _V, b], W[wb + _V + 1, b], W[wb + _V + 2, b] = v0, v1, v2
        W[wb + _V + 3, b], W[wb + _V + 4, b], W[wb + _V + 5, b] = v3, v4, v5
        W[wb + _CB, b], W[wb + _CB + 1, b], W[wb + _CB + 2, b] = y0, y1, y2
        W[wb + _CB + 3, b], W[wb + _CB + 4, b], W[wb + _CB + 5, b] = y3, y4, y5
    for k in range(3):
        for r in range(3):
            for b in range(cb):
                F[_FS + 6 * k + 3 + r, b] = 0.0
                F[_FS + 6 * (k + 3) + r, b] = 0.0
                F[_FS + 6 * (k + 3) + 3 + r, b] = 1.0 if k == r else 0.0
    _inertia_init(P, o, cb, W, wb)


@njit(**IOPTS)
def _p2_dof(P, o, kind, root, iv, cb, W, wb, Ts, Vs, use_d, SC):
    """Pass 2 of a body with a 1-dof joint up to p^a (SC[0] += 1 where D is not > 0)."""
    s0, s1, s2, s3, s4, s5 = axis6(P, o, kind)
    arm, dmp = P[o + 31], P[o + 32]
    a, pa = wb + _IA, wb + _PA
    for b in range(cb):
        u0, u1, u2, u3, u4, u5 = _ia_mul_rows(W, a, b, s0, s1, s2, s3, s4, s5)
        D = s0 * u0 + s1 * u1 + s2 * u2 + s3 * u3 + s4 * u4 + s5 * u5 + arm
        uu = Ts[iv, b] - (s0 * W[pa, b] + s1 * W[pa + 1, b] + s2 * W[pa + 2, b]
                          + s3 * W[pa + 3, b] + s4 * W[pa + 4, b] + s5 * W[pa + 5, b])
        ud = uu - dmp * Vs[iv, b]
        if use_d:
            uu = ud
        SC[0, b] += 0.0 if D > 0.0 else 1.0
        W[wb + _U, b], W[wb + _U + 1, b], W[wb + _U + 2, b] = u0, u1, u2
        W[wb + _U + 3, b], W[wb + _U + 4, b], W[wb + _U + 5, b] = u3, u4, u5
        W[wb + _DI, b] = 1.0 / D
        W[wb + _UU, b] = uu
    if root:
        return
    for b in range(cb):  # I^a = I^A − d U Uᵀ (_aba.ia_sub_outer with z = u)
        s = W[wb + _DI, b]
        u0, u1, u2 = W[wb + _U, b], W[wb + _U + 1, b], W[wb + _U + 2, b]
        u3, u4, u5 = W[wb + _U + 3, b], W[wb + _U + 4, b], W[wb + _U + 5, b]
        W[a, b] -= s * u0 * u0
        W[a + 1, b] -= s * u1 * u1
        W[a + 2, b] -= s * u2 * u2
        W[a + 3, b] -= s * 0.5 * (u0 * u1 + u0 * u1)
        W[a + 4, b] -= s * 0.5 * (u0 * u2 + u0 * u2)
        W[a + 5, b] -= s * 0.5 * (u1 * u2 + u1 * u2)
        W[a + 6, b] -= s * 0.5 * (u0 * u3 + u0 * u3)
        W[a + 7, b] -= s * 0.5 * (u0 * u4 + u0 * u4)
        W[a + 8, b] -= s * 0.5 * (u0 * u5 + u0 * u5)
        W[a + 9, b] -= s * 0.5 * (u1 * u3 + u1 * u3)
        W[a + 10, b] -= s * 0.5 * (u1 * u4 + u1 * u4)
        W[a + 11, b] -= s * 0.5 * (u1 * u5 + u1 * u5)
        W[a + 12, b] -= s * 0.5 * (u2 * u3 + u2 * u3)
        W[a + 13, b] -= s * 0.5 * (u2 * u4 + u2 * u4)
        W[a + 14, b] -= s * 0.5 * (u2 * u5 + u2 * u5)
        W[a + 15, b] -= s * u3 * u3
        W[a + 16, b] -= s * u4 * u4
        W[a + 17, b] -= s * u5 * u5
        W[a + 18, b] -= s * 0.5 * (u3 * u4 + u3 * u4)
        W[a + 19, b] -= s * 0.5 * (u3 * u5 + u3 * u5)
        W[a + 20, b] -= s * 0.5 * (u4 * u5 + u4 * u5)
    for b in range(cb):  # p^a = p^A + I^a c + U d u
        cb0 = wb + _CB
        y0, y1, y2, y3, y4, y5 = _ia_mul_rows(W, a, b, W[cb0, b], W[cb0 + 1, b],
                                              W[cb0 + 2, b], W[cb0 + 3, b], W[cb0 + 4, b],
                                              W[cb0 + 5, b])
        y0 += W[pa, b]
        y1 += W[pa + 1, b]
        y2 += W[pa + 2, b]
        y3 += W[pa + 3, b]
        y4 += W[pa + 4, b]
        y5 += W[pa + 5, b]
        x = W[wb + _DI, b] * W[wb + _UU, b]
        y0 += W[wb + _U, b] * x
        y1 += W[wb + _U + 1, b] * x
        y2 += W[wb + _U + 2, b] * x
        y3 += W[wb + _U + 3, b] * x
        y4 += W[wb + _U + 4, b] * x
        y5 += W[wb + _U + 5, b] * x
        W[pa, b], W[pa + 1, b], W[pa + 2, b] = y0, y1, y2
        W[pa + 3, b], W[pa + 4, b], W[pa + 5, b] = y3, y4, y5


@njit(**IOPTS)
def _p2_fixed(cb, W, wb):
    """Pass 2 of a body with a fixed joint (not the root): p^a = p^A + I^A c."""
    a, pa, cb0 = wb + _IA, wb + _PA, wb + _CB
    for b in range(cb):
        y0, y1, y2, y3, y4, y5 = _ia_mul_rows(W, a, b, W[cb0, b], W[cb0 + 1, b],
                                              W[cb0 + 2, b], W[cb0 + 3, b], W[cb0 + 4, b],
                                              W[cb0 + 5, b])
        y0 += W[pa, b]
        y1 += W[pa + 1, b]
        y2 += W[pa + 2, b]
        y3 += W[pa + 3, b]
        y4 += W[pa + 4, b]
        y5 += W[pa + 5, b]
        W[pa, b], W[pa + 1, b], W[pa + 2, b] = y0, y1, y2
        W[pa + 3, b], W[pa + 4, b], W[pa + 5, b] = y3, y4, y5


@njit(**IOPTS)
def _ia_to_parent(cb, W, wb, pb, G):
    """_aba.ia_to_parent in lanes: I^A at rows pb + _IA += Xᵀ I^a X, then p^A likewise
    (the increments go to G first, then row by row into the parent's rows)."""
    a = wb + _IA
    for b in range(cb):
        c00, c01, c02 = W[wb, b], W[wb + 1, b], W[wb + 2, b]
        c10, c11, c12 = W[wb + 3, b], W[wb + 4, b], W[wb + 5, b]
        c20, c21, c22 = W[wb + 6, b], W[wb + 7, b], W[wb + 8, b]
        p0, p1, p2 = W[wb + 9, b], W[wb + 10, b], W[wb + 11, b]
        sxx, syy, szz, sxy, sxz, syz = rot_sym(
            c00, c01, c02, c10, c11, c12, c20, c21, c22,
            W[a, b], W[a + 1, b], W[a + 2, b], W[a + 3, b], W[a + 4, b], W[a + 5, b])
        b00, b01, b02, b10, b11, b12, b20, b21, b22 = rot_full(
            c00, c01, c02, c10, c11, c12, c20, c21, c22,
            W[a + 6, b], W[a + 7, b], W[a + 8, b], W[a + 9, b], W[a + 10, b], W[a + 11, b],
            W[a + 12, b], W[a + 13, b], W[a + 14, b])
        dxx, dyy, dzz, dxy, dxz, dyz = rot_sym(
            c00, c01, c02, c10, c11, c12, c20, c21, c22,
            W[a + 15, b], W[a + 16, b], W[a + 17, b], W[a + 18, b], W[a + 19, b],
            W[a + 20, b])
        w00, w01, w02 = sxy * p2 - sxz * p1, sxz * p0 - sxx * p2, sxx * p1 - sxy * p0
        w10, w11, w12 = syy * p2 - syz * p1, syz * p0 - sxy * p2, sxy * p1 - syy * p0
        w20, w21, w22 = syz * p2 - szz * p1, szz * p0 - sxz * p2, sxz * p1 - syz * p0
        y00, y01, y02 = p1 * b20 - p2 * b10, p1 * b21 - p2 * b11, p1 * b22 - p2 * b12
        y10, y11, y12 = p2 * b00 - p0 * b20, p2 * b01 - p0 * b21, p2 * b02 - p0 * b22
        y20, y21, y22 = p0 * b10 - p1 * b00, p0 * b11 - p1 * b01, p0 * b12 - p1 * b02
        z00 = p1 * w20 - p2 * w10
        z11 = p2 * w01 - p0 * w21
        z22 = p0 * w12 - p1 * w02
        z01 = p1 * w21 - p2 * w11
        z02 = p1 * w22 - p2 * w12
        z12 = p2 * w02 - p0 * w22
        G[0, b] = sxx
        G[1, b] = syy
        G[2, b] = szz
        G[3, b] = sxy
        G[4, b] = sxz
        G[5, b] = syz
        G[6, b] = b00 - w00
        G[7, b] = b01 - w01
        G[8, b] = b02 - w02
        G[9, b] = b10 - w10
        G[10, b] = b11 - w11
        G[11, b] = b12 - w12
        G[12, b] = b20 - w20
        G[13, b] = b21 - w21
        G[14, b] = b22 - w22
        G[15, b] = dxx + 2.0 * y00 - z00
        G[16, b] = dyy + 2.0 * y11 - z11
        G[17, b] = dzz + 2.0 * y22 - z22
        G[18, b] = dxy + y01 + y10 - z01
        G[19, b] = dxz + y02 + y20 - z02
        G[20, b] = dyz + y12 + y21 - z12
    pa, pp = wb + _PA, pb + _PA
    for b in range(cb):
        y0, y1, y2, y3, y4, y5 = force_to_parent(
            W[wb, b], W[wb + 1, b], W[wb + 2, b], W[wb + 3, b], W[wb + 4, b], W[wb + 5, b],
            W[wb + 6, b], W[wb + 7, b], W[wb + 8, b], W[wb + 9, b], W[wb + 10, b],
            W[wb + 11, b], W[pa, b], W[pa + 1, b], W[pa + 2, b], W[pa + 3, b],
            W[pa + 4, b], W[pa + 5, b])
        G[21, b], G[22, b], G[23, b], G[24, b], G[25, b], G[26, b] = y0, y1, y2, y3, y4, y5
    for k in range(21):
        for b in range(cb):
            W[pb + _IA + k, b] += G[k, b]
    for k in range(6):
        for b in range(cb):
            W[pp + k, b] += G[21 + k, b]


@njit(**IOPTS)
def _free_s(F, b, k):
    """Column k of the free joint's S in lane b."""
    o = _FS + 6 * k
    return F[o, b], F[o + 1, b], F[o + 2, b], F[o + 3, b], F[o + 4, b], F[o + 5, b]


@njit(**IOPTS)
def _p2_free_col(k, iv, cb, W, wb, Ts, F):
    """U_k = I^A S_k and u_k = τ_k − S_kᵀ p^A of the floating base."""
    a, pa, uo = wb + _IA, wb + _PA, _FU + 6 * k
    for b in range(cb):
        s0, s1, s2, s3, s4, s5 = _free_s(F, b, k)
        y0, y1, y2, y3, y4, y5 = _ia_mul_rows(W, a, b, s0, s1, s2, s3, s4, s5)
        F[uo, b], F[uo + 1, b], F[uo + 2, b] = y0, y1, y2
        F[uo + 3, b], F[uo + 4, b], F[uo + 5, b] = y3, y4, y5
        F[_FUU + k, b] = Ts[iv + k, b] - (
            s0 * W[pa, b] + s1 * W[pa + 1, b] + s2 * W[pa + 2, b] + s3 * W[pa + 3, b]
            + s4 * W[pa + 4, b] + s5 * W[pa + 5, b])


@njit(**IOPTS)
def _p2_free_d(r, cb, F):
    """Row r of D = Sᵀ U."""
    for k in range(6):
        uo = _FU + 6 * k
        for b in range(cb):
            s0, s1, s2, s3, s4, s5 = _free_s(F, b, r)
            F[_FD + 6 * r + k, b] = (s0 * F[uo, b] + s1 * F[uo + 1, b] + s2 * F[uo + 2, b]
                                     + s3 * F[uo + 3, b] + s4 * F[uo + 4, b]
                                     + s5 * F[uo + 5, b])


@njit(**IOPTS)
def _spd_inverse6(cb, F, SC):
    """_aba.spd_inverse6 in lanes: F[_FDI] = F[_FD]⁻¹, the factor in F[_FL]; SC[0] += 1
    in a lane where D is not positive definite."""
    for j in range(6):
        for b in range(cb):
            SC[1, b] = F[_FD + 7 * j, b]
        for k in range(j):
            for b in range(cb):
                SC[1, b] -= F[_FL + 6 * j + k, b] ** 2
        for b in range(cb):
            s = SC[1, b]
            SC[0, b] += 0.0 if s > 0.0 else 1.0
            F[_FL + 7 * j, b] = np.sqrt(s)
        for r in range(j + 1, 6):
            for b in range(cb):
                SC[1, b] = F[_FD + 6 * r + j, b]
            for k in range(j):
                for b in range(cb):
                    SC[1, b] -= F[_FL + 6 * r + k, b] * F[_FL + 6 * j + k, b]
            for b in range(cb):
                F[_FL + 6 * r + j, b] = SC[1, b] / F[_FL + 7 * j, b]
    for c in range(6):
        for r in range(6):
            for b in range(cb):
                SC[1, b] = 1.0 if r == c else 0.0
            for k in range(r):
                for b in range(cb):
                    SC[1, b] -= F[_FL + 6 * r + k, b] * F[_FDI + 6 * k + c, b]
            for b in range(cb):
                F[_FDI + 6 * r + c, b] = SC[1, b] / F[_FL + 7 * r, b]
        for r in range(5, -1, -1):
            for b in range(cb):
                SC[1, b] = F[_FDI + 6 * r + c, b]
            for k in range(r + 1, 6):
                for b in range(cb):
                    SC[1, b] -= F[_FL + 6 * k + r, b] * F[_FDI + 6 * k + c, b]
            for b in range(cb):
                F[_FDI + 6 * r + c, b] = SC[1, b] / F[_FL + 7 * r, b]


@njit(**IOPTS)
def _p3_dof(P, o, kind, iv, cb, W, wb, pb, QDs, G):
    """Pass 3 of a body with a 1-dof (q̈ into QDs) or fixed joint (kind 0)."""
    s0, s1, s2, s3, s4, s5 = _axis(P, o, kind)
    _fetch(cb, W, pb, G)
    for b in range(cb):
        a0, a1, a2, a3, a4, a5 = motion_to_child(
            W[wb, b], W[wb + 1, b], W[wb + 2, b], W[wb + 3, b], W[wb + 4, b], W[wb + 5, b],
            W[wb + 6, b], W[wb + 7, b], W[wb + 8, b], W[wb + 9, b], W[wb + 10, b],
            W[wb + 11, b], G[0, b], G[1, b], G[2, b], G[3, b], G[4, b], G[5, b])
        a0 += W[wb + _CB, b]
        a1 += W[wb + _CB + 1, b]
        a2 += W[wb + _CB + 2, b]
        a3 += W[wb + _CB + 3, b]
        a4 += W[wb + _CB + 4, b]
        a5 += W[wb + _CB + 5, b]
        if kind != 0:
            uo = wb + _U
            x = W[wb + _DI, b] * (W[wb + _UU, b] - (
                W[uo, b] * a0 + W[uo + 1, b] * a1 + W[uo + 2, b] * a2 + W[uo + 3, b] * a3
                + W[uo + 4, b] * a4 + W[uo + 5, b] * a5))
            QDs[iv, b] = x
            a0 += s0 * x
            a1 += s1 * x
            a2 += s2 * x
            a3 += s3 * x
            a4 += s4 * x
            a5 += s5 * x
        W[wb + _V, b], W[wb + _V + 1, b], W[wb + _V + 2, b] = a0, a1, a2
        W[wb + _V + 3, b], W[wb + _V + 4, b], W[wb + _V + 5, b] = a3, a4, a5


@njit(**IOPTS)
def _p3_free(iv, cb, W, wb, pb, QDs, F, SC, G):
    """Pass 3 of the floating base: q̈ = D⁻¹ (u − Uᵀ a'), a = a' + S q̈."""
    _fetch(cb, W, pb, G)
    for b in range(cb):
        a0, a1, a2, a3, a4, a5 = motion_to_child(
            W[wb, b], W[wb + 1, b], W[wb + 2, b], W[wb + 3, b], W[wb + 4, b], W[wb + 5, b],
            W[wb + 6, b], W[wb + 7, b], W[wb + 8, b], W[wb + 9, b], W[wb + 10, b],
            W[wb + 11, b], G[0, b], G[1, b], G[2, b], G[3, b], G[4, b], G[5, b])
        a0 += W[wb + _CB, b]
        a1 += W[wb + _CB + 1, b]
        a2 += W[wb + _CB + 2, b]
        a3 += W[wb + _CB + 3, b]
        a4 += W[wb + _CB + 4, b]
        a5 += W[wb + _CB + 5, b]
        W[wb + _V, b], W[wb + _V + 1, b], W[wb + _V + 2, b] = a0, a1, a2
        W[wb + _V + 3, b], W[wb + _V + 4, b], W[wb + _V + 5, b] = a3, a4, a5
        for k in range(6):  # T = u − Uᵀ a' into D's rows (no longer needed)
            uo = _FU + 6 * k
            F[_FD + k, b] = F[_FUU + k, b] - (
                F[uo, b] * a0 + F[uo + 1, b] * a1 + F[uo + 2, b] * a2 + F[uo + 3, b] * a3
                + F[uo + 4, b] * a4 + F[uo + 5, b] * a5)
    for r in range(6):
        for b in range(cb):
            SC[1, b] = 0.0
        for k in range(6):
            for b in range(cb):
                SC[1, b] += F[_FDI + 6 * r + k, b] * F[_FD + k, b]
        for b in range(cb):
            QDs[iv + r, b] = SC[1, b]
    for r in range(6):
        for b in range(cb):
            s0, s1, s2, s3, s4, s5 = _free_s(F, b, r)
            s = QDs[iv + r, b]
            W[wb + _V, b] += s0 * s
            W[wb + _V + 1, b] += s1 * s
            W[wb + _V + 2, b] += s2 * s
            W[wb + _V + 3, b] += s3 * s
            W[wb + _V + 4, b] += s4 * s
            W[wb + _V + 5, b] += s5 * s


@njit(**IOPTS)
def _handled(P):
    """True if the only free joint (if any) is at the root."""
    nfree = 0
    for i in range(int(P[0])):
        o = H + R * i
        if P[o] == K_FREE:
            nfree += 1
            if P[o + 2] >= 0:
                return False
    return nfree <= 1


@njit(**OPTS)
def aba_block(P, Q, sq, V, sv, T, st_, FE, sf, QDD, mode, B):
    """aba_many without external wrenches, SOA states at a time; returns the first failing
    state's status (0 = fine), or PER_STATE for a model it does not handle."""
    nb, nq, nv = int(P[0]), int(P[1]), int(P[2])
    if not _handled(P):
        return PER_STATE
    use_d = (mode & USE_DAMPING) != 0
    W = np.empty((NA * (nb + 1), SOA))
    F = np.empty((NF, SOA))
    Qs = np.empty((max(nq, 1), SOA))
    Vs = np.zeros((nv + 1, SOA))  # row nv: the zero velocity of fixed joints
    Ts = np.zeros((max(nv, 1), SOA))
    QDs = np.empty((max(nv, 1), SOA))
    SC = np.empty((2, SOA))
    G = np.empty((27, SOA))
    g0 = g1 = g2 = 0.0
    if mode & USE_GRAVITY:
        g0, g1, g2 = -P[4], -P[5], -P[6]
    ww = NA * nb  # the world's rows
    for b in range(SOA):
        for r in range(_V, _CB):
            W[ww + r, b] = 0.0
        W[ww + _V, b], W[ww + _V + 1, b], W[ww + _V + 2, b] = g0, g1, g2
    for n0 in range(0, B, SOA):
        cb = min(SOA, B - n0)
        _gather(Q, sq, nq, n0, cb, Qs)
        _gather(V, sv, nv, n0, cb, Vs)
        _gather(T, st_, nv, n0, cb, Ts)
        if (_suspect(P, Qs, nq, cb, SC) or _nonfinite(Vs, nv, cb, SC)
                or _nonfinite(Ts, nv, cb, SC)):
            st = _aba_range(P, Q, sq, V, sv, T, st_, FE, sf, QDD, mode, n0, n0 + cb)
            if st != OK:
                return st
            continue
        _transforms(P, Qs, cb, W, NA, SC)
        # pass 1: v_λ of the root is the world's a row, but the root takes v = 0
        for i in range(nb):
            o = H + R * i
            kind = int(P[o])
            par = int(P[o + 2])
            iv = int(P[o + 4]) if kind != 0 else nv
            wb, pb = NA * i, NA * (par if par >= 0 else nb)
            if kind == K_FREE:
                _p1_free(P, o, iv, cb, W, wb, Vs, F)
            else:
                _p1_dof(P, o, kind, par < 0, iv, cb, W, wb, pb, Vs, G)
        # pass 2
        for b in range(cb):
            SC[0, b] = 0.0
        for i in range(nb - 1, -1, -1):
            o = H + R * i
            kind = int(P[o])
            par = int(P[o + 2])
            iv = int(P[o + 4])
            wb = NA * i
            if kind == K_FREE:
                for k in range(6):
                    _p2_free_col(k, iv, cb, W, wb, Ts, F)
                for r in range(6):
                    _p2_free_d(r, cb, F)
                _spd_inverse6(cb, F, SC)
                continue  # the root
            if kind == 0:
                if par < 0:
                    continue
                _p2_fixed(cb, W, wb)
            else:
                _p2_dof(P, o, kind, par < 0, iv, cb, W, wb, Ts, Vs, use_d, SC)
                if par < 0:
                    continue
            _ia_to_parent(cb, W, wb, NA * par, G)
        t = 0.0
        for b in range(cb):
            t += SC[0, b]
        if t != 0.0:  # some D_i not positive definite: the per-state kernel says where
            st = _aba_range(P, Q, sq, V, sv, T, st_, FE, sf, QDD, mode, n0, n0 + cb)
            if st != OK:
                return st
            continue
        # pass 3
        for i in range(nb):
            o = H + R * i
            kind = int(P[o])
            par = int(P[o + 2])
            iv = int(P[o + 4])
            wb, pb = NA * i, NA * (par if par >= 0 else nb)
            if kind == K_FREE:
                _p3_free(iv, cb, W, wb, pb, QDs, F, SC, G)
            else:
                _p3_dof(P, o, kind, iv, cb, W, wb, pb, QDs, G)
        _scatter(QDs, nv, n0, cb, QDD)
    return OK
