"""Every joint type in one place: the compiled joint interface (one dispatch per quantity).

For body i with parent λ, the joint frame J sits at the placement (E, t) in λ and the child
frame moves with the joint: C_λi = E C_J(q), λ_r_λi = t + E J_r(q). The motion subspace
S_i (6 × nv_i, (linear, angular), child coordinates) gives the joint twist v_J = S_i q̇_i,
the bias c_J = S̊_i q̇_i its apparent derivative in child coordinates (Featherstone, RBDA
§4.4). Per kind (a = F_AX1, b = F_AX2, h = F_PITCH, R(a, θ) = exp([a]× θ)):

===========  ==============  ======================  ===================================
kind         q / u           X_J:  C_J,  J_r         S (child frame)
===========  ==============  ======================  ===================================
fixed        – / –           I, 0                    –
revolute     θ / θ̇           R(a, θ), 0              (0, a)
prismatic    d / ḋ           I, a d                  (a, 0)
helical      θ / θ̇           R(a, θ), h θ a          (h a, a)
universal    θ1 θ2 / θ̇1 θ̇2   R(a, θ1) R(b, θ2), 0    (0, R_bᵀa), (0, b)
spherical    ξ / B_ω         C(ξ), 0                 (0, I)
translation  r / ṙ           I, r                    (I, 0)
planar       x y θ / ẋ ẏ θ̇   R(z, θ), (x, y, 0)      (C_Jᵀ[e_x e_y], 0), (0, e_z)
free         r ξ / I_v B_ω   C(ξ), r                 (C_Jᵀ, 0), (0, I)
===========  ==============  ======================  ===================================

c_J is zero except: universal (0, θ̇1 θ̇2 (R_bᵀa) × b); planar and free (−ω_J × v_J,lin, 0)
(the world-frame linear velocity seen from the rotating child frame). Quaternions are
normalized inside X_J. Each compiled dispatch (``jcalc``, ``jbias``, ``joint_neutral``,
``joint_integrate``, ``joint_difference``) returns a status, ``OK`` or ``BAD_KIND``; the
Python-level ``random_joint`` raises :class:`~robodyn.errors.ModelError`.

Adding a joint type: a ``K_*`` constant (and its names, nq, nv) in :mod:`.layout`, one
branch in each dispatch below, and its Pinocchio twin in ``tests/joints/_joint_trees.py``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from robodyn.errors import ModelError
from robodyn.model.joints.layout import (
    BAD_KIND,
    BAD_QUAT,
    D_I,
    D_NR,
    F_AX1,
    F_AX2,
    F_E,
    F_EA,
    F_K1,
    F_K2,
    F_PITCH,
    F_T,
    I_IQ,
    I_IV,
    I_KIND,
    I_NV,
    I_PARENT,
    K_FIXED,
    K_FREE,
    K_HELICAL,
    K_PLANAR,
    K_PRISMATIC,
    K_REVOLUTE,
    K_SPHERICAL,
    K_TRANSLATION,
    K_UNIVERSAL,
    KIND_NAMES,
    OK,
    W_C,
    W_CJ,
    W_NEXT,
    W_P,
    W_S,
)
from robodyn.spatial._sincos import sincos1

OPTS = {"cache": True, "fastmath": False, "error_model": "numpy", "nogil": True}
#: small helpers: inlined at numba's IR level (no reference counting of the arrays they index)
IOPTS = {**OPTS, "inline": "always"}


@njit(**OPTS)
def rodrigues(a0, a1, a2, th):
    """R(a, θ) = I + sin θ [a]× + (1 − cos θ) [a]×², row-major (9 scalars)."""
    s, c = sincos1(th)
    k = 1.0 - c
    return (c + k * a0 * a0, k * a0 * a1 - s * a2, k * a0 * a2 + s * a1,
            k * a0 * a1 + s * a2, c + k * a1 * a1, k * a1 * a2 - s * a0,
            k * a0 * a2 - s * a1, k * a1 * a2 + s * a0, c + k * a2 * a2)


@njit(**OPTS)
def quat_rotmat(w, x, y, z):
    """C(ξ/|ξ|) = (2ξ0² − 1) I + 2ξ0 [ξ̌]× + 2 ξ̌ ξ̌ᵀ (9 scalars, row-major)."""
    n = w * w + x * x + y * y + z * z
    s = 2.0 / n
    return (1.0 - s * (y * y + z * z), s * (x * y - w * z), s * (x * z + w * y),
            s * (x * y + w * z), 1.0 - s * (x * x + z * z), s * (y * z - w * x),
            s * (x * z - w * y), s * (y * z + w * x), 1.0 - s * (x * x + y * y))


@njit(**IOPTS)
def _set_s(ws, i, k, l0, l1, l2, a0, a1, a2):
    o = W_S + 6 * k
    ws[i, o] = l0
    ws[i, o + 1] = l1
    ws[i, o + 2] = l2
    ws[i, o + 3] = a0
    ws[i, o + 4] = a1
    ws[i, o + 5] = a2


@njit(**IOPTS)
def jcalc(mi, mf, i, q, ws, want_s):
    """X_λi(q) → ws[i, W_C:W_P+3] and, if ``want_s``, S_i → ws[i, W_S:]; returns a status."""
    kind = int(mi[i, D_I + I_KIND])
    iq = int(mi[i, D_I + I_IQ])
    c00 = c11 = c22 = 1.0
    c01 = c02 = c10 = c12 = c20 = c21 = 0.0
    r0 = r1 = r2 = 0.0
    if kind == K_REVOLUTE or kind == K_HELICAL:  # C = E + sin θ E[a]× + (1 − cos θ) E[a]×²
        th = q[iq]
        sn, cs = sincos1(th)
        k = 1.0 - cs
        for m in range(9):
            ws[i, W_C + m] = mf[i, F_E + m] + sn * mf[i, F_K1 + m] + k * mf[i, F_K2 + m]
        h = 0.0
        if kind == K_HELICAL:
            h = mf[i, F_PITCH]
        for m in range(3):
            ws[i, W_P + m] = mf[i, F_T + m] + h * th * mf[i, F_EA + m]
        if want_s:
            a0, a1, a2 = mf[i, F_AX1], mf[i, F_AX1 + 1], mf[i, F_AX1 + 2]
            _set_s(ws, i, 0, h * a0, h * a1, h * a2, a0, a1, a2)
        return OK
    elif kind == K_PRISMATIC:
        a0, a1, a2 = mf[i, F_AX1], mf[i, F_AX1 + 1], mf[i, F_AX1 + 2]
        d = q[iq]
        r0, r1, r2 = a0 * d, a1 * d, a2 * d
        if want_s:
            _set_s(ws, i, 0, a0, a1, a2, 0.0, 0.0, 0.0)
    elif kind == K_FIXED:
        pass
    elif kind == K_FREE or kind == K_SPHERICAL:
        k = iq + 3 if kind == K_FREE else iq
        if kind == K_FREE:
            r0, r1, r2 = q[iq], q[iq + 1], q[iq + 2]
        c00, c01, c02, c10, c11, c12, c20, c21, c22 = quat_rotmat(q[k], q[k + 1], q[k + 2],
                                                                  q[k + 3])
        if want_s:
            j = 0
            if kind == K_FREE:  # linear columns: C_Jᵀ e_k
                _set_s(ws, i, 0, c00, c01, c02, 0.0, 0.0, 0.0)
                _set_s(ws, i, 1, c10, c11, c12, 0.0, 0.0, 0.0)
                _set_s(ws, i, 2, c20, c21, c22, 0.0, 0.0, 0.0)
                j = 3
            _set_s(ws, i, j, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0)
            _set_s(ws, i, j + 1, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0)
            _set_s(ws, i, j + 2, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
    elif kind == K_TRANSLATION:
        r0, r1, r2 = q[iq], q[iq + 1], q[iq + 2]
        if want_s:
            _set_s(ws, i, 0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0)
            _set_s(ws, i, 1, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0)
            _set_s(ws, i, 2, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0)
    elif kind == K_PLANAR:
        r0, r1 = q[iq], q[iq + 1]
        s, c = sincos1(q[iq + 2])
        c00, c01, c10, c11 = c, -s, s, c
        if want_s:
            _set_s(ws, i, 0, c, -s, 0.0, 0.0, 0.0, 0.0)
            _set_s(ws, i, 1, s, c, 0.0, 0.0, 0.0, 0.0)
            _set_s(ws, i, 2, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
    elif kind == K_UNIVERSAL:
        a0, a1, a2 = mf[i, F_AX1], mf[i, F_AX1 + 1], mf[i, F_AX1 + 2]
        b0, b1, b2 = mf[i, F_AX2], mf[i, F_AX2 + 1], mf[i, F_AX2 + 2]
        x00, x01, x02, x10, x11, x12, x20, x21, x22 = rodrigues(a0, a1, a2, q[iq])
        y00, y01, y02, y10, y11, y12, y20, y21, y22 = rodrigues(b0, b1, b2, q[iq + 1])
        c00 = x00 * y00 + x01 * y10 + x02 * y20
        c01 = x00 * y01 + x01 * y11 + x02 * y21
        c02 = x00 * y02 + x01 * y12 + x02 * y22
        c10 = x10 * y00 + x11 * y10 + x12 * y20
        c11 = x10 * y01 + x11 * y11 + x12 * y21
        c12 = x10 * y02 + x11 * y12 + x12 * y22
        c20 = x20 * y00 + x21 * y10 + x22 * y20
        c21 = x20 * y01 + x21 * y11 + x22 * y21
        c22 = x20 * y02 + x21 * y12 + x22 * y22
        if want_s:  # R_bᵀ a
            _set_s(ws, i, 0, 0.0, 0.0, 0.0, y00 * a0 + y10 * a1 + y20 * a2,
                   y01 * a0 + y11 * a1 + y21 * a2, y02 * a0 + y12 * a1 + y22 * a2)
            _set_s(ws, i, 1, 0.0, 0.0, 0.0, b0, b1, b2)
    else:
        return BAD_KIND
    # compose with the placement: C = E C_J, p = t + E r
    e00, e01, e02 = mf[i, F_E], mf[i, F_E + 1], mf[i, F_E + 2]
    e10, e11, e12 = mf[i, F_E + 3], mf[i, F_E + 4], mf[i, F_E + 5]
    e20, e21, e22 = mf[i, F_E + 6], mf[i, F_E + 7], mf[i, F_E + 8]
    ws[i, W_C] = e00 * c00 + e01 * c10 + e02 * c20
    ws[i, W_C + 1] = e00 * c01 + e01 * c11 + e02 * c21
    ws[i, W_C + 2] = e00 * c02 + e01 * c12 + e02 * c22
    ws[i, W_C + 3] = e10 * c00 + e11 * c10 + e12 * c20
    ws[i, W_C + 4] = e10 * c01 + e11 * c11 + e12 * c21
    ws[i, W_C + 5] = e10 * c02 + e11 * c12 + e12 * c22
    ws[i, W_C + 6] = e20 * c00 + e21 * c10 + e22 * c20
    ws[i, W_C + 7] = e20 * c01 + e21 * c11 + e22 * c21
    ws[i, W_C + 8] = e20 * c02 + e21 * c12 + e22 * c22
    ws[i, W_P] = mf[i, F_T] + e00 * r0 + e01 * r1 + e02 * r2
    ws[i, W_P + 1] = mf[i, F_T + 1] + e10 * r0 + e11 * r1 + e12 * r2
    ws[i, W_P + 2] = mf[i, F_T + 2] + e20 * r0 + e21 * r1 + e22 * r2
    return OK


@njit(**IOPTS)
def jbias(mi, mf, i, v, ws):
    """c_J = S̊_i q̇_i → ws[i, W_CJ:W_CJ+6] (S_i must be in ws); returns a status."""
    kind = int(mi[i, D_I + I_KIND])
    for k in range(6):
        ws[i, W_CJ + k] = 0.0
    if kind == K_FREE or kind == K_PLANAR:
        iv = int(mi[i, D_I + I_IV])
        l0 = l1 = l2 = 0.0
        for k in range(3):  # v_J,lin = S_lin u_lin
            o = W_S + 6 * k
            u = v[iv + k]
            l0 += ws[i, o] * u
            l1 += ws[i, o + 1] * u
            l2 += ws[i, o + 2] * u
        if kind == K_FREE:
            w0, w1, w2 = v[iv + 3], v[iv + 4], v[iv + 5]
        else:
            w0, w1, w2 = 0.0, 0.0, v[iv + 2]
        ws[i, W_CJ] = -(w1 * l2 - w2 * l1)
        ws[i, W_CJ + 1] = -(w2 * l0 - w0 * l2)
        ws[i, W_CJ + 2] = -(w0 * l1 - w1 * l0)
    elif kind == K_UNIVERSAL:
        iv = int(mi[i, D_I + I_IV])
        t = v[iv] * v[iv + 1]
        s0, s1, s2 = ws[i, W_S + 3], ws[i, W_S + 4], ws[i, W_S + 5]
        b0, b1, b2 = mf[i, F_AX2], mf[i, F_AX2 + 1], mf[i, F_AX2 + 2]
        ws[i, W_CJ + 3] = t * (s1 * b2 - s2 * b1)
        ws[i, W_CJ + 4] = t * (s2 * b0 - s0 * b2)
        ws[i, W_CJ + 5] = t * (s0 * b1 - s1 * b0)
    elif (kind == K_REVOLUTE or kind == K_PRISMATIC or kind == K_FIXED or kind == K_HELICAL
          or kind == K_SPHERICAL or kind == K_TRANSLATION):
        pass
    else:
        return BAD_KIND
    return OK


@njit(**IOPTS)
def s_mul(mi, ws, i, v, out, oc):
    """S_i q̇_i → out[i, oc:oc+6] (joint-agnostic: the stored columns of S)."""
    iv = int(mi[i, D_I + I_IV])
    x0 = x1 = x2 = x3 = x4 = x5 = 0.0
    for k in range(int(mi[i, D_I + I_NV])):
        o = W_S + 6 * k
        u = v[iv + k]
        x0 += ws[i, o] * u
        x1 += ws[i, o + 1] * u
        x2 += ws[i, o + 2] * u
        x3 += ws[i, o + 3] * u
        x4 += ws[i, o + 4] * u
        x5 += ws[i, o + 5] * u
    out[i, oc] = x0
    out[i, oc + 1] = x1
    out[i, oc + 2] = x2
    out[i, oc + 3] = x3
    out[i, oc + 4] = x4
    out[i, oc + 5] = x5


@njit(**IOPTS)
def st_mul(mi, ws, i, fc, tau):
    """S_iᵀ f → tau[iv_i:iv_i+nv_i] with f = ws[i, fc:fc+6]."""
    iv = int(mi[i, D_I + I_IV])
    for k in range(int(mi[i, D_I + I_NV])):
        o = W_S + 6 * k
        s = 0.0
        for c in range(6):
            s += ws[i, o + c] * ws[i, fc + c]
        tau[iv + k] = s


@njit(**OPTS)
def joint_transforms(d, q, want_s, b):
    """``jcalc`` of every body (b < 0) or of the chain of body row b (b = 0: none), root
    first, the chain listed in the ``W_NEXT`` column (d[0, W_NEXT] = n, d[k, W_NEXT] = the
    k-th row, k = 1 … n: no dependent loads), d the model array: the one place the kernels
    compute joint quantities (``jcalc`` is inlined here only, at one call site). A plain
    call that takes two arrays (each array a call takes costs reference counting)."""
    if b < 0:
        n = int(d[0, D_NR]) - 1
    else:
        n = 0
        i = b
        while i > 0:
            n += 1
            i = int(d[i, D_I + I_PARENT])
        k = n
        i = b
        while i > 0:
            d[k, W_NEXT] = i
            k -= 1
            i = int(d[i, D_I + I_PARENT])
    d[0, W_NEXT] = n
    for k in range(1, n + 1):
        i = k if b < 0 else int(d[k, W_NEXT])
        st = jcalc(d, d, i, q, d, want_s)
        if st != OK:
            return st
    return OK


@njit(**OPTS)
def joint_biases(d, v):
    """``jbias`` (c_J) of every body; S must be in d (``joint_transforms`` with want_s)."""
    for i in range(1, int(d[0, D_NR])):
        st = jbias(d, d, i, v, d)
        if st != OK:
            return st
    return OK


# -- configuration space ---------------------------------------------------------------------
@njit(**OPTS)
def _quat_exp(w0, w1, w2):
    """exp(ω) = (cos(|ω|/2), sin(|ω|/2) ω/|ω|) (Taylor series near 0)."""
    th2 = w0 * w0 + w1 * w1 + w2 * w2
    if th2 < 1e-16:
        s = 0.5 - th2 / 48.0
        return 1.0 - th2 / 8.0, s * w0, s * w1, s * w2
    th = math.sqrt(th2)
    s = math.sin(0.5 * th) / th
    return math.cos(0.5 * th), s * w0, s * w1, s * w2


@njit(**OPTS)
def _quat_mul(a0, a1, a2, a3, b0, b1, b2, b3):
    return (a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3, a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
            a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1, a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0)


@njit(**OPTS)
def _quat_log(w, x, y, z):
    """log(ξ) = θ n with ξ = (cos θ/2, sin θ/2 n), the shortest rotation (θ ≤ π)."""
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    s = math.sqrt(x * x + y * y + z * z)
    if s < 1e-12:
        f = 2.0 / w
    else:
        f = 2.0 * math.atan2(s, w) / s
    return f * x, f * y, f * z


@njit(**OPTS)
def joint_neutral(kind, q, iq):
    """The joint's neutral coordinates (zero, identity quaternion) → q[iq:]."""
    if kind == K_FREE or kind == K_SPHERICAL:
        k = iq + 3 if kind == K_FREE else iq
        for j in range(iq, k):
            q[j] = 0.0
        q[k], q[k + 1], q[k + 2], q[k + 3] = 1.0, 0.0, 0.0, 0.0
    elif kind == K_FIXED:
        pass
    elif kind == K_REVOLUTE or kind == K_PRISMATIC or kind == K_HELICAL:
        q[iq] = 0.0
    elif kind == K_UNIVERSAL:
        q[iq] = q[iq + 1] = 0.0
    elif kind == K_TRANSLATION or kind == K_PLANAR:
        q[iq] = q[iq + 1] = q[iq + 2] = 0.0
    else:
        return BAD_KIND
    return OK


