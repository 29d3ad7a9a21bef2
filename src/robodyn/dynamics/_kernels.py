"""Joint-agnostic RNEA, CRBA and ABA on the named layout (:mod:`robodyn.model.joints`).

MJX-style: the joint interface gives X_λi, S_i and c_J once per body and state (``jcalc``,
``jbias``); the algorithms are then plain loops over bodies and their dofs that never
look at a joint's kind (Featherstone, RBDA ch. 5–7, body coordinates, spatial vectors
(linear, angular)). Row 0 of every array is the world, at rest with a_0 = (−g, 0), so
gravity needs no special case. With X = X_iλ (motion, parent → child):

RNEA   v_i = X v_λ + S q̇,  a_i = X a_λ + S q̈ + c_J + v_i × S q̇,  f_i = I_i a_i + v_i ×* I_i v_i;
       τ_i = S_iᵀ f_i + armature q̈ + damping q̇,  f_λ += Xᵀ f_i  (i = nb … 1)
CRBA   I^c_λ += Xᵀ I^c_i X;  F = I^c_i S_i,  M_ii = S_iᵀ F,  M_ji = S_jᵀ (X_j…ᵀ F) up the tree
ABA    U = I^A S, D = Sᵀ U + armature, u = τ − damping q̇ − Sᵀ p^A;
       I^A_λ += Xᵀ (I^A − U D⁻¹ Uᵀ) X,  p^A_λ += Xᵀ (p^A + I^a c + U D⁻¹ u);
       a' = X a_λ + c,  q̈ = D⁻¹ (u − Uᵀ a'),  a_i = a' + S q̈

Rigid-body inertias about the body origin are (m, h = m c, Θ_O) — 10 numbers; composite
inertias stay rigid-body inertias (CRBA); articulated ones are full 6 × 6 (ABA).
"""

from __future__ import annotations

from numba import njit

from robodyn.model.joints._joint import (
    IOPTS,
    OPTS,
    joint_biases,
    joint_transforms,
    s_mul,
    st_mul,
)
from robodyn.model.joints.layout import (
    D_I,
    D_NR,
    F_ARM,
    F_DAMP,
    F_GRAVITY,
    F_MASS,
    I_IV,
    I_NV,
    I_PARENT,
    NOT_PD,
    OK,
    W_A,
    W_C,
    W_CJ,
    W_DI,
    W_F,
    W_IA,
    W_P,
    W_PA,
    W_S,
    W_TMP,
    W_TMP2,
    W_U,
    W_UU,
    W_V,
    W_VJ,
)


# -- spatial algebra on workspace rows ------------------------------------------------------
@njit(**IOPTS)
def motion_in(ws, i, par, sc, dc):
    """ws[i, dc:] = X_iλ ws[par, sc:]: ω_i = Cᵀ ω_λ, v_i = Cᵀ (v_λ + ω_λ × p)."""
    w0, w1, w2 = ws[par, sc + 3], ws[par, sc + 4], ws[par, sc + 5]
    p0, p1, p2 = ws[i, W_P], ws[i, W_P + 1], ws[i, W_P + 2]
    l0 = ws[par, sc] + w1 * p2 - w2 * p1
    l1 = ws[par, sc + 1] + w2 * p0 - w0 * p2
    l2 = ws[par, sc + 2] + w0 * p1 - w1 * p0
    for r in range(3):
        c0, c1, c2 = ws[i, W_C + r], ws[i, W_C + 3 + r], ws[i, W_C + 6 + r]
        ws[i, dc + r] = c0 * l0 + c1 * l1 + c2 * l2
        ws[i, dc + 3 + r] = c0 * w0 + c1 * w1 + c2 * w2


