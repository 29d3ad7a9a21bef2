"""Structure-of-arrays batch kernels: RNEA (τ, b, b + g) and g(q), SOA states at a time.

Every state of one model takes the same branches, so a batch is evaluated one block
of ``SOA`` states at a time, body after body, each step a loop over the block's states
(the innermost loop, unit stride, straight-line code for a constant joint kind: LLVM
emits SIMD code for it). Per body the workspace holds rows (C, p, v, a, f) × SOA lanes;
row block ``nb`` is the world (v = 0, a = (−g, 0)). sin and cos of a block's joint angle
are the kinematics' branch-free ``_sincos`` in lanes (libm's past |q| = 1e5 and for NaN,
as ``_sincos1`` in the single calls).

Each lane does exactly the arithmetic of ``_rnea.rnea_state`` / ``gravity_state`` (the
same scalar helpers in the same order, no fast-math, no FMA contraction), so a batch
equals the loop of single calls bit for bit. Inputs are copied into (row, lane) order
and tested in lanes; a block that fails the test is checked state by state as the
single calls do (the first failing state's code is returned). External wrenches and
joint wrenches take the per-state kernels.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from robodyn.dynamics._rnea import check_inputs
from robodyn.dynamics._spatial import (
    IOPTS,
    K_FIXED,
    K_FREE,
    K_PRI,
    K_REV,
    K_RX,
    K_RY,
    K_RZ,
    OK,
    OPTS,
    SC_BIG,
    USE_A,
    USE_DAMPING,
    USE_GRAVITY,
    H,
    R,
    _sincos,
    check_q,
    cross_force,
    cross_motion,
    force_to_parent,
    inertia_mul,
    joint_core,
    lin_axes,
    motion_to_child,
)

SOA = 64
"""States per block (lanes of each step's loop)."""
NW = 30  # rows per body: C, p (12), v (6), a (6), f (6)
NG = 21  # gravity: C, p (12), a_lin (3), f (6)


@njit(**IOPTS)
def _lanes_sincos(Qs, iq, cb, SC):
    """SC[0 / 1, :cb] = sin / cos of row iq of Qs, as ``_sincos1`` gives them."""
    for b in range(cb):
        SC[0, b], SC[1, b] = _sincos(Qs[iq, b])
    for b in range(cb):
        x = Qs[iq, b]
        if not abs(x) <= SC_BIG:
            SC[0, b], SC[1, b] = np.sin(x), np.cos(x)


@njit(**IOPTS)
def _transform(kind, P, o, Qs, iq, cb, W, wb, SC):
    """W[wb : wb + 12, :cb] = C, p of body record o for the block (kind: a constant)."""
    sg, e00, e01, e02 = P[o + 1], P[o + 6], P[o + 7], P[o + 8]
    e10, e11, e12, e20, e21, e22 = P[o + 9], P[o + 10], P[o + 11], P[o + 12], P[o + 13], P[o + 14]
    t0, t1, t2, x, y, z = P[o + 15], P[o + 16], P[o + 17], P[o + 18], P[o + 19], P[o + 20]
    if kind != K_FIXED and kind != K_PRI and kind != K_FREE:
        _lanes_sincos(Qs, iq, cb, SC)
    for b in range(cb):
        q0 = q1 = q2 = q3 = q4 = q5 = q6 = s = 0.0
        c = 1.0
        if kind == K_FREE:
            q0, q1, q2, q3 = Qs[iq, b], Qs[iq + 1, b], Qs[iq + 2, b], Qs[iq + 3, b]
            q4, q5, q6 = Qs[iq + 4, b], Qs[iq + 5, b], Qs[iq + 6, b]
        elif kind == K_PRI:
            q0 = Qs[iq, b]
        elif kind != K_FIXED:
            s, c = SC[0, b], SC[1, b]
        c00, c01, c02, c10, c11, c12, c20, c21, c22, p0, p1, p2 = joint_core(
            kind, sg, e00, e01, e02, e10, e11, e12, e20, e21, e22, t0, t1, t2, x, y, z, c, s,
            q0, q1, q2, q3, q4, q5, q6)
        W[wb, b], W[wb + 1, b], W[wb + 2, b] = c00, c01, c02
        W[wb + 3, b], W[wb + 4, b], W[wb + 5, b] = c10, c11, c12
        W[wb + 6, b], W[wb + 7, b], W[wb + 8, b] = c20, c21, c22
        W[wb + 9, b], W[wb + 10, b], W[wb + 11, b] = p0, p1, p2


@njit(**IOPTS)
def _rnea_fwd(kind, P, o, root, iv, cb, W, wb, pb, Vs, As, use_a):
    """Forward step of rnea_state (use_v) for one body: v, a, f → W[wb + 12 : wb + 30]."""
    sg, x, y, z = P[o + 1], P[o + 18], P[o + 19], P[o + 20]
    e00, e01, e02 = P[o + 6], P[o + 7], P[o + 8]
    e10, e11, e12, e20, e21, e22 = P[o + 9], P[o + 10], P[o + 11], P[o + 12], P[o + 13], P[o + 14]
    m, h0, h1, h2 = P[o + 21], P[o + 22], P[o + 23], P[o + 24]
    xx, yy, zz, xy, xz, yz = P[o + 25], P[o + 26], P[o + 27], P[o + 28], P[o + 29], P[o + 30]
    # v = X_iλ v_λ and a = X_iλ a_λ, then the joint's terms, then f: loops small enough
    # for LLVM's loop vectorizer (one loop for all of it stayed scalar)
    for b in range(cb):
        v0, v1, v2, v3, v4, v5 = motion_to_child(
            W[wb, b], W[wb + 1, b], W[wb + 2, b], W[wb + 3, b], W[wb + 4, b], W[wb + 5, b],
            W[wb + 6, b], W[wb + 7, b], W[wb + 8, b], W[wb + 9, b], W[wb + 10, b],
            W[wb + 11, b], W[pb + 12, b], W[pb + 13, b], W[pb + 14, b], W[pb + 15, b],
            W[pb + 16, b], W[pb + 17, b])
        if root:
            v0 = v1 = v2 = v3 = v4 = v5 = 0.0
        W[wb + 12, b], W[wb + 13, b], W[wb + 14, b] = v0, v1, v2
        W[wb + 15, b], W[wb + 16, b], W[wb + 17, b] = v3, v4, v5
    for b in range(cb):
        a0, a1, a2, a3, a4, a5 = motion_to_child(
            W[wb, b], W[wb + 1, b], W[wb + 2, b], W[wb + 3, b], W[wb + 4, b], W[wb + 5, b],
            W[wb + 6, b], W[wb + 7, b], W[wb + 8, b], W[wb + 9, b], W[wb + 10, b],
            W[wb + 11, b], W[pb + 18, b], W[pb + 19, b], W[pb + 20, b], W[pb + 21, b],
            W[pb + 22, b], W[pb + 23, b])
        W[wb + 18, b], W[wb + 19, b], W[wb + 20, b] = a0, a1, a2
        W[wb + 21, b], W[wb + 22, b], W[wb + 23, b] = a3, a4, a5
    for b in range(cb):
        v0, v1, v2, v3, v4, v5 = W[wb + 12, b], W[wb + 13, b], W[wb + 14, b], W[wb + 15, b], \
            W[wb + 16, b], W[wb + 17, b]
        a0, a1, a2, a3, a4, a5 = W[wb + 18, b], W[wb + 19, b], W[wb + 20, b], W[wb + 21, b], \
            W[wb + 22, b], W[wb + 23, b]
        if kind == K_RZ or kind == K_RX or kind == K_RY or kind == K_REV:
            if kind == K_RZ:
                n0, n1, n2 = 0.0, 0.0, sg
            elif kind == K_RX:
                n0, n1, n2 = sg, 0.0, 0.0
            elif kind == K_RY:
                n0, n1, n2 = 0.0, sg, 0.0
            else:
                n0, n1, n2 = x, y, z
            qd = Vs[iv, b]
            x0, x1, x2 = n0 * qd, n1 * qd, n2 * qd
            v3 += x0
            v4 += x1
            v5 += x2
            a0 += v1 * x2 - v2 * x1
            a1 += v2 * x0 - v0 * x2
            a2 += v0 * x1 - v1 * x0
            a3 += v4 * x2 - v5 * x1
            a4 += v5 * x0 - v3 * x2
            a5 += v3 * x1 - v4 * x0
            qdd = As[iv, b]
            if use_a:
                a3 += n0 * qdd
                a4 += n1 * qdd
                a5 += n2 * qdd
        elif kind == K_PRI:
            qd = Vs[iv, b]
            x0, x1, x2 = x * qd, y * qd, z * qd
            v0 += x0
            v1 += x1
            v2 += x2
            a0 += v4 * x2 - v5 * x1
            a1 += v5 * x0 - v3 * x2
            a2 += v3 * x1 - v4 * x0
            qdd = As[iv, b]
            if use_a:
                a0 += x * qdd
                a1 += y * qdd
                a2 += z * qdd
        elif kind == K_FREE:
            r00, r01, r02, r10, r11, r12, r20, r21, r22 = lin_axes(
                e00, e01, e02, e10, e11, e12, e20, e21, e22,
                W[wb, b], W[wb + 1, b], W[wb + 2, b], W[wb + 3, b], W[wb + 4, b], W[wb + 5, b],
                W[wb + 6, b], W[wb + 7, b], W[wb + 8, b])
            u0, u1, u2 = Vs[iv, b], Vs[iv + 1, b], Vs[iv + 2, b]
            j0 = r00 * u0 + r10 * u1 + r20 * u2
            j1 = r01 * u0 + r11 * u1 + r21 * u2
            j2 = r02 * u0 + r12 * u1 + r22 * u2
            j3, j4, j5 = Vs[iv + 3, b], Vs[iv + 4, b], Vs[iv + 5, b]
            v0 += j0
            v1 += j1
            v2 += j2
            v3 += j3
            v4 += j4
            v5 += j5
            y0, y1, y2, y3, y4, y5 = cross_motion(v0, v1, v2, v3, v4, v5, j0, j1, j2, j3, j4, j5)
            a0 += y0 - (j4 * j2 - j5 * j1)
            a1 += y1 - (j5 * j0 - j3 * j2)
            a2 += y2 - (j3 * j1 - j4 * j0)
            a3 += y3
            a4 += y4
            a5 += y5
            u0, u1, u2 = As[iv, b], As[iv + 1, b], As[iv + 2, b]
            d3, d4, d5 = As[iv + 3, b], As[iv + 4, b], As[iv + 5, b]
            if use_a:
                a0 += r00 * u0 + r10 * u1 + r20 * u2
                a1 += r01 * u0 + r11 * u1 + r21 * u2
                a2 += r02 * u0 + r12 * u1 + r22 * u2
                a3 += d3
                a4 += d4
                a5 += d5
        W[wb + 12, b], W[wb + 13, b], W[wb + 14, b] = v0, v1, v2
        W[wb + 15, b], W[wb + 16, b], W[wb + 17, b] = v3, v4, v5
        W[wb + 18, b], W[wb + 19, b], W[wb + 20, b] = a0, a1, a2
        W[wb + 21, b], W[wb + 22, b], W[wb + 23, b] = a3, a4, a5
    for b in range(cb):  # f = I a + v ×* I v (a loop of its own: LLVM vectorizes smaller loops)
        v0, v1, v2, v3, v4, v5 = W[wb + 12, b], W[wb + 13, b], W[wb + 14, b], W[wb + 15, b], \
            W[wb + 16, b], W[wb + 17, b]
        a0, a1, a2, a3, a4, a5 = W[wb + 18, b], W[wb + 19, b], W[wb + 20, b], W[wb + 21, b], \
            W[wb + 22, b], W[wb + 23, b]
        f0, f1, f2, f3, f4, f5 = inertia_mul(m, h0, h1, h2, xx, yy, zz, xy, xz, yz,
                                             a0, a1, a2, a3, a4, a5)
        y0, y1, y2, y3, y4, y5 = inertia_mul(m, h0, h1, h2, xx, yy, zz, xy, xz, yz,
                                             v0, v1, v2, v3, v4, v5)
        y0, y1, y2, y3, y4, y5 = cross_force(v0, v1, v2, v3, v4, v5, y0, y1, y2, y3, y4, y5)
        W[wb + 24, b], W[wb + 25, b], W[wb + 26, b] = f0 + y0, f1 + y1, f2 + y2
        W[wb + 27, b], W[wb + 28, b], W[wb + 29, b] = f3 + y3, f4 + y4, f5 + y5


@njit(**IOPTS)
def _project(kind, P, o, iv, cb, W, wb, fb, Ts, Vs, As, use_a, use_d):
    """τ rows of body record o: S_iᵀ f (C at W[wb:], f at W[fb : fb + 6]), + armature q̈,
    + damping q̇."""
    sg, x, y, z, arm, dmp = P[o + 1], P[o + 18], P[o + 19], P[o + 20], P[o + 31], P[o + 32]
    e00, e01, e02 = P[o + 6], P[o + 7], P[o + 8]
    e10, e11, e12, e20, e21, e22 = P[o + 9], P[o + 10], P[o + 11], P[o + 12], P[o + 13], P[o + 14]
    for b in range(cb):
        f0, f1, f2 = W[fb, b], W[fb + 1, b], W[fb + 2, b]
        f3, f4, f5 = W[fb + 3, b], W[fb + 4, b], W[fb + 5, b]
        if kind == K_FREE:
            r00, r01, r02, r10, r11, r12, r20, r21, r22 = lin_axes(
                e00, e01, e02, e10, e11, e12, e20, e21, e22,
                W[wb, b], W[wb + 1, b], W[wb + 2, b], W[wb + 3, b], W[wb + 4, b],
                W[wb + 5, b], W[wb + 6, b], W[wb + 7, b], W[wb + 8, b])
            Ts[iv, b] = r00 * f0 + r01 * f1 + r02 * f2
            Ts[iv + 1, b] = r10 * f0 + r11 * f1 + r12 * f2
            Ts[iv + 2, b] = r20 * f0 + r21 * f1 + r22 * f2
            Ts[iv + 3, b], Ts[iv + 4, b], Ts[iv + 5, b] = f3, f4, f5
        else:
            if kind == K_RZ:
                t = sg * f5
            elif kind == K_RX:
                t = sg * f3
            elif kind == K_RY:
                t = sg * f4
            elif kind == K_REV:
                t = x * f3 + y * f4 + z * f5
            else:
                t = x * f0 + y * f1 + z * f2
            ta = arm * As[iv, b]
            td = dmp * Vs[iv, b]
            if use_a:
                t += ta
            if use_d:
                t += td
            Ts[iv, b] = t


@njit(**IOPTS)
def _to_parent(cb, W, wb, fb, pf):
    """W[pf : pf + 6] += X_iλᵀ f_i, f_i at W[fb : fb + 6], C, p at W[wb : wb + 12]."""
    for b in range(cb):
        y0, y1, y2, y3, y4, y5 = force_to_parent(
            W[wb, b], W[wb + 1, b], W[wb + 2, b], W[wb + 3, b], W[wb + 4, b], W[wb + 5, b],
            W[wb + 6, b], W[wb + 7, b], W[wb + 8, b], W[wb + 9, b], W[wb + 10, b],
            W[wb + 11, b], W[fb, b], W[fb + 1, b], W[fb + 2, b], W[fb + 3, b], W[fb + 4, b],
            W[fb + 5, b])
        W[pf, b] += y0
        W[pf + 1, b] += y1
        W[pf + 2, b] += y2
        W[pf + 3, b] += y3
        W[pf + 4, b] += y4
        W[pf + 5, b] += y5


@njit(**IOPTS)
def _gather(X, sx, n, n0, cb, Xs):
    """Xs[r, b] = X[(n0 + b) * sx + r] for r < n (sx = 0: every state reads row 0)."""
    for b in range(cb):
        k = (n0 + b) * sx
        for r in range(n):
            Xs[r, b] = X[k + r]


@njit(**IOPTS)
def _nonfinite(Xs, n, cb, SC):
    """True if rows :n of the block hold NaN or infinity (x − x is 0 or NaN; SC: scratch)."""
    for b in range(cb):
        SC[0, b] = 0.0
    for r in range(n):
        for b in range(cb):
            SC[0, b] += Xs[r, b] - Xs[r, b]
    t = 0.0
    for b in range(cb):
        t += SC[0, b]
    return t != 0.0


@njit(**IOPTS)
def _suspect(P, Qs, nq, cb, SC):
    """True if a configuration of the block is non-finite or has a free joint's quaternion
    of (almost) zero norm: then the states are checked one by one as single calls do."""
    if _nonfinite(Qs, nq, cb, SC):
        return True
    if P[7] == 0.0:
        return False
    n = 0
    for i in range(int(P[0])):
        o = H + R * i
        if P[o] == K_FREE:
            k = int(P[o + 3]) + 3
            for b in range(cb):
                if (Qs[k, b] ** 2 + Qs[k + 1, b] ** 2 + Qs[k + 2, b] ** 2
                        + Qs[k + 3, b] ** 2 < 1e-12):
                    n += 1
    return n > 0


@njit(**IOPTS)
def _transforms(P, Qs, cb, W, nw, SC):
    """C, p of every body for the block."""
    for i in range(int(P[0])):
        o = H + R * i
        kind = int(P[o])
        iq = int(P[o + 3])
        wb = nw * i
        if kind == K_RZ:
            _transform(K_RZ, P, o, Qs, iq, cb, W, wb, SC)
        elif kind == K_RX:
            _transform(K_RX, P, o, Qs, iq, cb, W, wb, SC)
        elif kind == K_RY:
            _transform(K_RY, P, o, Qs, iq, cb, W, wb, SC)
        elif kind == K_REV:
            _transform(K_REV, P, o, Qs, iq, cb, W, wb, SC)
        elif kind == K_PRI:
            _transform(K_PRI, P, o, Qs, iq, cb, W, wb, SC)
        elif kind == K_FREE:
            _transform(K_FREE, P, o, Qs, iq, cb, W, wb, SC)
        else:
            _transform(K_FIXED, P, o, Qs, iq, cb, W, wb, SC)


@njit(**OPTS)
def rnea_block(P, Q, sq, V, sv, A, sa, TAU, mode, B):
    """rnea_many for modes with USE_V and without external or joint wrenches, SOA states
    at a time; returns the first failing state's status (0 = fine)."""
    nb, nq, nv = int(P[0]), int(P[1]), int(P[2])
    use_a = (mode & USE_A) != 0
    use_d = (mode & USE_DAMPING) != 0
    W = np.empty((NW * (nb + 1), SOA))
    Qs = np.empty((max(nq, 1), SOA))
    Vs = np.zeros((max(nv, 1), SOA))
    As = np.zeros((max(nv, 1), SOA))
    Ts = np.empty((max(nv, 1), SOA))
    SC = np.empty((2, SOA))
    g0 = g1 = g2 = 0.0
    if mode & USE_GRAVITY:
        g0, g1, g2 = -P[4], -P[5], -P[6]
    ww = NW * nb  # the world's rows
    for b in range(SOA):
        for r in range(12, 24):
            W[ww + r, b] = 0.0
        W[ww + 18, b], W[ww + 19, b], W[ww + 20, b] = g0, g1, g2
    for n0 in range(0, B, SOA):
        cb = min(SOA, B - n0)
        _gather(Q, sq, nq, n0, cb, Qs)
        _gather(V, sv, nv, n0, cb, Vs)
        if use_a:
            _gather(A, sa, nv, n0, cb, As)
        if _suspect(P, Qs, nq, cb, SC) or _nonfinite(Vs, nv, cb, SC) or (
                use_a and _nonfinite(As, nv, cb, SC)):
            for k in range(n0, n0 + cb):
                st = check_inputs(P, Q, k * sq, V, k * sv, A, k * sa, Q, 0, mode)
                if st != OK:
                    return st
        _transforms(P, Qs, cb, W, NW, SC)
        for i in range(nb):
            o = H + R * i
            kind = int(P[o])
            par = int(P[o + 2])
            iv = int(P[o + 4])
            root = par < 0
            wb, pb = NW * i, NW * (par if par >= 0 else nb)
            if kind == K_RZ:
                _rnea_fwd(K_RZ, P, o, root, iv, cb, W, wb, pb, Vs, As, use_a)
            elif kind == K_RX:
                _rnea_fwd(K_RX, P, o, root, iv, cb, W, wb, pb, Vs, As, use_a)
            elif kind == K_RY:
                _rnea_fwd(K_RY, P, o, root, iv, cb, W, wb, pb, Vs, As, use_a)
            elif kind == K_REV:
                _rnea_fwd(K_REV, P, o, root, iv, cb, W, wb, pb, Vs, As, use_a)
            elif kind == K_PRI:
                _rnea_fwd(K_PRI, P, o, root, iv, cb, W, wb, pb, Vs, As, use_a)
            elif kind == K_FREE:
                _rnea_fwd(K_FREE, P, o, root, iv, cb, W, wb, pb, Vs, As, use_a)
            else:
                _rnea_fwd(K_FIXED, P, o, root, iv, cb, W, wb, pb, Vs, As, use_a)
        _backward(P, cb, W, NW, 24, Ts, Vs, As, use_a, use_d)
        _scatter(Ts, nv, n0, cb, TAU)
    return OK


@njit(**IOPTS)
def _backward(P, cb, W, nw, fo, Ts, Vs, As, use_a, use_d):
    """Backward pass: τ rows, then each body's f into its parent's (f at row fo of a body)."""
    nb = int(P[0])
    for i in range(nb - 1, -1, -1):
        o = H + R * i
        kind = int(P[o])
        par = int(P[o + 2])
        iv = int(P[o + 4])
        fb = nw * i + fo
        if kind == K_RZ:
            _project(K_RZ, P, o, iv, cb, W, nw * i, fb, Ts, Vs, As, use_a, use_d)
        elif kind == K_RX:
            _project(K_RX, P, o, iv, cb, W, nw * i, fb, Ts, Vs, As, use_a, use_d)
        elif kind == K_RY:
            _project(K_RY, P, o, iv, cb, W, nw * i, fb, Ts, Vs, As, use_a, use_d)
        elif kind == K_REV:
            _project(K_REV, P, o, iv, cb, W, nw * i, fb, Ts, Vs, As, use_a, use_d)
        elif kind == K_PRI:
            _project(K_PRI, P, o, iv, cb, W, nw * i, fb, Ts, Vs, As, use_a, use_d)
        elif kind == K_FREE:
            _project(K_FREE, P, o, iv, cb, W, nw * i, fb, Ts, Vs, As, use_a, use_d)
        if par >= 0:
            _to_parent(cb, W, nw * i, fb, nw * par + fo)


@njit(**IOPTS)
def _scatter(Ts, nv, n0, cb, TAU):
    for b in range(cb):
        k = (n0 + b) * nv
        for r in range(nv):
            TAU[k + r] = Ts[r, b]


@njit(**IOPTS)
def _gravity_fwd(P, o, cb, W, wb, pb):
    """Forward step of gravity_state: a_lin = Cᵀ a_lin,λ, f = (m a, h × a)."""
    m, h0, h1, h2 = P[o + 21], P[o + 22], P[o + 23], P[o + 24]
    for b in range(cb):
        u0, u1, u2 = W[pb + 12, b], W[pb + 13, b], W[pb + 14, b]
        a0 = W[wb, b] * u0 + W[wb + 3, b] * u1 + W[wb + 6, b] * u2
        a1 = W[wb + 1, b] * u0 + W[wb + 4, b] * u1 + W[wb + 7, b] * u2
        a2 = W[wb + 2, b] * u0 + W[wb + 5, b] * u1 + W[wb + 8, b] * u2
        W[wb + 12, b], W[wb + 13, b], W[wb + 14, b] = a0, a1, a2
        W[wb + 15, b], W[wb + 16, b], W[wb + 17, b] = m * a0, m * a1, m * a2
        W[wb + 18, b] = h1 * a2 - h2 * a1
        W[wb + 19, b] = h2 * a0 - h0 * a2
        W[wb + 20, b] = h0 * a1 - h1 * a0


@njit(**OPTS)
def gravity_block(P, Q, sq, TAU, B):
    """gravity_many SOA states at a time; returns the first failing state's status."""
    nb, nq, nv = int(P[0]), int(P[1]), int(P[2])
    W = np.empty((NG * (nb + 1), SOA))
    Qs = np.empty((max(nq, 1), SOA))
    Ts = np.empty((max(nv, 1), SOA))
    SC = np.empty((2, SOA))
    ww = NG * nb
    for b in range(SOA):
        W[ww + 12, b], W[ww + 13, b], W[ww + 14, b] = -P[4], -P[5], -P[6]
    for n0 in range(0, B, SOA):
        cb = min(SOA, B - n0)
        _gather(Q, sq, nq, n0, cb, Qs)
        if _suspect(P, Qs, nq, cb, SC):
            for k in range(n0, n0 + cb):
                st = check_q(P, Q, k * sq)
                if st != OK:
                    return st
        _transforms(P, Qs, cb, W, NG, SC)
        for i in range(nb):
            par = int(P[H + R * i + 2])
            _gravity_fwd(P, H + R * i, cb, W, NG * i, NG * (par if par >= 0 else nb))
        _backward(P, cb, W, NG, 15, Ts, Ts, Ts, False, False)
        _scatter(Ts, nv, n0, cb, TAU)
    return OK
