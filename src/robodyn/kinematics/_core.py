"""Compiled kinematics kernels (numba).

Every kernel takes the model's packed arrays ``ints`` (nb, 4: type, parent,
iq, iv) and ``floats`` (nb, 30: see ``robodyn.model.model.F_*``), never the
Model. A frame is passed as a vector ``fs`` = (body index, body_C_frame
row-major (9), body_r_frame (3), n, the n bodies from the root to the frame's
body). Outputs are written into preallocated arrays; kernels return a status
code (``OK``, ``BAD_Q``, ``BAD_V``, ``BAD_QUAT``) instead of raising, and the
Python wrappers turn it into an exception. No input is validated here beyond finiteness.

Poses are world_T_body 4×4 arrays; velocities and accelerations are
world-aligned (expressed in the world frame, of the body origin).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange
from numba.extending import overload

from robodyn.spatial._sincos import SC_BIG  # noqa: F401 (re-exported)
from robodyn.spatial._sincos import sincos as _sincos  # noqa: F401 (re-exported)
from robodyn.spatial._sincos import sincos1 as _sincos1

OK, BAD_Q, BAD_V, BAD_QUAT = 0, 1, 2, 3
REF_WORLD_ALIGNED, REF_LOCAL, REF_WORLD = 0, 1, 2
_FIXED, _REVOLUTE, _PRISMATIC, _FREE = 0, 1, 2, 3

_opts = {"cache": True, "fastmath": False}
_popts = {"cache": True, "fastmath": False, "parallel": True}
# Helpers of the plan kernels are inlined into their callers by numba itself: as separate
# functions each call would cost a call and a reference-count increment and decrement
# (atomic) per array argument, which was most of the time of a forward kinematics.
_iopts = {**_opts, "inline": "always"}
# The plan kernels' options. FMA contraction (fastmath={"contract"}) gained only a few per
# cent and let the serial and parallel kernels differ in the last bit (LLVM contracts
# differently in each), so results stay exactly IEEE and batch == loop holds bit for bit.
_fopts = {"cache": True, "fastmath": False}
_fpopts = {**_fopts, "parallel": True}


# -- small helpers on scalars and tuples -------------------------------------------------
@njit(**_opts)
def _bad(x):
    """True if x (1-D) holds NaN or infinity."""
    s = 0.0
    for k in range(x.shape[0]):
        s += x[k] - x[k]
    return s != 0.0


@njit(**_opts)
def _cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(**_opts)
def _pose(ints, floats, q, i, T):
    """T[i] = world_T_body i = T[parent] · placement · T_joint(q); False for a zero quaternion.

    M = T[parent] · placement is formed first; the joint motion then acts on its
    columns (an axis-aligned revolute joint mixes two of them: 12 products).
    """
    par = ints[i, 1]
    if par < 0:
        m00, m01, m02, m03 = floats[i, 0], floats[i, 1], floats[i, 2], floats[i, 9]
        m10, m11, m12, m13 = floats[i, 3], floats[i, 4], floats[i, 5], floats[i, 10]
        m20, m21, m22, m23 = floats[i, 6], floats[i, 7], floats[i, 8], floats[i, 11]
    else:
        a00, a01, a02 = floats[i, 0], floats[i, 1], floats[i, 2]
        a10, a11, a12 = floats[i, 3], floats[i, 4], floats[i, 5]
        a20, a21, a22 = floats[i, 6], floats[i, 7], floats[i, 8]
        b0, b1, b2 = floats[i, 9], floats[i, 10], floats[i, 11]
        x, y, z = T[par, 0, 0], T[par, 0, 1], T[par, 0, 2]
        m00, m01, m02 = x * a00 + y * a10 + z * a20, x * a01 + y * a11 + z * a21, \
            x * a02 + y * a12 + z * a22
        m03 = x * b0 + y * b1 + z * b2 + T[par, 0, 3]
        x, y, z = T[par, 1, 0], T[par, 1, 1], T[par, 1, 2]
        m10, m11, m12 = x * a00 + y * a10 + z * a20, x * a01 + y * a11 + z * a21, \
            x * a02 + y * a12 + z * a22
        m13 = x * b0 + y * b1 + z * b2 + T[par, 1, 3]
        x, y, z = T[par, 2, 0], T[par, 2, 1], T[par, 2, 2]
        m20, m21, m22 = x * a00 + y * a10 + z * a20, x * a01 + y * a11 + z * a21, \
            x * a02 + y * a12 + z * a22
        m23 = x * b0 + y * b1 + z * b2 + T[par, 2, 3]
    typ = ints[i, 0]
    ok = True
    if typ == _REVOLUTE:
        th = q[ints[i, 2]]
        x, y, z = floats[i, 12], floats[i, 13], floats[i, 14]
        c = np.cos(th)
        s = np.sin(th)
        if x == 0.0 and y == 0.0:  # ±z: columns 0, 1 rotate
            s *= z
            m00, m01 = c * m00 + s * m01, c * m01 - s * m00
            m10, m11 = c * m10 + s * m11, c * m11 - s * m10
            m20, m21 = c * m20 + s * m21, c * m21 - s * m20
        elif y == 0.0 and z == 0.0:  # ±x: columns 1, 2
            s *= x
            m01, m02 = c * m01 + s * m02, c * m02 - s * m01
            m11, m12 = c * m11 + s * m12, c * m12 - s * m11
            m21, m22 = c * m21 + s * m22, c * m22 - s * m21
        elif x == 0.0 and z == 0.0:  # ±y: columns 2, 0
            s *= y
            m02, m00 = c * m02 + s * m00, c * m00 - s * m02
            m12, m10 = c * m12 + s * m10, c * m10 - s * m12
            m22, m20 = c * m22 + s * m20, c * m20 - s * m22
        else:  # Rodrigues: R = c I + s [n]x + (1 - c) n nᵀ
            t = 1.0 - c
            r00, r01, r02 = c + x * x * t, x * y * t - z * s, x * z * t + y * s
            r10, r11, r12 = x * y * t + z * s, c + y * y * t, y * z * t - x * s
            r20, r21, r22 = x * z * t - y * s, y * z * t + x * s, c + z * z * t
            m00, m01, m02 = m00 * r00 + m01 * r10 + m02 * r20, \
                m00 * r01 + m01 * r11 + m02 * r21, m00 * r02 + m01 * r12 + m02 * r22
            m10, m11, m12 = m10 * r00 + m11 * r10 + m12 * r20, \
                m10 * r01 + m11 * r11 + m12 * r21, m10 * r02 + m11 * r12 + m12 * r22
            m20, m21, m22 = m20 * r00 + m21 * r10 + m22 * r20, \
                m20 * r01 + m21 * r11 + m22 * r21, m20 * r02 + m21 * r12 + m22 * r22
    elif typ == _PRISMATIC:
        d = q[ints[i, 2]]
        x, y, z = floats[i, 12] * d, floats[i, 13] * d, floats[i, 14] * d
        m03 += m00 * x + m01 * y + m02 * z
        m13 += m10 * x + m11 * y + m12 * z
        m23 += m20 * x + m21 * y + m22 * z
    elif typ == _FREE:
        k = ints[i, 2]
        x, y, z = q[k], q[k + 1], q[k + 2]
        m03 += m00 * x + m01 * y + m02 * z
        m13 += m10 * x + m11 * y + m12 * z
        m23 += m20 * x + m21 * y + m22 * z
        w, x, y, z = q[k + 3], q[k + 4], q[k + 5], q[k + 6]
        nn = w * w + x * x + y * y + z * z
        if nn < 1e-300 or nn > 1e300:  # zero, or |ξ|² overflows
            ok = False
            nn = 1.0
        s = 2.0 / nn
        r00, r01, r02 = 1.0 - s * (y * y + z * z), s * (x * y - w * z), s * (x * z + w * y)
        r10, r11, r12 = s * (x * y + w * z), 1.0 - s * (x * x + z * z), s * (y * z - w * x)
        r20, r21, r22 = s * (x * z - w * y), s * (y * z + w * x), 1.0 - s * (x * x + y * y)
        m00, m01, m02 = m00 * r00 + m01 * r10 + m02 * r20, \
            m00 * r01 + m01 * r11 + m02 * r21, m00 * r02 + m01 * r12 + m02 * r22
        m10, m11, m12 = m10 * r00 + m11 * r10 + m12 * r20, \
            m10 * r01 + m11 * r11 + m12 * r21, m10 * r02 + m11 * r12 + m12 * r22
        m20, m21, m22 = m20 * r00 + m21 * r10 + m22 * r20, \
            m20 * r01 + m21 * r11 + m22 * r21, m20 * r02 + m21 * r12 + m22 * r22
    T[i, 0, 0], T[i, 0, 1], T[i, 0, 2], T[i, 0, 3] = m00, m01, m02, m03
    T[i, 1, 0], T[i, 1, 1], T[i, 1, 2], T[i, 1, 3] = m10, m11, m12, m13
    T[i, 2, 0], T[i, 2, 1], T[i, 2, 2], T[i, 2, 3] = m20, m21, m22, m23
    T[i, 3, 0], T[i, 3, 1], T[i, 3, 2], T[i, 3, 3] = 0.0, 0.0, 0.0, 1.0
    return ok


@njit(**_opts)
def _fk1(ints, floats, q, T):
    if _bad(q):
        return BAD_Q
    ok = True
    for i in range(ints.shape[0]):
        ok &= _pose(ints, floats, q, i, T)
    return OK if ok else BAD_QUAT


@njit(**_opts)
def _chain_fk(ints, floats, q, fs, T):
    """Poses of the frame's body and its ancestors only, root first (fs[13] bodies listed
    from fs[14]); the other entries of T are left untouched."""
    if _bad(q):
        return BAD_Q
    ok = True
    for m in range(int(fs[13])):
        ok &= _pose(ints, floats, q, int(fs[14 + m]), T)
    return OK if ok else BAD_QUAT


@njit(**_opts)
def _frame_from(T, fs, out):
    """out (4, 4) = world_T_frame from body poses T and frame spec fs."""
    b = int(fs[0])
    for r in range(3):
        if b < 0:
            out[r, 0], out[r, 1], out[r, 2] = fs[1 + 3 * r], fs[2 + 3 * r], fs[3 + 3 * r]
            out[r, 3] = fs[10 + r]
        else:
            x, y, z = T[b, r, 0], T[b, r, 1], T[b, r, 2]
            out[r, 0] = x * fs[1] + y * fs[4] + z * fs[7]
            out[r, 1] = x * fs[2] + y * fs[5] + z * fs[8]
            out[r, 2] = x * fs[3] + y * fs[6] + z * fs[9]
            out[r, 3] = x * fs[10] + y * fs[11] + z * fs[12] + T[b, r, 3]
    out[3, 0] = 0.0
    out[3, 1] = 0.0
    out[3, 2] = 0.0
    out[3, 3] = 1.0


@njit(**_opts)
def _frame_pose1(ints, floats, fs, q, out, T):
    st = _chain_fk(ints, floats, q, fs, T)
    _frame_from(T, fs, out)
    return st


@njit(**_opts)
def _jac_cols(ints, floats, T, b, e0, e1, e2, out):
    """Write the world-aligned Jacobian columns of the point e (world coordinates) fixed on
    body b into out (6, nv), which must be zeroed."""
    k = b
    while k >= 0:
        typ = ints[k, 0]
        iv = ints[k, 3]
        P = T[k]
        f = floats[k]
        if typ == _REVOLUTE or typ == _PRISMATIC:
            x, y, z = f[12], f[13], f[14]
            n0 = P[0, 0] * x + P[0, 1] * y + P[0, 2] * z
            n1 = P[1, 0] * x + P[1, 1] * y + P[1, 2] * z
            n2 = P[2, 0] * x + P[2, 1] * y + P[2, 2] * z
            if typ == _REVOLUTE:
                c0, c1, c2 = _cross(n0, n1, n2, e0 - P[0, 3], e1 - P[1, 3], e2 - P[2, 3])
                out[0, iv] = c0
                out[1, iv] = c1
                out[2, iv] = c2
                out[3, iv] = n0
                out[4, iv] = n1
                out[5, iv] = n2
            else:
                out[0, iv] = n0
                out[1, iv] = n1
                out[2, iv] = n2
        elif typ == _FREE:
            par = ints[k, 1]
            for r in range(3):  # C_IJ = C_I,parent · C_parent,J (placement rotation)
                for c in range(3):
                    if par < 0:
                        out[r, iv + c] = f[3 * r + c]
                    else:
                        Q = T[par]
                        out[r, iv + c] = (Q[r, 0] * f[c] + Q[r, 1] * f[3 + c]
                                          + Q[r, 2] * f[6 + c])
            d0, d1, d2 = e0 - P[0, 3], e1 - P[1, 3], e2 - P[2, 3]
            for j in range(3):
                n0, n1, n2 = P[0, j], P[1, j], P[2, j]
                c0, c1, c2 = _cross(n0, n1, n2, d0, d1, d2)
                out[0, iv + 3 + j] = c0
                out[1, iv + 3 + j] = c1
                out[2, iv + 3 + j] = c2
                out[3, iv + 3 + j] = n0
                out[4, iv + 3 + j] = n1
                out[5, iv + 3 + j] = n2
        k = ints[k, 1]


@njit(**_opts)
def _rereference(E, ref, out):
    """Turn world-aligned 6-row columns (or a 6-vector as a (6, 1) view) into ``ref``."""
    if ref == REF_LOCAL:  # both blocks by C_IEᵀ
        for c in range(out.shape[1]):
            for blk in range(0, 6, 3):
                x, y, z = out[blk, c], out[blk + 1, c], out[blk + 2, c]
                for r in range(3):
                    out[blk + r, c] = E[0, r] * x + E[1, r] * y + E[2, r] * z
    elif ref == REF_WORLD:  # v_O = v_E + r_IE × ω
        e0, e1, e2 = E[0, 3], E[1, 3], E[2, 3]
        for c in range(out.shape[1]):
            c0, c1, c2 = _cross(e0, e1, e2, out[3, c], out[4, c], out[5, c])
            out[0, c] += c0
            out[1, c] += c1
            out[2, c] += c2


@njit(**_opts)
def _frame_jac1(ints, floats, fs, q, ref, out, T, E):
    st = _chain_fk(ints, floats, q, fs, T)
    _frame_from(T, fs, E)
    out[:] = 0.0
    _jac_cols(ints, floats, T, int(fs[0]), E[0, 3], E[1, 3], E[2, 3], out)
    _rereference(E, ref, out)
    return st


@njit(**_opts)
def _jac_poses1(ints, floats, fs, T, ref, out, E):
    _frame_from(T, fs, E)
    out[:] = 0.0
    _jac_cols(ints, floats, T, int(fs[0]), E[0, 3], E[1, 3], E[2, 3], out)
    _rereference(E, ref, out)


# -- velocities and acceleration drift along the chain -----------------------------------
@njit(**_opts)
def _chain_motion(ints, floats, q, v, fs, T, W):
    """Poses of body b's chain into T and, per chain body k, world-aligned (ω, v, α, a) of
    its origin into W[k] (12,) for the motion (q, v) at v̇ = 0 (a, α: the acceleration drift).
    """
    if _bad(q):
        return BAD_Q
    if _bad(v):
        return BAD_V
    ok = True
    for m in range(int(fs[13])):
        k = int(fs[14 + m])
        ok &= _pose(ints, floats, q, k, T)
        par = ints[k, 1]
        typ = ints[k, 0]
        iv = ints[k, 3]
        P = T[k]
        f = floats[k]
        if par < 0:
            w0 = w1 = w2 = v0 = v1 = v2 = 0.0
            al0 = al1 = al2 = a0 = a1 = a2 = 0.0
            d0, d1, d2 = P[0, 3], P[1, 3], P[2, 3]
        else:
            Wp = W[par]
            w0, w1, w2, v0, v1, v2 = Wp[0], Wp[1], Wp[2], Wp[3], Wp[4], Wp[5]
            al0, al1, al2, a0, a1, a2 = Wp[6], Wp[7], Wp[8], Wp[9], Wp[10], Wp[11]
            Q = T[par]
            d0, d1, d2 = P[0, 3] - Q[0, 3], P[1, 3] - Q[1, 3], P[2, 3] - Q[2, 3]
        # rigid transport from the parent origin to this origin
        x0, x1, x2 = _cross(w0, w1, w2, d0, d1, d2)
        v0 += x0
        v1 += x1
        v2 += x2
        y0, y1, y2 = _cross(al0, al1, al2, d0, d1, d2)
        z0, z1, z2 = _cross(w0, w1, w2, x0, x1, x2)
        a0 += y0 + z0
        a1 += y1 + z1
        a2 += y2 + z2
        if typ == _REVOLUTE or typ == _PRISMATIC:
            qd = v[iv]
            x, y, z = f[12], f[13], f[14]
            n0 = (P[0, 0] * x + P[0, 1] * y + P[0, 2] * z) * qd
            n1 = (P[1, 0] * x + P[1, 1] * y + P[1, 2] * z) * qd
            n2 = (P[2, 0] * x + P[2, 1] * y + P[2, 2] * z) * qd
            c0, c1, c2 = _cross(w0, w1, w2, n0, n1, n2)
            if typ == _REVOLUTE:  # ω += n q̇, α += ω_p × n q̇
                w0 += n0
                w1 += n1
                w2 += n2
                al0 += c0
                al1 += c1
                al2 += c2
            else:  # v += n q̇, a += 2 ω_p × n q̇
                v0 += n0
                v1 += n1
                v2 += n2
                a0 += 2.0 * c0
                a1 += 2.0 * c1
                a2 += 2.0 * c2
        elif typ == _FREE:
            # linear: C_IJ u_lin (J = joint frame, moving with the parent); angular: C_IB B_ω
            l0 = l1 = l2 = 0.0
            for c in range(3):
                u = v[iv + c]
                for r in range(3):
                    if par < 0:
                        cij = f[3 * r + c]
                    else:
                        Q = T[par]
                        cij = Q[r, 0] * f[c] + Q[r, 1] * f[3 + c] + Q[r, 2] * f[6 + c]
                    if r == 0:
                        l0 += cij * u
                    elif r == 1:
                        l1 += cij * u
                    else:
                        l2 += cij * u
            o0 = P[0, 0] * v[iv + 3] + P[0, 1] * v[iv + 4] + P[0, 2] * v[iv + 5]
            o1 = P[1, 0] * v[iv + 3] + P[1, 1] * v[iv + 4] + P[1, 2] * v[iv + 5]
            o2 = P[2, 0] * v[iv + 3] + P[2, 1] * v[iv + 4] + P[2, 2] * v[iv + 5]
            c0, c1, c2 = _cross(w0, w1, w2, o0, o1, o2)
            e0, e1, e2 = _cross(w0, w1, w2, l0, l1, l2)
            w0 += o0
            w1 += o1
            w2 += o2
            al0 += c0
            al1 += c1
            al2 += c2
            v0 += l0
            v1 += l1
            v2 += l2
            a0 += 2.0 * e0
            a1 += 2.0 * e1
            a2 += 2.0 * e2
        Wk = W[k]
        Wk[0], Wk[1], Wk[2], Wk[3], Wk[4], Wk[5] = w0, w1, w2, v0, v1, v2
        Wk[6], Wk[7], Wk[8], Wk[9], Wk[10], Wk[11] = al0, al1, al2, a0, a1, a2
    return OK if ok else BAD_QUAT


@njit(**_opts)
def _point_motion(W, T, b, E):
    """(ω, v, α, a) of the point E[:3, 3] fixed on body b (world frame, at v̇ = 0)."""
    if b < 0:
        return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    Wb = W[b]
    P = T[b]
    d0, d1, d2 = E[0, 3] - P[0, 3], E[1, 3] - P[1, 3], E[2, 3] - P[2, 3]
    x0, x1, x2 = _cross(Wb[0], Wb[1], Wb[2], d0, d1, d2)
    y0, y1, y2 = _cross(Wb[6], Wb[7], Wb[8], d0, d1, d2)
    z0, z1, z2 = _cross(Wb[0], Wb[1], Wb[2], x0, x1, x2)
    return ((Wb[0], Wb[1], Wb[2]), (Wb[3] + x0, Wb[4] + x1, Wb[5] + x2),
            (Wb[6], Wb[7], Wb[8]), (Wb[9] + y0 + z0, Wb[10] + y1 + z1, Wb[11] + y2 + z2))


@njit(**_opts)
def _frame_bias1(ints, floats, fs, q, v, ref, out, T, E, W):
    """out (6,) = J̇_ref q̇ for the frame fs (see frame_acceleration_bias)."""
    b = int(fs[0])
    st = _chain_motion(ints, floats, q, v, fs, T, W)
    _frame_from(T, fs, E)
    w, ve, al, a = _point_motion(W, T, b, E)
    if ref == REF_WORLD_ALIGNED:
        out[0], out[1], out[2] = a
        out[3], out[4], out[5] = al
    elif ref == REF_LOCAL:  # d/dt(C_IEᵀ w) = C_IEᵀ (ẇ − ω × w)
        c0, c1, c2 = _cross(w[0], w[1], w[2], ve[0], ve[1], ve[2])
        x0, x1, x2 = a[0] - c0, a[1] - c1, a[2] - c2
        for r in range(3):
            out[r] = E[0, r] * x0 + E[1, r] * x1 + E[2, r] * x2
            out[3 + r] = E[0, r] * al[0] + E[1, r] * al[1] + E[2, r] * al[2]
    else:  # d/dt(v_E + r_IE × ω) = a + v_E × ω + r_IE × α
        c0, c1, c2 = _cross(ve[0], ve[1], ve[2], w[0], w[1], w[2])
        x0, x1, x2 = _cross(E[0, 3], E[1, 3], E[2, 3], al[0], al[1], al[2])
        out[0], out[1], out[2] = a[0] + c0 + x0, a[1] + c1 + x1, a[2] + c2 + x2
        out[3], out[4], out[5] = al
    return st


@njit(**_opts)
def _frame_jac_dot1(ints, floats, fs, q, v, ref, out, T, E, W, J):
    """out (6, nv) = J̇_ref of frame fs; J (6, nv) receives the world-aligned J."""
    b = int(fs[0])
    st = _chain_motion(ints, floats, q, v, fs, T, W)
    _frame_from(T, fs, E)
    J[:] = 0.0
    out[:] = 0.0
    e0, e1, e2 = E[0, 3], E[1, 3], E[2, 3]
    _jac_cols(ints, floats, T, b, e0, e1, e2, J)
    w, ve, _al, _a = _point_motion(W, T, b, E)
    k = b
    while k >= 0:
        typ = ints[k, 0]
        iv = ints[k, 3]
        P = T[k]
        wk0, wk1, wk2, vk0, vk1, vk2 = W[k, 0], W[k, 1], W[k, 2], W[k, 3], W[k, 4], W[k, 5]
        # ṙ_E − ṙ_k (both world-frame velocities of points)
        dv0, dv1, dv2 = ve[0] - vk0, ve[1] - vk1, ve[2] - vk2
        d0, d1, d2 = e0 - P[0, 3], e1 - P[1, 3], e2 - P[2, 3]
        if typ == _REVOLUTE:
            n0, n1, n2 = J[3, iv], J[4, iv], J[5, iv]
            m0, m1, m2 = _cross(wk0, wk1, wk2, n0, n1, n2)  # ṅ = ω_k × n
            x0, x1, x2 = _cross(m0, m1, m2, d0, d1, d2)
            y0, y1, y2 = _cross(n0, n1, n2, dv0, dv1, dv2)
            out[0, iv], out[1, iv], out[2, iv] = x0 + y0, x1 + y1, x2 + y2
            out[3, iv], out[4, iv], out[5, iv] = m0, m1, m2
        elif typ == _PRISMATIC:
            m0, m1, m2 = _cross(wk0, wk1, wk2, J[0, iv], J[1, iv], J[2, iv])
            out[0, iv], out[1, iv], out[2, iv] = m0, m1, m2
        elif typ == _FREE:
            par = ints[k, 1]
            if par >= 0:  # d/dt C_IJ = [ω_parent]× C_IJ
                for c in range(3):
                    m0, m1, m2 = _cross(W[par, 0], W[par, 1], W[par, 2],
                                        J[0, iv + c], J[1, iv + c], J[2, iv + c])
                    out[0, iv + c], out[1, iv + c], out[2, iv + c] = m0, m1, m2
            for j in range(3):
                c = iv + 3 + j
                n0, n1, n2 = J[3, c], J[4, c], J[5, c]
                m0, m1, m2 = _cross(wk0, wk1, wk2, n0, n1, n2)
                x0, x1, x2 = _cross(m0, m1, m2, d0, d1, d2)
                y0, y1, y2 = _cross(n0, n1, n2, dv0, dv1, dv2)
                out[0, c], out[1, c], out[2, c] = x0 + y0, x1 + y1, x2 + y2
                out[3, c], out[4, c], out[5, c] = m0, m1, m2
        k = ints[k, 1]
    if ref == REF_LOCAL:  # J̇_loc = C_IEᵀ (J̇ − [ω_E]× J) per 3-row block
        for c in range(out.shape[1]):
            for blk in range(0, 6, 3):
                m0, m1, m2 = _cross(w[0], w[1], w[2], J[blk, c], J[blk + 1, c], J[blk + 2, c])
                x0 = out[blk, c] - m0
                x1 = out[blk + 1, c] - m1
                x2 = out[blk + 2, c] - m2
                for r in range(3):
                    out[blk + r, c] = E[0, r] * x0 + E[1, r] * x1 + E[2, r] * x2
    elif ref == REF_WORLD:  # J̇_P += v_E × J_R + r_IE × J̇_R
        for c in range(out.shape[1]):
            m0, m1, m2 = _cross(ve[0], ve[1], ve[2], J[3, c], J[4, c], J[5, c])
            x0, x1, x2 = _cross(e0, e1, e2, out[3, c], out[4, c], out[5, c])
            out[0, c] += m0 + x0
            out[1, c] += m1 + x1
            out[2, c] += m2 + x2
    return st


# -- centre of mass ---------------------------------------------------------------------
@njit(**_opts)
def _com1(ints, floats, q, com, J, want_j, T, ms, hs):
    """com (3,) = Σ m_i r_IS_i / M and, if want_j, J (3, nv) = Σ m_i J_P(S_i) / M.

    Subtree sums m_k = Σ m_i, h_k = Σ m_i r_IS_i over the bodies below joint k give
    J[:, k] = n_k × (h_k − m_k r_Ik) / M for a revolute joint, n_k m_k / M for a prismatic one.
    """
    st = _fk1(ints, floats, q, T)
    nb = ints.shape[0]
    for i in range(nb):
        f = floats[i]
        P = T[i]
        m = f[15]
        ms[i] = m
        for r in range(3):
            hs[i, r] = m * (P[r, 0] * f[16] + P[r, 1] * f[17] + P[r, 2] * f[18] + P[r, 3])
    mt = 0.0
    h0 = h1 = h2 = 0.0
    for i in range(nb - 1, -1, -1):
        par = ints[i, 1]
        if par >= 0:
            ms[par] += ms[i]
            hs[par, 0] += hs[i, 0]
            hs[par, 1] += hs[i, 1]
            hs[par, 2] += hs[i, 2]
        else:
            mt += ms[i]
            h0 += hs[i, 0]
            h1 += hs[i, 1]
            h2 += hs[i, 2]
    inv = 1.0 / mt if mt > 0.0 else 0.0
    com[0], com[1], com[2] = h0 * inv, h1 * inv, h2 * inv
    if not want_j:
        return st
    J[:] = 0.0
    for k in range(nb):
        typ = ints[k, 0]
        if typ == _FIXED:
            continue
        iv = ints[k, 3]
        P = T[k]
        f = floats[k]
        m = ms[k] * inv
        d0 = hs[k, 0] * inv - m * P[0, 3]
        d1 = hs[k, 1] * inv - m * P[1, 3]
        d2 = hs[k, 2] * inv - m * P[2, 3]
        if typ == _REVOLUTE or typ == _PRISMATIC:
            x, y, z = f[12], f[13], f[14]
            n0 = P[0, 0] * x + P[0, 1] * y + P[0, 2] * z
            n1 = P[1, 0] * x + P[1, 1] * y + P[1, 2] * z
            n2 = P[2, 0] * x + P[2, 1] * y + P[2, 2] * z
            if typ == _REVOLUTE:
                J[0, iv], J[1, iv], J[2, iv] = _cross(n0, n1, n2, d0, d1, d2)
            else:
                J[0, iv], J[1, iv], J[2, iv] = n0 * m, n1 * m, n2 * m
        else:
            par = ints[k, 1]
            for r in range(3):
                for c in range(3):
                    if par < 0:
                        cij = f[3 * r + c]
                    else:
                        Q = T[par]
                        cij = Q[r, 0] * f[c] + Q[r, 1] * f[3 + c] + Q[r, 2] * f[6 + c]
                    J[r, iv + c] = cij * m
            for j in range(3):
                J[0, iv + 3 + j], J[1, iv + 3 + j], J[2, iv + 3 + j] = _cross(
                    P[0, j], P[1, j], P[2, j], d0, d1, d2)
    return st


# -- plans: the fast path of forward kinematics, frame poses and frame Jacobians ----------
# A plan is one flat float64 vector built once per model (all bodies, for forward
# kinematics) or per frame (the frame's chain, root first, then the frame placement
# as a final fixed record). Header: (number of records, nv, 0, 0); then R floats
# per record:
#   kind (K_*), s (sign of an axis-aligned revolute axis), iq, iv, parent body,
#   body index, rotation flag (0: the placement rotation is the identity),
#   placement rotation (9, row-major), placement translation (3), joint axis (3).
# The kernels index q, outputs and plans with flat offsets (no views, so batches
# run without reference counting in the loop).
PLAN_H, PLAN_R = 4, 22
K_FIXED, K_RX, K_RY, K_RZ, K_REV, K_PRI, K_FREE = 0, 1, 2, 3, 4, 5, 6

# -- sin and cos without a libm call ------------------------------------------------------
# The plan kernels take sin and cos of their joint angles from robodyn.spatial._sincos (one
# definition for every layer): the argument reduction and minimax polynomials of FreeBSD's
# msun, branch-free so that the batch kernels' loops over configurations vectorize. Error
# <= 1 ulp for |x| <= SC_BIG; beyond it (and for NaN) libm's sin and cos are used instead
# (_sincos1), in single calls and batches alike, so both give identical bits.
# (imported at the top of this module; SC_BIG and _sincos are re-exported for
# dynamics._blocks.)


@njit(**_opts)
def sincos_array(x, s, c):
    """s, c = sin x, cos x elementwise (x 1-D) by the plan kernels' route (for the tests)."""
    for k in range(x.shape[0]):
        s[k], c[k] = _sincos1(x[k])