@njit(**IOPTS)
def force_out(ws, i, sc, tgt, trow, dc):
    """tgt[trow, dc:] += X_iλᵀ ws[i, sc:]: f_λ = C f, n_λ = C n + p × C f."""
    p0, p1, p2 = ws[i, W_P], ws[i, W_P + 1], ws[i, W_P + 2]
    f0, f1, f2 = ws[i, sc], ws[i, sc + 1], ws[i, sc + 2]
    n0, n1, n2 = ws[i, sc + 3], ws[i, sc + 4], ws[i, sc + 5]
    g0 = ws[i, W_C] * f0 + ws[i, W_C + 1] * f1 + ws[i, W_C + 2] * f2
    g1 = ws[i, W_C + 3] * f0 + ws[i, W_C + 4] * f1 + ws[i, W_C + 5] * f2
    g2 = ws[i, W_C + 6] * f0 + ws[i, W_C + 7] * f1 + ws[i, W_C + 8] * f2
    tgt[trow, dc] += g0
    tgt[trow, dc + 1] += g1
    tgt[trow, dc + 2] += g2
    tgt[trow, dc + 3] += (ws[i, W_C] * n0 + ws[i, W_C + 1] * n1 + ws[i, W_C + 2] * n2
                          + p1 * g2 - p2 * g1)
    tgt[trow, dc + 4] += (ws[i, W_C + 3] * n0 + ws[i, W_C + 4] * n1 + ws[i, W_C + 5] * n2
                          + p2 * g0 - p0 * g2)
    tgt[trow, dc + 5] += (ws[i, W_C + 6] * n0 + ws[i, W_C + 7] * n1 + ws[i, W_C + 8] * n2
                          + p0 * g1 - p1 * g0)


@njit(**IOPTS)
def force_up(ws, i, c):
    """ws[i, c:] ← X_iλᵀ ws[i, c:] in place (a force seen from the parent's frame)."""
    for k in range(6):
        ws[i, W_TMP + k] = 0.0
    force_out(ws, i, c, ws, i, W_TMP)
    for k in range(6):
        ws[i, c + k] = ws[i, W_TMP + k]


@njit(**IOPTS)
def inertia_mul(A, r, o, ws, i, sc, dc):
    """ws[i, dc:] = I ws[i, sc:], I = (m, h, Θ_O) at A[r, o:o+10]: f = m a − h × α,
    n = h × a + Θ_O α."""
    m = A[r, o]
    h0, h1, h2 = A[r, o + 1], A[r, o + 2], A[r, o + 3]
    xx, yy, zz, xy, xz, yz = A[r, o + 4], A[r, o + 5], A[r, o + 6], A[r, o + 7], \
        A[r, o + 8], A[r, o + 9]
    a0, a1, a2 = ws[i, sc], ws[i, sc + 1], ws[i, sc + 2]
    b0, b1, b2 = ws[i, sc + 3], ws[i, sc + 4], ws[i, sc + 5]
    ws[i, dc] = m * a0 - (h1 * b2 - h2 * b1)
    ws[i, dc + 1] = m * a1 - (h2 * b0 - h0 * b2)
    ws[i, dc + 2] = m * a2 - (h0 * b1 - h1 * b0)
    ws[i, dc + 3] = h1 * a2 - h2 * a1 + xx * b0 + xy * b1 + xz * b2
    ws[i, dc + 4] = h2 * a0 - h0 * a2 + xy * b0 + yy * b1 + yz * b2
    ws[i, dc + 5] = h0 * a1 - h1 * a0 + xz * b0 + yz * b1 + zz * b2


@njit(**IOPTS)
def cross_motion_add(ws, i, vc, mc, dc):
    """ws[i, dc:] += v × m = (ω × m_lin + v_lin × m_ang, ω × m_ang), v = ws[i, vc:]."""
    v0, v1, v2, w0, w1, w2 = ws[i, vc], ws[i, vc + 1], ws[i, vc + 2], ws[i, vc + 3], \
        ws[i, vc + 4], ws[i, vc + 5]
    m0, m1, m2, n0, n1, n2 = ws[i, mc], ws[i, mc + 1], ws[i, mc + 2], ws[i, mc + 3], \
        ws[i, mc + 4], ws[i, mc + 5]
    ws[i, dc] += w1 * m2 - w2 * m1 + v1 * n2 - v2 * n1
    ws[i, dc + 1] += w2 * m0 - w0 * m2 + v2 * n0 - v0 * n2
    ws[i, dc + 2] += w0 * m1 - w1 * m0 + v0 * n1 - v1 * n0
    ws[i, dc + 3] += w1 * n2 - w2 * n1
    ws[i, dc + 4] += w2 * n0 - w0 * n2
    ws[i, dc + 5] += w0 * n1 - w1 * n0