@njit(**OPTS)
def joint_integrate(kind, q, iq, v, iv, dt, out):
    """out[iq:] = q ⊕ v dt: Euclidean, except ξ ← ξ ⊗ exp(B_ω dt) (then normalized)."""
    if kind == K_FREE or kind == K_SPHERICAL:
        k = iq
        if kind == K_FREE:
            for j in range(3):
                out[iq + j] = q[iq + j] + v[iv + j] * dt
            k, iv = iq + 3, iv + 3
        e0, e1, e2, e3 = _quat_exp(v[iv] * dt, v[iv + 1] * dt, v[iv + 2] * dt)
        x0, x1, x2, x3 = _quat_mul(q[k], q[k + 1], q[k + 2], q[k + 3], e0, e1, e2, e3)
        n = math.sqrt(x0 * x0 + x1 * x1 + x2 * x2 + x3 * x3)
        if n < 1e-12:
            return BAD_QUAT
        out[k], out[k + 1], out[k + 2], out[k + 3] = x0 / n, x1 / n, x2 / n, x3 / n
    elif kind == K_FIXED:
        pass
    elif (kind == K_REVOLUTE or kind == K_PRISMATIC or kind == K_HELICAL or kind == K_UNIVERSAL
          or kind == K_TRANSLATION or kind == K_PLANAR):
        n = 1 if kind <= K_PRISMATIC or kind == K_HELICAL else (2 if kind == K_UNIVERSAL else 3)
        for j in range(n):
            out[iq + j] = q[iq + j] + v[iv + j] * dt
    else:
        return BAD_KIND
    return OK