@njit(**_iopts)
def _bad_at(q, o, n):
    s = 0.0
    for k in range(o, o + n):
        s += q[k] - q[k]
    return s != 0.0


@njit(**_iopts)
def _mul(m00, m01, m02, m03, m10, m11, m12, m13, m20, m21, m22, m23,
         l00, l01, l02, l03, l10, l11, l12, l13, l20, l21, l22, l23):
    """M · L of two rigid transforms given as their top 3 × 4 blocks."""
    return (m00 * l00 + m01 * l10 + m02 * l20, m00 * l01 + m01 * l11 + m02 * l21,
            m00 * l02 + m01 * l12 + m02 * l22, m00 * l03 + m01 * l13 + m02 * l23 + m03,
            m10 * l00 + m11 * l10 + m12 * l20, m10 * l01 + m11 * l11 + m12 * l21,
            m10 * l02 + m11 * l12 + m12 * l22, m10 * l03 + m11 * l13 + m12 * l23 + m13,
            m20 * l00 + m21 * l10 + m22 * l20, m20 * l01 + m21 * l11 + m22 * l21,
            m20 * l02 + m21 * l12 + m22 * l22, m20 * l03 + m21 * l13 + m22 * l23 + m23)


@njit(**_iopts)
def _record(kind, sg, rot, a00, a01, a02, a10, a11, a12, a20, a21, a22, b0, b1, b2, x, y, z,
            qv, sc, m):
    """M · placement · T_joint for one plan record: (ok, the new 3 × 4 block M as a tuple),
    qv: the joint's (up to 7) coordinates, sc: (sin, cos) of the first (revolute joints).

    The local transform L = placement · T_joint(q) is formed first (for an axis-aligned
    revolute joint it mixes two columns of the placement rotation), then M · L. With an
    identity placement rotation an axis-aligned joint mixes two columns of M directly.
    (Arguments stay under 30: CPython passes longer calls as *args, which numba cannot
    inline.)
    """
    q0, q1, q2, q3, q4, q5, q6 = qv
    m00, m01, m02, m03, m10, m11, m12, m13, m20, m21, m22, m23 = m
    ok = True
    if kind == K_FIXED:
        pass
    elif kind <= K_REV:
        s, c = sc
        s *= sg
        if rot == 0.0 and kind != K_REV:
            m03 += m00 * b0 + m01 * b1 + m02 * b2
            m13 += m10 * b0 + m11 * b1 + m12 * b2
            m23 += m20 * b0 + m21 * b1 + m22 * b2
            if kind == K_RZ:  # columns 0, 1 rotate
                m00, m01 = c * m00 + s * m01, c * m01 - s * m00
                m10, m11 = c * m10 + s * m11, c * m11 - s * m10
                m20, m21 = c * m20 + s * m21, c * m21 - s * m20
            elif kind == K_RX:  # columns 1, 2
                m01, m02 = c * m01 + s * m02, c * m02 - s * m01
                m11, m12 = c * m11 + s * m12, c * m12 - s * m11
                m21, m22 = c * m21 + s * m22, c * m22 - s * m21
            else:  # columns 2, 0
                m02, m00 = c * m02 + s * m00, c * m00 - s * m02
                m12, m10 = c * m12 + s * m10, c * m10 - s * m12
                m22, m20 = c * m22 + s * m20, c * m20 - s * m22
            return ok, (m00, m01, m02, m03, m10, m11, m12, m13, m20, m21, m22, m23)
        if kind == K_RZ:
            a00, a01 = c * a00 + s * a01, c * a01 - s * a00
            a10, a11 = c * a10 + s * a11, c * a11 - s * a10
            a20, a21 = c * a20 + s * a21, c * a21 - s * a20
        elif kind == K_RX:
            a01, a02 = c * a01 + s * a02, c * a02 - s * a01
            a11, a12 = c * a11 + s * a12, c * a12 - s * a11
            a21, a22 = c * a21 + s * a22, c * a22 - s * a21
        elif kind == K_RY:
            a02, a00 = c * a02 + s * a00, c * a00 - s * a02
            a12, a10 = c * a12 + s * a10, c * a10 - s * a12
            a22, a20 = c * a22 + s * a20, c * a20 - s * a22
        else:  # Rodrigues: R = c I + s [n]x + (1 - c) n nᵀ (sg is 1 here)
            t = 1.0 - c
            r00, r01, r02 = c + x * x * t, x * y * t - z * s, x * z * t + y * s
            r10, r11, r12 = x * y * t + z * s, c + y * y * t, y * z * t - x * s
            r20, r21, r22 = x * z * t - y * s, y * z * t + x * s, c + z * z * t
            a00, a01, a02, _, a10, a11, a12, _, a20, a21, a22, _ = _mul(
                a00, a01, a02, 0.0, a10, a11, a12, 0.0, a20, a21, a22, 0.0,
                r00, r01, r02, 0.0, r10, r11, r12, 0.0, r20, r21, r22, 0.0)
    elif kind == K_PRI:
        x, y, z = x * q0, y * q0, z * q0
        b0 += a00 * x + a01 * y + a02 * z
        b1 += a10 * x + a11 * y + a12 * z
        b2 += a20 * x + a21 * y + a22 * z
    else:  # free joint: translation in the joint frame, then the quaternion's rotation
        b0 += a00 * q0 + a01 * q1 + a02 * q2
        b1 += a10 * q0 + a11 * q1 + a12 * q2
        b2 += a20 * q0 + a21 * q1 + a22 * q2
        w, x, y, z = q3, q4, q5, q6
        nn = w * w + x * x + y * y + z * z
        if nn < 1e-300 or nn > 1e300:  # zero, or |ξ|² overflows
            ok = False
            nn = 1.0
        s = 2.0 / nn
        r00, r01, r02 = 1.0 - s * (y * y + z * z), s * (x * y - w * z), s * (x * z + w * y)
        r10, r11, r12 = s * (x * y + w * z), 1.0 - s * (x * x + z * z), s * (y * z - w * x)
        r20, r21, r22 = s * (x * z - w * y), s * (y * z + w * x), 1.0 - s * (x * x + y * y)
        a00, a01, a02, _, a10, a11, a12, _, a20, a21, a22, _ = _mul(
            a00, a01, a02, 0.0, a10, a11, a12, 0.0, a20, a21, a22, 0.0,
            r00, r01, r02, 0.0, r10, r11, r12, 0.0, r20, r21, r22, 0.0)
    if rot == 0.0 and kind == K_FIXED:  # translation only
        m03 += m00 * b0 + m01 * b1 + m02 * b2
        m13 += m10 * b0 + m11 * b1 + m12 * b2
        m23 += m20 * b0 + m21 * b1 + m22 * b2
        return ok, (m00, m01, m02, m03, m10, m11, m12, m13, m20, m21, m22, m23)
    return ok, _mul(m00, m01, m02, m03, m10, m11, m12, m13, m20, m21, m22, m23,
                    a00, a01, a02, b0, a10, a11, a12, b1, a20, a21, a22, b2)