@njit(**IOPTS)
def cross_force_add(ws, i, vc, fc, dc):
    """ws[i, dc:] += v ×* f = (ω × f, v_lin × f + ω × n), v = ws[i, vc:], f = ws[i, fc:]."""
    v0, v1, v2, w0, w1, w2 = ws[i, vc], ws[i, vc + 1], ws[i, vc + 2], ws[i, vc + 3], \
        ws[i, vc + 4], ws[i, vc + 5]
    f0, f1, f2, n0, n1, n2 = ws[i, fc], ws[i, fc + 1], ws[i, fc + 2], ws[i, fc + 3], \
        ws[i, fc + 4], ws[i, fc + 5]
    ws[i, dc] += w1 * f2 - w2 * f1
    ws[i, dc + 1] += w2 * f0 - w0 * f2
    ws[i, dc + 2] += w0 * f1 - w1 * f0
    ws[i, dc + 3] += v1 * f2 - v2 * f1 + w1 * n2 - w2 * n1
    ws[i, dc + 4] += v2 * f0 - v0 * f2 + w2 * n0 - w0 * n2
    ws[i, dc + 5] += v0 * f1 - v1 * f0 + w0 * n1 - w1 * n0


@njit(**IOPTS)
def world_at_rest(mf, ws):
    """World row: v_0 = 0, a_0 = (−g, 0)."""
    for k in range(6):
        ws[0, W_V + k] = 0.0
        ws[0, W_A + k] = 0.0
    for k in range(3):
        ws[0, W_A + k] = -mf[0, F_GRAVITY + k]


@njit(**OPTS)
def joint_pass(d, q, v):
    """X_λi, S_i, v_i, S q̇, and c = c_J + v_i × S_i q̇ (→ W_CJ) of every body."""
    mi, mf, ws = d, d, d
    world_at_rest(mf, ws)
    st = joint_transforms(d, q, True, -1)
    if st != OK:
        return st
    st = joint_biases(d, v)
    if st != OK:
        return st
    for i in range(1, int(mi[0, D_NR])):
        motion_in(ws, i, int(mi[i, D_I + I_PARENT]), W_V, W_V)
        s_mul(mi, ws, i, v, ws, W_VJ)
        for k in range(6):
            ws[i, W_V + k] += ws[i, W_VJ + k]
        cross_motion_add(ws, i, W_V, W_VJ, W_CJ)
    return OK


# -- RNEA ------------------------------------------------------------------------------------
@njit(**OPTS)
def rnea(d, q, v, a, tau):
    """τ = M(q) q̈ + b(q, q̇) + g(q) (+ armature q̈ + damping q̇) → tau (nv,)."""
    mi, mf, ws = d, d, d
    st = joint_pass(d, q, v)
    if st != OK:
        return st
    nr = int(mi[0, D_NR])
    for i in range(1, nr):
        motion_in(ws, i, int(mi[i, D_I + I_PARENT]), W_A, W_A)
        s_mul(mi, ws, i, a, ws, W_TMP)
        for k in range(6):
            ws[i, W_A + k] += ws[i, W_TMP + k] + ws[i, W_CJ + k]
        inertia_mul(mf, i, F_MASS, ws, i, W_A, W_F)
        inertia_mul(mf, i, F_MASS, ws, i, W_V, W_TMP)
        cross_force_add(ws, i, W_V, W_TMP, W_F)
    for i in range(nr - 1, 0, -1):
        st_mul(mi, ws, i, W_F, tau)
        iv = int(mi[i, D_I + I_IV])
        for k in range(int(mi[i, D_I + I_NV])):
            tau[iv + k] += mf[i, F_ARM + k] * a[iv + k] + mf[i, F_DAMP + k] * v[iv + k]
        par = int(mi[i, D_I + I_PARENT])
        if par > 0:
            force_out(ws, i, W_F, ws, par, W_F)
    return OK