@njit(**OPTS)
def joint_difference(kind, q0, q1, iq, iv, out):
    """out[iv:] = q1 ⊖ q0, so that q0 ⊕ out = q1: log(ξ0⁻¹ ⊗ ξ1) for quaternions."""
    if kind == K_FREE or kind == K_SPHERICAL:
        k, o = iq, iv
        if kind == K_FREE:
            for j in range(3):
                out[iv + j] = q1[iq + j] - q0[iq + j]
            k, o = iq + 3, iv + 3
        n0 = math.sqrt(q0[k] ** 2 + q0[k + 1] ** 2 + q0[k + 2] ** 2 + q0[k + 3] ** 2)
        n1 = math.sqrt(q1[k] ** 2 + q1[k + 1] ** 2 + q1[k + 2] ** 2 + q1[k + 3] ** 2)
        if n0 < 1e-12 or n1 < 1e-12:
            return BAD_QUAT
        r0, r1, r2, r3 = _quat_mul(q0[k] / n0, -q0[k + 1] / n0, -q0[k + 2] / n0,
                                   -q0[k + 3] / n0, q1[k] / n1, q1[k + 1] / n1,
                                   q1[k + 2] / n1, q1[k + 3] / n1)
        out[o], out[o + 1], out[o + 2] = _quat_log(r0, r1, r2, r3)
    elif kind == K_FIXED:
        pass
    elif (kind == K_REVOLUTE or kind == K_PRISMATIC or kind == K_HELICAL or kind == K_UNIVERSAL
          or kind == K_TRANSLATION or kind == K_PLANAR):
        n = 1 if kind <= K_PRISMATIC or kind == K_HELICAL else (2 if kind == K_UNIVERSAL else 3)
        for j in range(n):
            out[iv + j] = q1[iq + j] - q0[iq + j]
    else:
        return BAD_KIND
    return OK