# The record loops below repeat the few lines that read a record instead of calling a
# helper that takes the arrays: see _iopts.
@njit(**_iopts)
def _fk_plan(p, q, qo, nq, T, to):
    """T[to:] (nb × 16) = world_T_body of every body, from the model plan p."""
    if _bad_at(q, qo, nq):
        return BAD_Q
    ok = True
    m00 = m01 = m02 = m03 = m10 = m11 = m12 = m13 = m20 = m21 = m22 = m23 = 0.0
    prev = -1
    for i in range(int(p[0])):
        o = PLAN_H + PLAN_R * i
        par = int(p[o + 4])
        if par < 0:
            m00, m01, m02, m03 = 1.0, 0.0, 0.0, 0.0
            m10, m11, m12, m13 = 0.0, 1.0, 0.0, 0.0
            m20, m21, m22, m23 = 0.0, 0.0, 1.0, 0.0
        elif par != prev:  # not the body just computed: load its pose
            a = to + 16 * par
            m00, m01, m02, m03 = T[a], T[a + 1], T[a + 2], T[a + 3]
            m10, m11, m12, m13 = T[a + 4], T[a + 5], T[a + 6], T[a + 7]
            m20, m21, m22, m23 = T[a + 8], T[a + 9], T[a + 10], T[a + 11]
        kind = p[o]
        q0 = q1 = q2 = q3 = q4 = q5 = q6 = sn = 0.0
        cs = 1.0
        if kind == K_FREE:
            k = qo + int(p[o + 2])
            q0, q1, q2, q3, q4, q5, q6 = q[k], q[k + 1], q[k + 2], q[k + 3], q[k + 4], \
                q[k + 5], q[k + 6]
        elif kind != K_FIXED:
            q0 = q[qo + int(p[o + 2])]
            if kind <= K_REV:
                sn, cs = _sincos1(q0)
        okk, mm = _record(
            kind, p[o + 1], p[o + 6], p[o + 7], p[o + 8], p[o + 9], p[o + 10], p[o + 11],
            p[o + 12], p[o + 13], p[o + 14], p[o + 15], p[o + 16], p[o + 17], p[o + 18],
            p[o + 19], p[o + 20], p[o + 21], (q0, q1, q2, q3, q4, q5, q6), (sn, cs),
            (m00, m01, m02, m03, m10, m11, m12, m13, m20, m21, m22, m23))
        m00, m01, m02, m03, m10, m11, m12, m13, m20, m21, m22, m23 = mm
        ok &= okk
        prev = int(p[o + 5])
        a = to + 16 * prev
        T[a], T[a + 1], T[a + 2], T[a + 3] = m00, m01, m02, m03
        T[a + 4], T[a + 5], T[a + 6], T[a + 7] = m10, m11, m12, m13
        T[a + 8], T[a + 9], T[a + 10], T[a + 11] = m20, m21, m22, m23
        T[a + 12], T[a + 13], T[a + 14], T[a + 15] = 0.0, 0.0, 0.0, 1.0
    return OK if ok else BAD_QUAT