# -- CRBA ------------------------------------------------------------------------------------
@njit(**IOPTS)
def _yc(ws, i, r, s):
    """(Y Cᵀ)[r, s] with Y = C Θ at ws[i, W_TMP:]."""
    return (ws[i, W_TMP + 3 * r] * ws[i, W_C + 3 * s] + ws[i, W_TMP + 3 * r + 1]
            * ws[i, W_C + 3 * s + 1] + ws[i, W_TMP + 3 * r + 2] * ws[i, W_C + 3 * s + 2])


@njit(**IOPTS)
def composite_to_parent(ws, i, par):
    """I^c_λ += Xᵀ I^c_i X for rigid-body inertias (m, h, Θ_O): h' = C h + m p,
    Θ' = C Θ Cᵀ + 2 (p·g) 1 − (g pᵀ + p gᵀ) + m (|p|² 1 − p pᵀ), g = C h."""
    o = W_IA
    m = ws[i, o]
    p0, p1, p2 = ws[i, W_P], ws[i, W_P + 1], ws[i, W_P + 2]
    h0, h1, h2 = ws[i, o + 1], ws[i, o + 2], ws[i, o + 3]
    c = W_C
    g0 = ws[i, c] * h0 + ws[i, c + 1] * h1 + ws[i, c + 2] * h2
    g1 = ws[i, c + 3] * h0 + ws[i, c + 4] * h1 + ws[i, c + 5] * h2
    g2 = ws[i, c + 6] * h0 + ws[i, c + 7] * h1 + ws[i, c + 8] * h2
    # Y = C Θ (rows), then Θ' = Y Cᵀ + 2 (p·g) 1 − (g pᵀ + p gᵀ) + m (|p|² 1 − p pᵀ)
    t00, t11, t22 = ws[i, o + 4], ws[i, o + 5], ws[i, o + 6]
    t01, t02, t12 = ws[i, o + 7], ws[i, o + 8], ws[i, o + 9]
    for r in range(3):
        a0, a1, a2 = ws[i, c + 3 * r], ws[i, c + 3 * r + 1], ws[i, c + 3 * r + 2]
        ws[i, W_TMP + 3 * r] = a0 * t00 + a1 * t01 + a2 * t02
        ws[i, W_TMP + 3 * r + 1] = a0 * t01 + a1 * t11 + a2 * t12
        ws[i, W_TMP + 3 * r + 2] = a0 * t02 + a1 * t12 + a2 * t22
    d = 2.0 * (p0 * g0 + p1 * g1 + p2 * g2) + m * (p0 * p0 + p1 * p1 + p2 * p2)
    ws[par, o + 4] += _yc(ws, i, 0, 0) + d - 2.0 * g0 * p0 - m * p0 * p0
    ws[par, o + 5] += _yc(ws, i, 1, 1) + d - 2.0 * g1 * p1 - m * p1 * p1
    ws[par, o + 6] += _yc(ws, i, 2, 2) + d - 2.0 * g2 * p2 - m * p2 * p2
    ws[par, o + 7] += _yc(ws, i, 0, 1) - g0 * p1 - p0 * g1 - m * p0 * p1
    ws[par, o + 8] += _yc(ws, i, 0, 2) - g0 * p2 - p0 * g2 - m * p0 * p2
    ws[par, o + 9] += _yc(ws, i, 1, 2) - g1 * p2 - p1 * g2 - m * p1 * p2
    ws[par, o] += m
    ws[par, o + 1] += g0 + m * p0
    ws[par, o + 2] += g1 + m * p1
    ws[par, o + 3] += g2 + m * p2


