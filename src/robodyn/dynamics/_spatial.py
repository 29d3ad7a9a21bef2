"""The packed model vector of the dynamics kernels, and their scalar spatial algebra.

Spatial vectors are ordered (linear, angular), matching J = [J_P; J_R]:
a twist is (v, ω) of a body frame's origin, a wrench is (f, n) about that
origin, both in the body frame's coordinates. For body i with parent λ the
joint gives C = C_λi and p = λ_r_λi (the body origin in the parent frame):

    motion parent → child:  ω_i = Cᵀ ω_λ,  v_i = Cᵀ (v_λ + ω_λ × p)
    force  child → parent:  f_λ = C f_i,   n_λ = C n_i + p × (C f_i)

A rigid-body inertia about the body origin is kept as (m, h = m c, Θ_O) and acts as
f = m a − h × α, n = h × a + Θ_O α (c = B_r_BS, Θ_O = Θ_S + m [c]×ᵀ[c]×).

Everything a kernel needs about a model is one float64 vector ``P`` (built once per
model by :func:`plan`): a header, one record per body, then scratch space that
single calls use as their workspace (kernels hold the GIL, so one per model is
enough; batches allocate their own). Kernels index it, and q, v, outputs, with
flat offsets: no array views and no helpers taking arrays in the hot loops (each
costs reference counting), and the helpers here take and return scalars only.

The kernels that embed these helpers are recompiled when this file changes (robodyn's
cache stamps cover every module a kernel imports: ``robodyn._numba_cache``).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from robodyn.kinematics._core import SC_BIG, _sincos, _sincos1  # noqa: F401 (re-exported)
from robodyn.model.model import (
    F_ARMATURE,
    F_AXIS,
    F_COM,
    F_DAMPING,
    F_INERTIA,
    F_MASS,
    F_POS,
    F_ROT,
)

# Compiler options of every kernel: numpy's error model (no ZeroDivisionError branches) and
# no fast-math at all: with FMA contraction the single-call, serial and parallel kernels
# (the same state function inlined into different code) differed in the last bits, and
# batched must equal looped exactly. Helpers are inlined at numba's IR level so that the
# arrays they index cost no reference counting.
OPTS = {"cache": True, "fastmath": False, "error_model": "numpy"}
POPTS = {**OPTS, "parallel": True}
IOPTS = {**OPTS, "inline": "always"}

# Status codes returned by the kernels (0 = fine); the wrappers turn them into errors.
OK, BAD_Q, BAD_V, BAD_A, BAD_FEXT, BAD_QUAT, NOT_PD, OVERFLOW = 0, 1, 2, 3, 4, 5, 6, 7

# Mode bits understood by the kernels.
USE_V, USE_A, USE_GRAVITY, USE_DAMPING, USE_FEXT, WORLD_OUT = 1, 2, 4, 8, 16, 32

# -- the plan: header, records, scratch ----------------------------------------------------
# header: nb, nq, nv, scratch offset, gravity (3), number of free joints
H = 8
# record of body i at H + R i:
#   0 kind, 1 axis sign s (principal axes), 2 parent, 3 iq, 4 iv, 5 nv of the joint,
#   6-14 placement rotation E = C_λ,joint (row-major), 15-17 placement translation t,
#   18-20 joint axis n, 21 m, 22-24 h = m c, 25-30 Θ_O (xx, yy, zz, xy, xz, yz),
#   31 armature, 32 damping
R = 34
K_FIXED, K_RX, K_RY, K_RZ, K_REV, K_PRI, K_FREE = 0, 1, 2, 3, 4, 5, 6
# scratch per body (the largest any kernel uses: ABA) and shared
WB = 160
WSH = 96


def plan(model) -> np.ndarray:
    """The packed model vector P of ``model`` (see the layout above), scratch included."""
    core = model.core
    ints, fl = core.ints, core.floats
    nb, nq, nv = ints.shape[0], core.nq, core.nv
    n_scratch = WB * nb + WSH + 2 * nv * nv + 2 * nv
    P = np.zeros(H + R * nb + n_scratch)
    P[0], P[1], P[2], P[3] = nb, nq, nv, H + R * nb
    P[4:7] = core.gravity
    for i in range(nb):
        typ, par, iq, iv = (int(x) for x in ints[i])
        f = fl[i]
        o = H + R * i
        x, y, z = (float(u) for u in f[F_AXIS])
        s = 1.0
        if typ == 1:
            if y == 0.0 and z == 0.0 and abs(x) == 1.0:
                kind, s = K_RX, x
            elif x == 0.0 and z == 0.0 and abs(y) == 1.0:
                kind, s = K_RY, y
            elif x == 0.0 and y == 0.0 and abs(z) == 1.0:
                kind, s = K_RZ, z
            else:
                kind = K_REV
        else:
            kind = {0: K_FIXED, 2: K_PRI, 3: K_FREE}[typ]
        P[o : o + 6] = kind, s, par, iq, iv, {0: 0, 1: 1, 2: 1, 3: 6}[typ]
        P[o + 6 : o + 15] = f[F_ROT]
        P[o + 15 : o + 18] = f[F_POS]
        P[o + 18 : o + 21] = f[F_AXIS]
        m = float(f[F_MASS])
        c = np.asarray(f[F_COM], dtype=float)
        Th = np.asarray(f[F_INERTIA], dtype=float).reshape(3, 3)
        ThO = Th + m * (float(c @ c) * np.eye(3) - np.outer(c, c))
        P[o + 21] = m
        P[o + 22 : o + 25] = m * c
        P[o + 25 : o + 31] = (ThO[0, 0], ThO[1, 1], ThO[2, 2], ThO[0, 1], ThO[0, 2], ThO[1, 2])
        P[o + 31] = f[F_ARMATURE]
        P[o + 32] = f[F_DAMPING]
    P[7] = sum(1 for i in range(nb) if ints[i, 0] == 3)
    return P


# -- checks ---------------------------------------------------------------------------------
@njit(**IOPTS)
def bad(x, o, n):
    """True if x[o : o + n] holds NaN or infinity."""
    s = 0.0
    for k in range(o, o + n):
        s += x[k] - x[k]
    return s != 0.0


@njit(**IOPTS)
def bad_quat(P, q, qo):
    """True if a free joint's quaternion in q[qo:] has (almost) zero norm, or so large a norm
    that |ξ|² overflows (entries ≥ ~1e150): normalizing it would give NaN."""
    if P[7] == 0.0:
        return False
    for i in range(int(P[0])):
        o = H + R * i
        if P[o] == K_FREE:
            k = qo + int(P[o + 3]) + 3
            n2 = q[k] ** 2 + q[k + 1] ** 2 + q[k + 2] ** 2 + q[k + 3] ** 2
            if n2 < 1e-12 or n2 > 1e300:
                return True
    return False


@njit(**IOPTS)
def check_q(P, q, qo):
    if bad(q, qo, int(P[1])):
        return BAD_Q
    if bad_quat(P, q, qo):
        return BAD_QUAT
    return OK


# -- joint transforms -----------------------------------------------------------------------
@njit(**IOPTS)
def joint_transform(P, o, kind, q, iq):
    """C = C_λi (row-major, 9) and p = λ_r_λi (3) of the record at o, joint coordinates q[iq:].

    T_λi = T_placement · T_joint(q): a rotation about (revolute) or translation along
    (prismatic) the unit axis, or (r, ξ) for a free joint (ξ normalized). A principal
    axis ±e_k mixes two columns of the placement rotation. sin and cos come from the
    kinematics' branch-free ``_sincos1`` (libm's past |q| = 1e5 and for NaN), which the
    batch kernels evaluate in SIMD lanes, so single and batched calls give the same bits.
    :func:`joint_core` is the same arithmetic on scalars for the batch kernels (kept
    separate: the single-state kernels ran 10–25 % slower through it; sin and cos before
    the branches on the kind, one inlined copy, run as fast as libm's).
    """
    e00, e01, e02 = P[o + 6], P[o + 7], P[o + 8]
    e10, e11, e12 = P[o + 9], P[o + 10], P[o + 11]
    e20, e21, e22 = P[o + 12], P[o + 13], P[o + 14]
    t0, t1, t2 = P[o + 15], P[o + 16], P[o + 17]
    s = 0.0
    c = 1.0
    if kind == K_RZ or kind == K_RX or kind == K_RY or kind == K_REV:
        s, c = _sincos1(q[iq])
    if kind == K_RZ:
        s = s * P[o + 1]
        return (c * e00 + s * e01, c * e01 - s * e00, e02,
                c * e10 + s * e11, c * e11 - s * e10, e12,
                c * e20 + s * e21, c * e21 - s * e20, e22, t0, t1, t2)
    if kind == K_RX:
        s = s * P[o + 1]
        return (e00, c * e01 + s * e02, c * e02 - s * e01,
                e10, c * e11 + s * e12, c * e12 - s * e11,
                e20, c * e21 + s * e22, c * e22 - s * e21, t0, t1, t2)
    if kind == K_RY:
        s = s * P[o + 1]
        return (c * e00 - s * e02, e01, c * e02 + s * e00,
                c * e10 - s * e12, e11, c * e12 + s * e10,
                c * e20 - s * e22, e21, c * e22 + s * e20, t0, t1, t2)
    if kind == K_FIXED:
        return e00, e01, e02, e10, e11, e12, e20, e21, e22, t0, t1, t2
    if kind == K_PRI:
        d = q[iq]
        x, y, z = P[o + 18] * d, P[o + 19] * d, P[o + 20] * d
        return (e00, e01, e02, e10, e11, e12, e20, e21, e22,
                t0 + e00 * x + e01 * y + e02 * z, t1 + e10 * x + e11 * y + e12 * z,
                t2 + e20 * x + e21 * y + e22 * z)
    if kind == K_REV:
        x, y, z = P[o + 18], P[o + 19], P[o + 20]
        t = 1.0 - c
        r00, r01, r02 = c + t * x * x, t * x * y - s * z, t * x * z + s * y
        r10, r11, r12 = t * x * y + s * z, c + t * y * y, t * y * z - s * x
        r20, r21, r22 = t * x * z - s * y, t * y * z + s * x, c + t * z * z
    else:  # free: r = q[iq : iq + 3], ξ = q[iq + 3 : iq + 7] (w, x, y, z)
        w, x, y, z = q[iq + 3], q[iq + 4], q[iq + 5], q[iq + 6]
        s = 2.0 / (w * w + x * x + y * y + z * z)
        r00, r01, r02 = 1 - s * (y * y + z * z), s * (x * y - w * z), s * (x * z + w * y)
        r10, r11, r12 = s * (x * y + w * z), 1 - s * (x * x + z * z), s * (y * z - w * x)
        r20, r21, r22 = s * (x * z - w * y), s * (y * z + w * x), 1 - s * (x * x + y * y)
        x, y, z = q[iq], q[iq + 1], q[iq + 2]
        t0 += e00 * x + e01 * y + e02 * z
        t1 += e10 * x + e11 * y + e12 * z
        t2 += e20 * x + e21 * y + e22 * z
    return (e00 * r00 + e01 * r10 + e02 * r20, e00 * r01 + e01 * r11 + e02 * r21,
            e00 * r02 + e01 * r12 + e02 * r22,
            e10 * r00 + e11 * r10 + e12 * r20, e10 * r01 + e11 * r11 + e12 * r21,
            e10 * r02 + e11 * r12 + e12 * r22,
            e20 * r00 + e21 * r10 + e22 * r20, e20 * r01 + e21 * r11 + e22 * r21,
            e20 * r02 + e21 * r12 + e22 * r22, t0, t1, t2)


@njit(**IOPTS)
def joint_core(kind, sg, e00, e01, e02, e10, e11, e12, e20, e21, e22, t0, t1, t2,
               x, y, z, c, s, q0, q1, q2, q3, q4, q5, q6):
    """joint_transform on scalars: placement E, t, axis (x, y, z), axis sign sg, the joint
    angle's c = cos, s = sin (revolute), q0 (prismatic: the displacement) or q0 … q6
    (free: r, ξ). Branches on ``kind`` only, so with ``kind`` a constant it is straight-line
    code that a loop over the states of a batch vectorizes."""
    if kind == K_RZ:
        s = s * sg
        return (c * e00 + s * e01, c * e01 - s * e00, e02,
                c * e10 + s * e11, c * e11 - s * e10, e12,
                c * e20 + s * e21, c * e21 - s * e20, e22, t0, t1, t2)
    if kind == K_RX:
        s = s * sg
        return (e00, c * e01 + s * e02, c * e02 - s * e01,
                e10, c * e11 + s * e12, c * e12 - s * e11,
                e20, c * e21 + s * e22, c * e22 - s * e21, t0, t1, t2)
    if kind == K_RY:
        s = s * sg
        return (c * e00 - s * e02, e01, c * e02 + s * e00,
                c * e10 - s * e12, e11, c * e12 + s * e10,
                c * e20 - s * e22, e21, c * e22 + s * e20, t0, t1, t2)
    if kind == K_FIXED:
        return e00, e01, e02, e10, e11, e12, e20, e21, e22, t0, t1, t2
    if kind == K_PRI:
        d = q0
        x, y, z = x * d, y * d, z * d
        return (e00, e01, e02, e10, e11, e12, e20, e21, e22,
                t0 + e00 * x + e01 * y + e02 * z, t1 + e10 * x + e11 * y + e12 * z,
                t2 + e20 * x + e21 * y + e22 * z)
    if kind == K_REV:
        t = 1.0 - c
        r00, r01, r02 = c + t * x * x, t * x * y - s * z, t * x * z + s * y
        r10, r11, r12 = t * x * y + s * z, c + t * y * y, t * y * z - s * x
        r20, r21, r22 = t * x * z - s * y, t * y * z + s * x, c + t * z * z
    else:  # free: r = (q0, q1, q2), ξ = (q3, q4, q5, q6) (w, x, y, z)
        w, x, y, z = q3, q4, q5, q6
        s = 2.0 / (w * w + x * x + y * y + z * z)
        r00, r01, r02 = 1 - s * (y * y + z * z), s * (x * y - w * z), s * (x * z + w * y)
        r10, r11, r12 = s * (x * y + w * z), 1 - s * (x * x + z * z), s * (y * z - w * x)
        r20, r21, r22 = s * (x * z - w * y), s * (y * z + w * x), 1 - s * (x * x + y * y)
        x, y, z = q0, q1, q2
        t0 += e00 * x + e01 * y + e02 * z
        t1 += e10 * x + e11 * y + e12 * z
        t2 += e20 * x + e21 * y + e22 * z
    return (e00 * r00 + e01 * r10 + e02 * r20, e00 * r01 + e01 * r11 + e02 * r21,
            e00 * r02 + e01 * r12 + e02 * r22,
            e10 * r00 + e11 * r10 + e12 * r20, e10 * r01 + e11 * r11 + e12 * r21,
            e10 * r02 + e11 * r12 + e12 * r22,
            e20 * r00 + e21 * r10 + e22 * r20, e20 * r01 + e21 * r11 + e22 * r21,
            e20 * r02 + e21 * r12 + e22 * r22, t0, t1, t2)


@njit(**IOPTS)
def store12(w, b, c00, c01, c02, c10, c11, c12, c20, c21, c22, p0, p1, p2):
    w[b], w[b + 1], w[b + 2] = c00, c01, c02
    w[b + 3], w[b + 4], w[b + 5] = c10, c11, c12
    w[b + 6], w[b + 7], w[b + 8] = c20, c21, c22
    w[b + 9], w[b + 10], w[b + 11] = p0, p1, p2


@njit(**IOPTS)
def free_lin_axes(P, o, c00, c01, c02, c10, c11, c12, c20, c21, c22):
    """Rows of R = Eᵀ C (the joint rotation of a free joint): S_lin = Rᵀ, column k = row k of R."""
    return lin_axes(P[o + 6], P[o + 7], P[o + 8], P[o + 9], P[o + 10], P[o + 11], P[o + 12],
                    P[o + 13], P[o + 14], c00, c01, c02, c10, c11, c12, c20, c21, c22)


@njit(**IOPTS)
def lin_axes(e00, e01, e02, e10, e11, e12, e20, e21, e22,
             c00, c01, c02, c10, c11, c12, c20, c21, c22):
    """free_lin_axes on scalars: R = Eᵀ C."""
    return (e00 * c00 + e10 * c10 + e20 * c20, e00 * c01 + e10 * c11 + e20 * c21,
            e00 * c02 + e10 * c12 + e20 * c22,
            e01 * c00 + e11 * c10 + e21 * c20, e01 * c01 + e11 * c11 + e21 * c21,
            e01 * c02 + e11 * c12 + e21 * c22,
            e02 * c00 + e12 * c10 + e22 * c20, e02 * c01 + e12 * c11 + e22 * c21,
            e02 * c02 + e12 * c12 + e22 * c22)


# -- spatial algebra on scalars -------------------------------------------------------------
@njit(**OPTS)
def motion_to_child(c00, c01, c02, c10, c11, c12, c20, c21, c22, p0, p1, p2,
                    x0, x1, x2, x3, x4, x5):
    """X_iλ x: a parent-frame twist (v, ω) in the child's coordinates, Cᵀ (v + ω × p), Cᵀ ω."""
    u0 = x0 + x4 * p2 - x5 * p1
    u1 = x1 + x5 * p0 - x3 * p2
    u2 = x2 + x3 * p1 - x4 * p0
    return (c00 * u0 + c10 * u1 + c20 * u2, c01 * u0 + c11 * u1 + c21 * u2,
            c02 * u0 + c12 * u1 + c22 * u2,
            c00 * x3 + c10 * x4 + c20 * x5, c01 * x3 + c11 * x4 + c21 * x5,
            c02 * x3 + c12 * x4 + c22 * x5)


@njit(**OPTS)
def force_to_parent(c00, c01, c02, c10, c11, c12, c20, c21, c22, p0, p1, p2,
                    f0, f1, f2, n0, n1, n2):
    """X_iλᵀ F: a child wrench (f, n) about the parent origin in parent coordinates."""
    g0 = c00 * f0 + c01 * f1 + c02 * f2
    g1 = c10 * f0 + c11 * f1 + c12 * f2
    g2 = c20 * f0 + c21 * f1 + c22 * f2
    return (g0, g1, g2,
            c00 * n0 + c01 * n1 + c02 * n2 + p1 * g2 - p2 * g1,
            c10 * n0 + c11 * n1 + c12 * n2 + p2 * g0 - p0 * g2,
            c20 * n0 + c21 * n1 + c22 * n2 + p0 * g1 - p1 * g0)


@njit(**OPTS)
def inertia_mul(m, h0, h1, h2, xx, yy, zz, xy, xz, yz, x0, x1, x2, x3, x4, x5):
    """I x for I = (m, h, Θ_O): (m a − h × α, h × a + Θ_O α)."""
    return (m * x0 - h1 * x5 + h2 * x4, m * x1 - h2 * x3 + h0 * x5, m * x2 - h0 * x4 + h1 * x3,
            h1 * x2 - h2 * x1 + xx * x3 + xy * x4 + xz * x5,
            h2 * x0 - h0 * x2 + xy * x3 + yy * x4 + yz * x5,
            h0 * x1 - h1 * x0 + xz * x3 + yz * x4 + zz * x5)


@njit(**OPTS)
def cross_force(v0, v1, v2, w0, w1, w2, f0, f1, f2, n0, n1, n2):
    """(v, ω) ×* (f, n) = (ω × f, ω × n + v × f)."""
    return (w1 * f2 - w2 * f1, w2 * f0 - w0 * f2, w0 * f1 - w1 * f0,
            w1 * n2 - w2 * n1 + v1 * f2 - v2 * f1,
            w2 * n0 - w0 * n2 + v2 * f0 - v0 * f2,
            w0 * n1 - w1 * n0 + v0 * f1 - v1 * f0)


@njit(**OPTS)
def cross_motion(v0, v1, v2, w0, w1, w2, m0, m1, m2, m3, m4, m5):
    """(v, ω) × (m_v, m_ω) = (ω × m_v + v × m_ω, ω × m_ω)."""
    return (w1 * m2 - w2 * m1 + v1 * m5 - v2 * m4,
            w2 * m0 - w0 * m2 + v2 * m3 - v0 * m5,
            w0 * m1 - w1 * m0 + v0 * m4 - v1 * m3,
            w1 * m5 - w2 * m4, w2 * m3 - w0 * m5, w0 * m4 - w1 * m3)


@njit(**IOPTS)
def world_rotation(w, b, pb, c00, c01, c02, c10, c11, c12, c20, c21, c22):
    """w[b : b + 9] = C_Ii = C_Iλ C_λi with C_Iλ at w[pb:] (pb < 0: the root)."""
    if pb < 0:
        w[b], w[b + 1], w[b + 2] = c00, c01, c02
        w[b + 3], w[b + 4], w[b + 5] = c10, c11, c12
        w[b + 6], w[b + 7], w[b + 8] = c20, c21, c22
        return
    for r in range(3):
        a0, a1, a2 = w[pb + 3 * r], w[pb + 3 * r + 1], w[pb + 3 * r + 2]
        w[b + 3 * r] = a0 * c00 + a1 * c10 + a2 * c20
        w[b + 3 * r + 1] = a0 * c01 + a1 * c11 + a2 * c21
        w[b + 3 * r + 2] = a0 * c02 + a1 * c12 + a2 * c22


@njit(**OPTS)
def rot_sym(c00, c01, c02, c10, c11, c12, c20, c21, c22, xx, yy, zz, xy, xz, yz):
    """C S Cᵀ for a symmetric S = (xx, yy, zz, xy, xz, yz), the same packing out."""
    t00 = c00 * xx + c01 * xy + c02 * xz  # T = C S
    t01 = c00 * xy + c01 * yy + c02 * yz
    t02 = c00 * xz + c01 * yz + c02 * zz
    t10 = c10 * xx + c11 * xy + c12 * xz
    t11 = c10 * xy + c11 * yy + c12 * yz
    t12 = c10 * xz + c11 * yz + c12 * zz
    t20 = c20 * xx + c21 * xy + c22 * xz
    t21 = c20 * xy + c21 * yy + c22 * yz
    t22 = c20 * xz + c21 * yz + c22 * zz
    return (t00 * c00 + t01 * c01 + t02 * c02, t10 * c10 + t11 * c11 + t12 * c12,
            t20 * c20 + t21 * c21 + t22 * c22, t00 * c10 + t01 * c11 + t02 * c12,
            t00 * c20 + t01 * c21 + t02 * c22, t10 * c20 + t11 * c21 + t12 * c22)


@njit(**OPTS)
def rot_full(c00, c01, c02, c10, c11, c12, c20, c21, c22,
             a00, a01, a02, a10, a11, a12, a20, a21, a22):
    """C A Cᵀ for a general 3×3 A (row-major in and out)."""
    t00 = c00 * a00 + c01 * a10 + c02 * a20
    t01 = c00 * a01 + c01 * a11 + c02 * a21
    t02 = c00 * a02 + c01 * a12 + c02 * a22
    t10 = c10 * a00 + c11 * a10 + c12 * a20
    t11 = c10 * a01 + c11 * a11 + c12 * a21
    t12 = c10 * a02 + c11 * a12 + c12 * a22
    t20 = c20 * a00 + c21 * a10 + c22 * a20
    t21 = c20 * a01 + c21 * a11 + c22 * a21
    t22 = c20 * a02 + c21 * a12 + c22 * a22
    return (t00 * c00 + t01 * c01 + t02 * c02, t00 * c10 + t01 * c11 + t02 * c12,
            t00 * c20 + t01 * c21 + t02 * c22,
            t10 * c00 + t11 * c01 + t12 * c02, t10 * c10 + t11 * c11 + t12 * c12,
            t10 * c20 + t11 * c21 + t12 * c22,
            t20 * c00 + t21 * c01 + t22 * c02, t20 * c10 + t21 * c11 + t22 * c12,
            t20 * c20 + t21 * c21 + t22 * c22)