@njit(**_iopts)
def _chain_plan(p, q, qo, J, jo, nv, want_j):
    """Walk the frame plan p (root first; the parent of each record is the previous one).

    Returns (status, world_T_frame's 12 entries). With ``want_j`` the joint columns
    of J[jo:] (6 × nv, row-major, zeroed by the caller) receive the world axes n_k in
    the angular rows and, temporarily, the joint origins r_Ik in the linear rows
    (for a free joint: C_IJ in the linear rows of its translation columns).
    """
    m00, m01, m02, m03 = 1.0, 0.0, 0.0, 0.0
    m10, m11, m12, m13 = 0.0, 1.0, 0.0, 0.0
    m20, m21, m22, m23 = 0.0, 0.0, 1.0, 0.0
    ok = True
    for i in range(int(p[0])):
        o = PLAN_H + PLAN_R * i
        kind = p[o]
        q0 = q1 = q2 = q3 = q4 = q5 = q6 = sn = 0.0
        cs = 1.0
        if kind == K_FREE:
            k = qo + int(p[o + 2])
            q0, q1, q2, q3, q4, q5, q6 = q[k], q[k + 1], q[k + 2], q[k + 3], q[k + 4], \
                q[k + 5], q[k + 6]
        elif kind != K_FIXED:
            q0 = q[qo + int(p[o + 2])]
            if kind <= K_REV:
                sn, cs = _sincos1(q0)
        if want_j and kind == K_FREE:  # translation columns: C_IJ = C_I,parent · C_parent,J
            c = jo + int(p[o + 3])
            a00, a01, a02, _, a10, a11, a12, _, a20, a21, a22, _ = _mul(
                m00, m01, m02, 0.0, m10, m11, m12, 0.0, m20, m21, m22, 0.0,
                p[o + 7], p[o + 8], p[o + 9], 0.0, p[o + 10], p[o + 11], p[o + 12], 0.0,
                p[o + 13], p[o + 14], p[o + 15], 0.0)
            J[c], J[c + 1], J[c + 2] = a00, a01, a02
            J[c + nv], J[c + nv + 1], J[c + nv + 2] = a10, a11, a12
            J[c + 2 * nv], J[c + 2 * nv + 1], J[c + 2 * nv + 2] = a20, a21, a22
        okk, mm = _record(
            kind, p[o + 1], p[o + 6], p[o + 7], p[o + 8], p[o + 9], p[o + 10], p[o + 11],
            p[o + 12], p[o + 13], p[o + 14], p[o + 15], p[o + 16], p[o + 17], p[o + 18],
            p[o + 19], p[o + 20], p[o + 21], (q0, q1, q2, q3, q4, q5, q6), (sn, cs),
            (m00, m01, m02, m03, m10, m11, m12, m13, m20, m21, m22, m23))
        m00, m01, m02, m03, m10, m11, m12, m13, m20, m21, m22, m23 = mm
        ok &= okk
        if want_j and kind != K_FIXED:
            c = jo + int(p[o + 3])
            if kind == K_FREE:
                c += 3
                J[c], J[c + nv], J[c + 2 * nv] = m03, m13, m23
                J[c + 1], J[c + 1 + nv], J[c + 1 + 2 * nv] = m03, m13, m23
                J[c + 2], J[c + 2 + nv], J[c + 2 + 2 * nv] = m03, m13, m23
                J[c + 3 * nv], J[c + 4 * nv], J[c + 5 * nv] = m00, m10, m20
                J[c + 1 + 3 * nv], J[c + 1 + 4 * nv], J[c + 1 + 5 * nv] = m01, m11, m21
                J[c + 2 + 3 * nv], J[c + 2 + 4 * nv], J[c + 2 + 5 * nv] = m02, m12, m22
            else:
                s = p[o + 1]
                if kind == K_RX:
                    n0, n1, n2 = m00 * s, m10 * s, m20 * s
                elif kind == K_RY:
                    n0, n1, n2 = m01 * s, m11 * s, m21 * s
                elif kind == K_RZ:
                    n0, n1, n2 = m02 * s, m12 * s, m22 * s
                else:
                    x, y, z = p[o + 19], p[o + 20], p[o + 21]
                    n0 = m00 * x + m01 * y + m02 * z
                    n1 = m10 * x + m11 * y + m12 * z
                    n2 = m20 * x + m21 * y + m22 * z
                if kind == K_PRI:
                    J[c], J[c + nv], J[c + 2 * nv] = n0, n1, n2
                else:
                    J[c], J[c + nv], J[c + 2 * nv] = m03, m13, m23
                    J[c + 3 * nv], J[c + 4 * nv], J[c + 5 * nv] = n0, n1, n2
    st = OK if ok else BAD_QUAT
    return st, m00, m01, m02, m03, m10, m11, m12, m13, m20, m21, m22, m23