@njit(**OPTS)
def crba(d, q, M):
    """M(q) (nv × nv), armature on the diagonal → M."""
    mi, mf, ws = d, d, d
    nr = int(mi[0, D_NR])
    for r in range(M.shape[0]):
        for c in range(M.shape[1]):
            M[r, c] = 0.0
    st = joint_transforms(d, q, True, -1)
    if st != OK:
        return st
    for i in range(1, nr):
        for k in range(10):
            ws[i, W_IA + k] = mf[i, F_MASS + k]
    for i in range(nr - 1, 0, -1):
        par = int(mi[i, D_I + I_PARENT])
        if par > 0:
            composite_to_parent(ws, i, par)
    for i in range(nr - 1, 0, -1):
        iv, nv = int(mi[i, D_I + I_IV]), int(mi[i, D_I + I_NV])
        for k in range(nv):  # F_k = I^c_i S_k, M_ii = S_iᵀ F
            inertia_mul(ws, i, W_IA, ws, i, W_S + 6 * k, W_U + 6 * k)
            for l in range(nv):
                s = 0.0
                for c in range(6):
                    s += ws[i, W_S + 6 * l + c] * ws[i, W_U + 6 * k + c]
                M[iv + l, iv + k] = s
            M[iv + k, iv + k] += mf[i, F_ARM + k]
        j = i
        par = int(mi[j, D_I + I_PARENT])
        while par > 0:
            for k in range(nv):  # F in j's frame → F in the parent's frame
                force_up_into(ws, j, i, W_U + 6 * k)
            j = par
            jv = int(mi[j, D_I + I_IV])
            for k in range(nv):
                for l in range(int(mi[j, D_I + I_NV])):
                    s = 0.0
                    for c in range(6):
                        s += ws[j, W_S + 6 * l + c] * ws[i, W_U + 6 * k + c]
                    M[jv + l, iv + k] = s
                    M[iv + k, jv + l] = s
            par = int(mi[j, D_I + I_PARENT])
    return OK


@njit(**IOPTS)
def force_up_into(ws, j, i, c):
    """ws[i, c:] ← X_jλᵀ ws[i, c:] (X of body j, the vector stored in row i)."""
    p0, p1, p2 = ws[j, W_P], ws[j, W_P + 1], ws[j, W_P + 2]
    f0, f1, f2 = ws[i, c], ws[i, c + 1], ws[i, c + 2]
    n0, n1, n2 = ws[i, c + 3], ws[i, c + 4], ws[i, c + 5]
    g0 = ws[j, W_C] * f0 + ws[j, W_C + 1] * f1 + ws[j, W_C + 2] * f2
    g1 = ws[j, W_C + 3] * f0 + ws[j, W_C + 4] * f1 + ws[j, W_C + 5] * f2
    g2 = ws[j, W_C + 6] * f0 + ws[j, W_C + 7] * f1 + ws[j, W_C + 8] * f2
    ws[i, c] = g0
    ws[i, c + 1] = g1
    ws[i, c + 2] = g2
    ws[i, c + 3] = (ws[j, W_C] * n0 + ws[j, W_C + 1] * n1 + ws[j, W_C + 2] * n2
                    + p1 * g2 - p2 * g1)
    ws[i, c + 4] = (ws[j, W_C + 3] * n0 + ws[j, W_C + 4] * n1 + ws[j, W_C + 5] * n2
                    + p2 * g0 - p0 * g2)
    ws[i, c + 5] = (ws[j, W_C + 6] * n0 + ws[j, W_C + 7] * n1 + ws[j, W_C + 8] * n2
                    + p0 * g1 - p1 * g0)


# -- ABA -------------------------------------------------------------------------------------
@njit(**IOPTS)
def inertia6(mf, i, ws):
    """ws[i, W_IA:] = the 6 × 6 rigid-body inertia [[m 1, −[h]×], [[h]×, Θ_O]]."""
    o = W_IA
    m = mf[i, F_MASS]
    h0, h1, h2 = mf[i, F_MASS + 1], mf[i, F_MASS + 2], mf[i, F_MASS + 3]
    for k in range(36):
        ws[i, o + k] = 0.0
    ws[i, o] = ws[i, o + 7] = ws[i, o + 14] = m
    # −[h]× in the (lin, ang) block, [h]× in (ang, lin)
    ws[i, o + 4] = h2
    ws[i, o + 5] = -h1
    ws[i, o + 9] = -h2
    ws[i, o + 11] = h0
    ws[i, o + 15] = h1
    ws[i, o + 16] = -h0
    ws[i, o + 19] = -h2
    ws[i, o + 20] = h1
    ws[i, o + 24] = h2
    ws[i, o + 26] = -h0
    ws[i, o + 30] = -h1
    ws[i, o + 31] = h0
    t = F_MASS + 4
    ws[i, o + 21], ws[i, o + 28], ws[i, o + 35] = mf[i, t], mf[i, t + 1], mf[i, t + 2]
    ws[i, o + 22] = ws[i, o + 27] = mf[i, t + 3]
    ws[i, o + 23] = ws[i, o + 33] = mf[i, t + 4]
    ws[i, o + 29] = ws[i, o + 34] = mf[i, t + 5]