@njit(**OPTS)
def configuration_op(mi, op, q0, q1, v, dt, out):
    """Whole-model neutral (op 0), integrate (1: q0 ⊕ v dt) or difference (2: q1 ⊖ q0)."""
    for i in range(1, mi.shape[0]):
        kind, iq, iv = mi[i, I_KIND], mi[i, I_IQ], mi[i, I_IV]
        if op == 0:
            st = joint_neutral(kind, out, iq)
        elif op == 1:
            st = joint_integrate(kind, q0, iq, v, iv, dt, out)
        else:
            st = joint_difference(kind, q0, q1, iq, iv, out)
        if st != OK:
            return st
    return OK


# -- random configurations (Python level: numpy's Generator) -----------------------------------
def _uniform(rng, lo, hi, bound):
    lo = np.where(np.isfinite(lo) & (lo > -1e10), lo, -bound)
    hi = np.where(np.isfinite(hi) & (hi < 1e10), hi, bound)
    return rng.uniform(lo, hi)


def _quat(rng) -> np.ndarray:
    x = rng.normal(size=4)
    x /= np.linalg.norm(x)
    return x if x[0] >= 0 else -x


def random_joint(kind: int, lower, upper, rng) -> np.ndarray:
    """One joint's random coordinates: uniform within finite limits ([-π, π] for unbounded
    angles, [-1, 1] for unbounded lengths), quaternions uniform on S³ with ξ0 ≥ 0."""
    if kind == K_FIXED:
        return np.zeros(0)
    if kind in (K_REVOLUTE, K_HELICAL, K_UNIVERSAL):
        return _uniform(rng, lower, upper, np.pi)
    if kind in (K_PRISMATIC, K_TRANSLATION):
        return _uniform(rng, lower, upper, 1.0)
    if kind == K_PLANAR:
        return _uniform(rng, lower, upper, np.array([1.0, 1.0, np.pi]))
    if kind == K_SPHERICAL:
        return _quat(rng)
    if kind == K_FREE:
        return np.concatenate((_uniform(rng, lower[:3], upper[:3], 1.0), _quat(rng)))
    raise ModelError(f"unknown joint kind {kind!r}; the kinds are: " + ", ".join(KIND_NAMES))