@njit(**_iopts)
def _pose_plan(p, q, qo, nq, out, oo):
    """out[oo:oo + 16] = world_T_frame (4 × 4, row-major) of the frame plan p."""
    if _bad_at(q, qo, nq):
        return BAD_Q
    st, m00, m01, m02, m03, m10, m11, m12, m13, m20, m21, m22, m23 = _chain_plan(
        p, q, qo, out, oo, 0, False)
    out[oo], out[oo + 1], out[oo + 2], out[oo + 3] = m00, m01, m02, m03
    out[oo + 4], out[oo + 5], out[oo + 6], out[oo + 7] = m10, m11, m12, m13
    out[oo + 8], out[oo + 9], out[oo + 10], out[oo + 11] = m20, m21, m22, m23
    out[oo + 12], out[oo + 13], out[oo + 14], out[oo + 15] = 0.0, 0.0, 0.0, 1.0
    return st


@njit(**_iopts)
def _jac_plan(p, q, qo, nq, ref, J, jo, nv):
    """J[jo:jo + 6 nv] = the frame's geometric Jacobian (6 × nv, row-major) in ``ref``."""
    for k in range(jo, jo + 6 * nv):
        J[k] = 0.0
    if _bad_at(q, qo, nq):
        return BAD_Q
    st, m00, m01, m02, e0, m10, m11, m12, e1, m20, m21, m22, e2 = _chain_plan(
        p, q, qo, J, jo, nv, True)
    # linear rows of rotational columns: n_k × (r_IE − r_Ik)
    for i in range(int(p[0])):
        o = PLAN_H + PLAN_R * i
        kind = p[o]
        if kind == K_FIXED or kind == K_PRI:
            continue
        c = jo + int(p[o + 3])
        nc = 1
        if kind == K_FREE:
            c += 3
            nc = 3
        for j in range(c, c + nc):
            d0, d1, d2 = e0 - J[j], e1 - J[j + nv], e2 - J[j + 2 * nv]
            n0, n1, n2 = J[j + 3 * nv], J[j + 4 * nv], J[j + 5 * nv]
            J[j] = n1 * d2 - n2 * d1
            J[j + nv] = n2 * d0 - n0 * d2
            J[j + 2 * nv] = n0 * d1 - n1 * d0
    if ref == REF_LOCAL:  # both blocks by C_IEᵀ
        for j in range(jo, jo + nv):
            for blk in range(0, 6 * nv, 3 * nv):
                x, y, z = J[j + blk], J[j + blk + nv], J[j + blk + 2 * nv]
                J[j + blk] = m00 * x + m10 * y + m20 * z
                J[j + blk + nv] = m01 * x + m11 * y + m21 * z
                J[j + blk + 2 * nv] = m02 * x + m12 * y + m22 * z
    elif ref == REF_WORLD:  # v_O = v_E + r_IE × ω
        for j in range(jo, jo + nv):
            w0, w1, w2 = J[j + 3 * nv], J[j + 4 * nv], J[j + 5 * nv]
            J[j] += e1 * w2 - e2 * w1
            J[j + nv] += e2 * w0 - e0 * w2
            J[j + 2 * nv] += e0 * w1 - e1 * w0
    return st