@njit(**IOPTS)
def articulated_to_parent(ws, i, par):
    """I^A_λ += Xᵀ I X, I = ws[i, W_IA:] = [[A, B], [Bᵀ, D]]: with A' = C A Cᵀ (and B', D'),
    P = [p]×: Xᵀ I X = [[A', B' − A'P], [B'ᵀ + P A', D' − B'ᵀP + P B' − P A' P]]."""
    o, t = W_IA, W_TMP
    # rotate the three blocks: Z = C (Y Cᵀ), stored at t (A'), t + 9 (B'), t + 18 (D')
    for blk in range(3):
        ro = 0 if blk < 2 else 3
        co = 0 if blk == 0 else 3
        for u in range(3):  # W = Y Cᵀ → W_TMP2
            row = o + 6 * (ro + u) + co
            y0, y1, y2 = ws[i, row], ws[i, row + 1], ws[i, row + 2]
            for s in range(3):
                ws[i, W_TMP2 + 3 * u + s] = (y0 * ws[i, W_C + 3 * s] + y1 * ws[i, W_C + 3 * s + 1]
                                             + y2 * ws[i, W_C + 3 * s + 2])
        for r in range(3):
            c0, c1, c2 = ws[i, W_C + 3 * r], ws[i, W_C + 3 * r + 1], ws[i, W_C + 3 * r + 2]
            for s in range(3):
                ws[i, t + 9 * blk + 3 * r + s] = (c0 * ws[i, W_TMP2 + s]
                                                  + c1 * ws[i, W_TMP2 + 3 + s]
                                                  + c2 * ws[i, W_TMP2 + 6 + s])
    p0, p1, p2 = ws[i, W_P], ws[i, W_P + 1], ws[i, W_P + 2]
    P = ((0.0, -p2, p1), (p2, 0.0, -p0), (-p1, p0, 0.0))
    # E = B' − A'P (upper right), then the blocks of the parent
    for r in range(3):
        for s in range(3):
            ap = (ws[i, t + 3 * r] * P[0][s] + ws[i, t + 3 * r + 1] * P[1][s]
                  + ws[i, t + 3 * r + 2] * P[2][s])
            ws[i, t + 27 + 3 * r + s] = ws[i, t + 9 + 3 * r + s] - ap  # E
    for r in range(3):
        for s in range(3):
            ws[par, o + 6 * r + s] += ws[i, t + 3 * r + s]
            e = ws[i, t + 27 + 3 * r + s]
            ws[par, o + 6 * r + 3 + s] += e
            ws[par, o + 6 * (3 + s) + r] += e
    # lower right: D' + P E − B'ᵀ P  (= D' − B'ᵀP + P B' − P A' P, since P E = P B' − P A' P)
    for r in range(3):
        for s in range(3):
            pe = P[r][0] * ws[i, t + 27 + s] + P[r][1] * ws[i, t + 30 + s] \
                + P[r][2] * ws[i, t + 33 + s]
            bp = ws[i, t + 9 + r] * P[0][s] + ws[i, t + 12 + r] * P[1][s] \
                + ws[i, t + 15 + r] * P[2][s]
            ws[par, o + 6 * (3 + r) + 3 + s] += ws[i, t + 18 + 3 * r + s] + pe - bp


@njit(**IOPTS)
def spd_inverse(ws, i, n):
    """ws[i, W_DI:] (n × n, row stride 6, SPD) ← its inverse (Gauss-Jordan, no pivoting)."""
    o = W_DI
    for k in range(n):
        piv = ws[i, o + 7 * k]
        if not piv > 0.0:
            return NOT_PD
        d = 1.0 / piv
        ws[i, o + 7 * k] = 1.0
        for j in range(n):
            ws[i, o + 6 * k + j] *= d
        for r in range(n):
            if r != k:
                f = ws[i, o + 6 * r + k]
                ws[i, o + 6 * r + k] = 0.0
                for j in range(n):
                    ws[i, o + 6 * r + j] -= f * ws[i, o + 6 * k + j]
    return OK