def _flat(a):  # pragma: no cover - compiled only
    """A 1-D array as it is (any strides), a C-contiguous one as a flat view."""


@overload(_flat, inline="always")
def _flat_impl(a):
    if a.ndim == 1:
        return lambda a: a
    return lambda a: a.reshape(-1)


# Single calls and batches share these kernels: q is (nq,) (any strides: single calls are
# compiled for layout "A", see _base) or (B, nq) C-contiguous, the output (nb, 4, 4) /
# (4, 4) / (6, nv) with the same leading batch shape (B may be 0).
@njit(**_fopts)
def fk_plan(p, q, T):
    """T (…, nb, 4, 4) = world_T_body of every body for q (…, nq)."""
    nq = q.shape[-1]
    qf = _flat(q)
    Tf = T.reshape(-1)
    nt = 16 * int(p[0])
    st = OK
    for n in range(Tf.shape[0] // nt if nt else 0):
        s = _fk_plan(p, qf, n * nq, nq, Tf, n * nt)
        if s > st:
            st = s
    return st


@njit(**_fopts)
def pose_plan(p, q, out):
    """out (…, 4, 4) = world_T_frame for q (…, nq)."""
    nq = q.shape[-1]
    qf = _flat(q)
    of = out.reshape(-1)
    st = OK
    for n in range(of.shape[0] // 16):
        s = _pose_plan(p, qf, n * nq, nq, of, 16 * n)
        if s > st:
            st = s
    return st


@njit(**_fopts)
def jac_plan(p, q, ref, J):
    """J (…, 6, nv) = the frame's geometric Jacobian in ``ref`` for q (…, nq)."""
    nq = q.shape[-1]
    nv = J.shape[-1]
    qf = _flat(q)
    Jf = J.reshape(-1)
    st = OK
    if nv == 0:
        return OK
    for n in range(Jf.shape[0] // (6 * nv)):
        s = _jac_plan(p, qf, n * nq, nq, ref, Jf, 6 * nv * n, nv)
        if s > st:
            st = s
    return st


# -- batches ---------------------------------------------------------------------------
# Serial batches of frame poses, frame Jacobians and forward kinematics run as structure of
# arrays (``robodyn.kinematics._soa``: SIMD over blocks of configurations, bit-equal to the
# single calls); the parallel (opt-in) kernels below loop over configurations.
PCHUNK = 256


@njit(**_fpopts)
def fk_plan_par(p, q, T):
    """fk_plan for a (B, nq) batch, in parallel chunks of PCHUNK configurations."""
    B, nq = q.shape
    qf = q.reshape(-1)
    Tf = T.reshape(-1)
    nt = 16 * int(p[0])
    nc = (B + PCHUNK - 1) // PCHUNK
    st = np.zeros(nc, np.int64)
    for c in prange(nc):
        s = OK
        for n in range(c * PCHUNK, min(B, (c + 1) * PCHUNK)):
            s = max(s, _fk_plan(p, qf, n * nq, nq, Tf, n * nt))
        st[c] = s
    return st.max() if nc else OK


@njit(**_fpopts)
def pose_plan_par(p, q, out):
    B, nq = q.shape
    qf = q.reshape(-1)
    of = out.reshape(-1)
    nc = (B + PCHUNK - 1) // PCHUNK
    st = np.zeros(nc, np.int64)
    for c in prange(nc):
        s = OK
        for n in range(c * PCHUNK, min(B, (c + 1) * PCHUNK)):
            s = max(s, _pose_plan(p, qf, n * nq, nq, of, 16 * n))
        st[c] = s
    return st.max() if nc else OK


@njit(**_fpopts)
def jac_plan_par(p, q, ref, J):
    B, nq = q.shape
    nv = J.shape[-1]
    qf = q.reshape(-1)
    Jf = J.reshape(-1)
    nc = (B + PCHUNK - 1) // PCHUNK
    st = np.zeros(nc, np.int64)
    for c in prange(nc):
        s = OK
        for n in range(c * PCHUNK, min(B, (c + 1) * PCHUNK)):
            s = max(s, _jac_plan(p, qf, n * nq, nq, ref, Jf, 6 * nv * n, nv))
        st[c] = s
    return st.max() if nc else OK


# -- entry points: single calls ---------------------------------------------------------
# ``ws`` is a (nb + 1, 4, 4) workspace owned by the caller: body poses and the frame pose.
@njit(**_opts)
def fk(ints, floats, q, T):
    """T (nb, 4, 4) = world_T_body for every body."""
    return _fk1(ints, floats, q, T)


@njit(**_opts)
def frame_pose(ints, floats, fs, q, out, ws):
    return _frame_pose1(ints, floats, fs, q, out, ws)


@njit(**_opts)
def frame_jacobian(ints, floats, fs, q, ref, out, ws):
    return _frame_jac1(ints, floats, fs, q, ref, out, ws, ws[ints.shape[0]])


@njit(**_opts)
def jacobian_from_poses(ints, floats, fs, T, ref, out):
    """out (6, nv) from precomputed body poses T (nb, 4, 4)."""
    _jac_poses1(ints, floats, fs, T, ref, out, np.empty((4, 4)))
    return OK


@njit(**_opts)
def frame_bias(ints, floats, fs, q, v, ref, out, ws):
    nb = ints.shape[0]
    return _frame_bias1(ints, floats, fs, q, v, ref, out, ws, ws[nb], np.empty((nb, 12)))


@njit(**_opts)
def frame_jacobian_dot(ints, floats, fs, q, v, ref, out, ws):
    nb = ints.shape[0]
    return _frame_jac_dot1(ints, floats, fs, q, v, ref, out, ws, ws[nb], np.empty((nb, 12)),
                           np.empty(out.shape))


@njit(**_opts)
def com(ints, floats, q, c, J, want_j):
    nb = ints.shape[0]
    return _com1(ints, floats, q, c, J, want_j, np.empty((nb, 4, 4)), np.empty(nb),
                 np.empty((nb, 3)))


# -- entry points: batches (the loop runs compiled, in parallel chunks) ---------------------
CHUNK = 128


@njit(**_opts)
def _nchunks(n):
    return (n + CHUNK - 1) // CHUNK


@njit(**_popts)
def fk_batch(ints, floats, q, T):
    st = np.zeros(q.shape[0], np.int64)
    for n in prange(q.shape[0]):
        st[n] = _fk1(ints, floats, q[n], T[n])
    return st.max() if st.size else OK


@njit(**_popts)
def frame_pose_batch(ints, floats, fs, q, out):
    nb = ints.shape[0]
    N = q.shape[0]
    st = np.zeros(N, np.int64)
    for c in prange(_nchunks(N)):
        ws = np.empty((nb + 1, 4, 4))
        for n in range(c * CHUNK, min(N, (c + 1) * CHUNK)):
            st[n] = _frame_pose1(ints, floats, fs, q[n], out[n], ws)
    return st.max() if N else OK


@njit(**_popts)
def frame_jacobian_batch(ints, floats, fs, q, ref, out):
    nb = ints.shape[0]
    N = q.shape[0]
    st = np.zeros(N, np.int64)
    for c in prange(_nchunks(N)):
        ws = np.empty((nb + 1, 4, 4))
        for n in range(c * CHUNK, min(N, (c + 1) * CHUNK)):
            st[n] = _frame_jac1(ints, floats, fs, q[n], ref, out[n], ws, ws[nb])
    return st.max() if N else OK


@njit(**_popts)
def jacobian_from_poses_batch(ints, floats, fs, T, ref, out):
    N = T.shape[0]
    for c in prange(_nchunks(N)):
        E = np.empty((4, 4))
        for n in range(c * CHUNK, min(N, (c + 1) * CHUNK)):
            _jac_poses1(ints, floats, fs, T[n], ref, out[n], E)
    return OK


@njit(**_popts)
def frame_bias_batch(ints, floats, fs, q, v, ref, out):
    nb = ints.shape[0]
    N = q.shape[0]
    st = np.zeros(N, np.int64)
    for c in prange(_nchunks(N)):
        ws = np.empty((nb + 1, 4, 4))
        W = np.empty((nb, 12))
        for n in range(c * CHUNK, min(N, (c + 1) * CHUNK)):
            st[n] = _frame_bias1(ints, floats, fs, q[n], v[n], ref, out[n], ws, ws[nb], W)
    return st.max() if N else OK


@njit(**_popts)
def frame_jacobian_dot_batch(ints, floats, fs, q, v, ref, out):
    nb = ints.shape[0]
    N = q.shape[0]
    st = np.zeros(N, np.int64)
    for c in prange(_nchunks(N)):
        ws = np.empty((nb + 1, 4, 4))
        W = np.empty((nb, 12))
        J = np.empty(out.shape[1:])
        for n in range(c * CHUNK, min(N, (c + 1) * CHUNK)):
            st[n] = _frame_jac_dot1(ints, floats, fs, q[n], v[n], ref, out[n], ws, ws[nb], W, J)
    return st.max() if N else OK


@njit(**_popts)
def com_batch(ints, floats, q, c, J, want_j):
    nb = ints.shape[0]
    N = q.shape[0]
    st = np.zeros(N, np.int64)
    for k in prange(_nchunks(N)):
        T = np.empty((nb, 4, 4))
        ms = np.empty(nb)
        hs = np.empty((nb, 3))
        for n in range(k * CHUNK, min(N, (k + 1) * CHUNK)):
            st[n] = _com1(ints, floats, q[n], c[n], J[n], want_j, T, ms, hs)
    return st.max() if N else OK