@njit(**OPTS)
def aba(d, q, v, tau, qdd):
    """q̈ = M⁻¹ (τ − b − g) (armature and damping included) → qdd (nv,)."""
    mi, mf, ws = d, d, d
    st = joint_pass(d, q, v)
    if st != OK:
        return st
    nr = int(mi[0, D_NR])
    for i in range(1, nr):  # I^A = I_i, p^A = v ×* I v
        inertia6(mf, i, ws)
        inertia_mul(mf, i, F_MASS, ws, i, W_V, W_TMP)
        for k in range(6):
            ws[i, W_PA + k] = 0.0
        cross_force_add(ws, i, W_V, W_TMP, W_PA)
    for i in range(nr - 1, 0, -1):
        iv, nv = int(mi[i, D_I + I_IV]), int(mi[i, D_I + I_NV])
        for k in range(nv):  # U_k = I^A S_k, u_k = τ_k − damping q̇_k − S_kᵀ p^A
            sk = W_S + 6 * k
            uu = tau[iv + k] - mf[i, F_DAMP + k] * v[iv + k]
            for r in range(6):
                x = 0.0
                for c in range(6):
                    x += ws[i, W_IA + 6 * r + c] * ws[i, sk + c]
                ws[i, W_U + 6 * k + r] = x
                uu -= ws[i, sk + r] * ws[i, W_PA + r]
            ws[i, W_UU + k] = uu
        for k in range(nv):  # D = Sᵀ U + armature
            for l in range(nv):
                x = 0.0
                for c in range(6):
                    x += ws[i, W_S + 6 * k + c] * ws[i, W_U + 6 * l + c]
                ws[i, W_DI + 6 * k + l] = x
            ws[i, W_DI + 7 * k] += mf[i, F_ARM + k]
        st = spd_inverse(ws, i, nv)
        if st != OK:
            return st
        par = int(mi[i, D_I + I_PARENT])
        if par > 0:
            # Ia = I^A − U D⁻¹ Uᵀ (in place); pa = p^A + Ia c + U D⁻¹ u
            for k in range(nv):
                for r in range(6):
                    x = 0.0
                    for l in range(nv):
                        x += ws[i, W_U + 6 * l + r] * ws[i, W_DI + 6 * l + k]
                    ws[i, W_F + r] = x  # column k of U D⁻¹ (D⁻¹ symmetric)
                for r in range(6):
                    x = ws[i, W_F + r]
                    for c in range(6):
                        ws[i, W_IA + 6 * r + c] -= x * ws[i, W_U + 6 * k + c]
                    ws[i, W_PA + r] += x * ws[i, W_UU + k]
            for r in range(6):
                x = 0.0
                for c in range(6):
                    x += ws[i, W_IA + 6 * r + c] * ws[i, W_CJ + c]
                ws[i, W_PA + r] += x
            articulated_to_parent(ws, i, par)
            force_out(ws, i, W_PA, ws, par, W_PA)
    for i in range(1, nr):  # a' = X a_λ + c, q̈ = D⁻¹ (u − Uᵀ a'), a = a' + S q̈
        motion_in(ws, i, int(mi[i, D_I + I_PARENT]), W_A, W_A)
        for k in range(6):
            ws[i, W_A + k] += ws[i, W_CJ + k]
        iv, nv = int(mi[i, D_I + I_IV]), int(mi[i, D_I + I_NV])
        for k in range(nv):
            x = ws[i, W_UU + k]
            for c in range(6):
                x -= ws[i, W_U + 6 * k + c] * ws[i, W_A + c]
            ws[i, W_TMP + k] = x
        for k in range(nv):
            x = 0.0
            for l in range(nv):
                x += ws[i, W_DI + 6 * k + l] * ws[i, W_TMP + l]
            qdd[iv + k] = x
        for k in range(nv):
            for c in range(6):
                ws[i, W_A + c] += ws[i, W_S + 6 * k + c] * qdd[iv + k]
    return OK
