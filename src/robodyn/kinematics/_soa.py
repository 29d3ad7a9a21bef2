"""Structure-of-arrays batch kernels: frame poses, frame Jacobians, forward kinematics.

Every configuration of one model takes the same branches, so a batch is evaluated
``SOA`` configurations at a time, plan record after plan record (``_core``'s plans), each
step one loop over the block's configurations (the innermost loop, unit stride,
straight-line code for a constant joint kind: LLVM emits SIMD code for it). The block's
q is first copied into (coordinate, lane) order (``QS``), so that the lanes read q with
unit stride and sin/cos (``_core._sincos``, branch-free) run in SIMD lanes too. The
workspace ``W`` holds rows × lanes (flat, rows SOA apart, unsigned indices: see
``_step``): the running 3 × 4 pose (12 rows, updated in place), and for a Jacobian 6
rows per joint column of the frame's chain; forward kinematics saves the poses that
later bodies hang from.

Each lane does exactly the arithmetic of the single-call kernel (``_core._record`` in
the same order, no fast-math, no FMA contraction), so a batch equals the loop of single
calls bit for bit. The results are written out (transposed) per block. Status codes are
those of the loop of single calls (the worst one): a block with a non-finite q is
checked configuration by configuration.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from robodyn.kinematics._core import (
    BAD_Q,
    BAD_QUAT,
    K_FIXED,
    K_FREE,
    K_PRI,
    K_REV,
    K_RX,
    K_RY,
    K_RZ,
    OK,
    PLAN_H,
    PLAN_R,
    REF_LOCAL,
    REF_WORLD,
    SC_BIG,
    _bad_at,
    _record,
    _sincos,
)

SOA = 64
"""Configurations per block (lanes of each step's loop)."""
U = np.uint64
R1, R2, R3, R4, R5, R6 = (U(k * SOA) for k in range(1, 7))
R7, R8, R9, R10, R11, R12 = (U(k * SOA) for k in range(7, 13))
"""Offsets of rows 1 … 12 in a flat (rows × SOA) workspace."""

_opts = {"cache": True, "fastmath": False}
# Helpers called once per block are inlined by numba; the per-record steps (one
# specialization per joint kind) are compiled as calls: inlining their specializations
# into every caller multiplied the cold compile time for no speed. Each call costs a
# reference-count increment and decrement per array argument, hence few, flat arrays.
_iopts = {**_opts, "inline": "always"}


# -- blocks: q in lanes, status, sin/cos ---------------------------------------------------
@njit(**_iopts)
def _used(p):
    """The coordinates that plan p reads (unsigned), in order."""
    n = 0
    for i in range(int(p[0])):
        kind = p[PLAN_H + PLAN_R * i]
        n += 7 if kind == K_FREE else (0 if kind == K_FIXED else 1)
    used = np.empty(n, np.uint64)
    n = 0
    for i in range(int(p[0])):
        o = PLAN_H + PLAN_R * i
        m = 7 if p[o] == K_FREE else (0 if p[o] == K_FIXED else 1)
        for k in range(m):
            used[n + k] = int(p[o + 2]) + k
        n += m
    return used


@njit(**_iopts)
def _gather(qf, nq, used, n0, cb, QS):
    """Row r of QS = coordinate r of configurations n0 … n0 + cb − 1, for the coordinates r
    the plan reads; True if any coordinate of them is not finite (the single calls test
    all of q)."""
    n = 0
    for k in range(U(n0 * nq), U((n0 + cb) * nq)):
        x = qf[k]
        n += (x - x) != 0.0
    for b in range(U(cb)):
        k = (U(n0) + b) * U(nq)
        for r in used:
            QS[r * R1 + b] = qf[k + r]
    return n != 0


@njit(**_iopts)
def _status(qf, nq, n0, cb, bad, QOK):
    """The block's status as a loop of single calls gives it (the worst): BAD_Q for a
    non-finite configuration, else BAD_QUAT for a zero quaternion."""
    st = OK
    if bad:
        for b in range(cb):
            s = BAD_Q if _bad_at(qf, (n0 + b) * nq, nq) else (OK if QOK[b] else BAD_QUAT)
            st = max(st, s)
        return st
    n = 0
    for b in range(cb):
        n += QOK[b]
    return OK if n == cb else BAD_QUAT


@njit(**_iopts)
def _lanes_sincos(QS, k0, s0, cb):
    """Rows s0, s0 + 1 of QS (offsets) = sin, cos of the row at offset k0, as ``_sincos1``."""
    n = 0
    for b in range(U(cb)):
        x = QS[k0 + b]
        QS[s0 + b], QS[s0 + R1 + b] = _sincos(x)
        n += not abs(x) <= SC_BIG
    if n:
        for b in range(U(cb)):
            x = QS[k0 + b]
            if not abs(x) <= SC_BIG:
                QS[s0 + b], QS[s0 + R1 + b] = np.sin(x), np.cos(x)


@njit(**_opts)
def _step(kind, p, o, QS, s0, cb, W, QOK):
    """W[:12 rows] = W[:12 rows] · placement · T_joint of plan record o, in the block's lanes
    (kind: a constant at every call site; s0: QS's offset of the sin and cos rows)."""
    sg, rot, a00, a01, a02, a10, a11, a12 = p[o + 1], p[o + 6], p[o + 7], p[o + 8], \
        p[o + 9], p[o + 10], p[o + 11], p[o + 12]
    a20, a21, a22, b0, b1, b2 = p[o + 13], p[o + 14], p[o + 15], p[o + 16], p[o + 17], p[o + 18]
    x, y, z = p[o + 19], p[o + 20], p[o + 21]
    k0 = U(int(p[o + 2])) * R1
    if kind != K_FIXED and kind <= K_REV:
        _lanes_sincos(QS, k0, s0, cb)
    # flat indices, unsigned (no negative-index wrap-around), rows SOA apart: LLVM sees
    # constant distances between rows and vectorizes with one overlap check per pair of
    # arrays (with 2-D indices, one per pair of rows: too many, and the loop stayed scalar)
    for b in range(U(cb)):
        q0 = q1 = q2 = q3 = q4 = q5 = q6 = sn = 0.0
        cs = 1.0
        k = k0 + b
        if kind == K_FREE:
            q0, q1, q2, q3, q4, q5, q6 = QS[k], QS[k + R1], QS[k + R2], QS[k + R3], \
                QS[k + R4], QS[k + R5], QS[k + R6]
        elif kind == K_PRI:
            q0 = QS[k]
        elif kind != K_FIXED:
            sn, cs = QS[s0 + b], QS[s0 + R1 + b]
        _, mm = _record(  # (its quaternion test: below)
            kind, sg, rot, a00, a01, a02, a10, a11, a12, a20, a21, a22, b0, b1, b2, x, y, z,
            (q0, q1, q2, q3, q4, q5, q6), (sn, cs),
            (W[b], W[b + R1], W[b + R2], W[b + R3], W[b + R4], W[b + R5], W[b + R6],
             W[b + R7], W[b + R8], W[b + R9], W[b + R10], W[b + R11]))
        m00, m01, m02, m03, m10, m11, m12, m13, m20, m21, m22, m23 = mm
        W[b], W[b + R1], W[b + R2], W[b + R3] = m00, m01, m02, m03
        W[b + R4], W[b + R5], W[b + R6], W[b + R7] = m10, m11, m12, m13
        W[b + R8], W[b + R9], W[b + R10], W[b + R11] = m20, m21, m22, m23
    if kind == K_FREE:  # _record's test of the quaternion, in a loop of its own
        for b in range(U(cb)):
            k = k0 + b
            w, x, y, z = QS[k + R3], QS[k + R4], QS[k + R5], QS[k + R6]
            if not 1e-300 <= w * w + x * x + y * y + z * z <= 1e300:
                QOK[b] = 0


@njit(**_opts)
def _rec(p, o, QS, s0, cb, W, QOK):
    """_step for plan record o, dispatched on its kind."""
    kind = p[o]
    if kind == K_FIXED:
        _step(K_FIXED, p, o, QS, s0, cb, W, QOK)
    elif kind == K_RZ:
        _step(K_RZ, p, o, QS, s0, cb, W, QOK)
    elif kind == K_RX:
        _step(K_RX, p, o, QS, s0, cb, W, QOK)
    elif kind == K_RY:
        _step(K_RY, p, o, QS, s0, cb, W, QOK)
    elif kind == K_REV:
        _step(K_REV, p, o, QS, s0, cb, W, QOK)
    elif kind == K_PRI:
        _step(K_PRI, p, o, QS, s0, cb, W, QOK)
    else:
        _step(K_FREE, p, o, QS, s0, cb, W, QOK)


@njit(**_iopts)
def _identity(W, r, n):
    """Rows r … r + 11 of W = the identity pose in lanes :n."""
    r0 = U(r) * R1
    for b in range(U(n)):
        k = r0 + b
        W[k] = W[k + R5] = W[k + R10] = 1.0
        W[k + R1] = W[k + R2] = W[k + R3] = W[k + R4] = 0.0
        W[k + R6] = W[k + R7] = W[k + R8] = W[k + R9] = W[k + R11] = 0.0


@njit(**_iopts)
def _write_pose(W, stride, off, n0, cb, of):
    """of[stride (n0 + b) + off:][:16] = the 4 × 4 pose of lane b (rows :12 of W: its top)."""
    for b in range(U(cb)):
        a = U(stride) * (U(n0) + b) + U(off)
        of[a], of[a + 1], of[a + 2], of[a + 3] = W[b], W[b + R1], W[b + R2], W[b + R3]
        of[a + 4], of[a + 5], of[a + 6], of[a + 7] = W[b + R4], W[b + R5], W[b + R6], \
            W[b + R7]
        of[a + 8], of[a + 9], of[a + 10], of[a + 11] = W[b + R8], W[b + R9], W[b + R10], \
            W[b + R11]
        of[a + 12] = of[a + 13] = of[a + 14] = 0.0
        of[a + 15] = 1.0


@njit(**_iopts)
def _scratch(p, nq, rows):
    """A block's workspaces: W (rows × SOA, flat), QS (the coordinates' rows, then sin and
    cos: flat), QOK (SOA), the plan's coordinates and QS's offset of sin and cos."""
    return (np.empty(rows * SOA), np.empty((nq + 2) * SOA), np.empty(SOA, np.uint8),
            _used(p), U(nq) * R1)


# -- frame poses -------------------------------------------------------------------------
@njit(**_opts)
def pose_plan_batch(p, q, out):
    """_core.pose_plan for a (B, nq) batch (C-contiguous), SOA configurations at a time."""
    B, nq = q.shape
    qf = q.reshape(-1)
    of = out.reshape(-1)
    W, QS, QOK, used, s0 = _scratch(p, nq, 12)
    st = OK
    for n0 in range(0, B, SOA):
        cb = min(SOA, B - n0)
        bad = _gather(qf, nq, used, n0, cb, QS)
        QOK[:] = 1
        _identity(W, 0, cb)
        for i in range(int(p[0])):
            _rec(p, PLAN_H + PLAN_R * i, QS, s0, cb, W, QOK)
        _write_pose(W, 16, 0, n0, cb, of)
        st = max(st, _status(qf, nq, n0, cb, bad, QOK))
    return st


# -- frame Jacobians ---------------------------------------------------------------------
# Rows 12 + 6 j … 12 + 6 j + 5 of W hold column j of the chain's joint columns (in plan
# order): first the world axis n_k (angular rows) and the joint origin r_Ik (linear rows),
# as _core._chain_plan leaves them, then the columns. Rows 12 + 6 nc … + 2: the entries
# of the other columns (zero, or C_IEᵀ 0 in the local frame).
@njit(**_opts)
def _cols(kind, p, o, cb, W, r):
    """Columns of record o's joint after its step (rows :12 of W: the pose of its body)."""
    sg, x, y, z = p[o + 1], p[o + 19], p[o + 20], p[o + 21]
    r0 = U(r) * R1
    for b in range(U(cb)):
        m00, m01, m02, m03 = W[b], W[b + R1], W[b + R2], W[b + R3]
        m10, m11, m12, m13 = W[b + R4], W[b + R5], W[b + R6], W[b + R7]
        m20, m21, m22, m23 = W[b + R8], W[b + R9], W[b + R10], W[b + R11]
        k = r0 + b
        if kind == K_FREE:  # angular columns 3, 4, 5: origin and the body's axes
            k += R6 * U(3)
            W[k], W[k + R1], W[k + R2] = m03, m13, m23
            W[k + R3], W[k + R4], W[k + R5] = m00, m10, m20
            k += R6
            W[k], W[k + R1], W[k + R2] = m03, m13, m23
            W[k + R3], W[k + R4], W[k + R5] = m01, m11, m21
            k += R6
            W[k], W[k + R1], W[k + R2] = m03, m13, m23
            W[k + R3], W[k + R4], W[k + R5] = m02, m12, m22
        else:
            if kind == K_RX:
                n0, n1, n2 = m00 * sg, m10 * sg, m20 * sg
            elif kind == K_RY:
                n0, n1, n2 = m01 * sg, m11 * sg, m21 * sg
            elif kind == K_RZ:
                n0, n1, n2 = m02 * sg, m12 * sg, m22 * sg
            else:
                n0 = m00 * x + m01 * y + m02 * z
                n1 = m10 * x + m11 * y + m12 * z
                n2 = m20 * x + m21 * y + m22 * z
            if kind == K_PRI:
                W[k], W[k + R1], W[k + R2] = n0, n1, n2
                W[k + R3] = W[k + R4] = W[k + R5] = 0.0
            else:
                W[k], W[k + R1], W[k + R2] = m03, m13, m23
                W[k + R3], W[k + R4], W[k + R5] = n0, n1, n2


@njit(**_opts)
def _free_lin(p, o, cb, W, r):
    """A free joint's translation columns, C_IJ = C_I,parent · C_parent,J (before its step)."""
    l00, l01, l02, l10, l11, l12 = p[o + 7], p[o + 8], p[o + 9], p[o + 10], p[o + 11], \
        p[o + 12]
    l20, l21, l22 = p[o + 13], p[o + 14], p[o + 15]
    r0 = U(r) * R1
    for b in range(U(cb)):
        m00, m01, m02 = W[b], W[b + R1], W[b + R2]
        m10, m11, m12 = W[b + R4], W[b + R5], W[b + R6]
        m20, m21, m22 = W[b + R8], W[b + R9], W[b + R10]
        k = r0 + b  # as _core._mul (its translation, m · 0 + 0, is dropped)
        W[k] = m00 * l00 + m01 * l10 + m02 * l20
        W[k + R1] = m10 * l00 + m11 * l10 + m12 * l20
        W[k + R2] = m20 * l00 + m21 * l10 + m22 * l20
        W[k + R3] = W[k + R4] = W[k + R5] = 0.0
        k += R6
        W[k] = m00 * l01 + m01 * l11 + m02 * l21
        W[k + R1] = m10 * l01 + m11 * l11 + m12 * l21
        W[k + R2] = m20 * l01 + m21 * l11 + m22 * l21
        W[k + R3] = W[k + R4] = W[k + R5] = 0.0
        k += R6
        W[k] = m00 * l02 + m01 * l12 + m02 * l22
        W[k + R1] = m10 * l02 + m11 * l12 + m12 * l22
        W[k + R2] = m20 * l02 + m21 * l12 + m22 * l22
        W[k + R3] = W[k + R4] = W[k + R5] = 0.0


@njit(**_opts)
def _col_rec(p, o, cb, W, r):
    kind = p[o]
    if kind == K_RZ:
        _cols(K_RZ, p, o, cb, W, r)
    elif kind == K_RX:
        _cols(K_RX, p, o, cb, W, r)
    elif kind == K_RY:
        _cols(K_RY, p, o, cb, W, r)
    elif kind == K_REV:
        _cols(K_REV, p, o, cb, W, r)
    elif kind == K_PRI:
        _cols(K_PRI, p, o, cb, W, r)
    elif kind == K_FREE:
        _cols(K_FREE, p, o, cb, W, r)


@njit(**_iopts)
def _columns(p, nv):
    """(number nc of chain columns, 1 where n_k × (r_IE − r_Ik) is due, the offset in W of
    the row of each entry of J (6 × nv, row-major))."""
    nc = 0
    for i in range(int(p[0])):
        kind = p[PLAN_H + PLAN_R * i]
        nc += 6 if kind == K_FREE else (0 if kind == K_FIXED else 1)
    rotc = np.zeros(max(nc, 1), np.uint8)
    so = np.empty(6 * nv, np.uint64)
    for k in range(6 * nv):
        so[k] = (12 + 6 * nc + (k // nv) % 3) * SOA
    j = 0
    for i in range(int(p[0])):
        o = PLAN_H + PLAN_R * i
        kind = p[o]
        if kind == K_FIXED:
            continue
        iv = int(p[o + 3])
        n = 6 if kind == K_FREE else 1
        for c in range(n):
            rotc[j + c] = (c >= 3) if kind == K_FREE else (kind != K_PRI)
            for r in range(6):
                so[r * nv + iv + c] = (12 + 6 * (j + c) + r) * SOA
        j += n
    return nc, rotc, so


@njit(**_iopts)
def _finish(nc, rotc, ref, cb, W):
    """Linear rows of rotational columns, n_k × (r_IE − r_Ik), then the reference (as
    _core._jac_plan, column by column)."""
    for j in range(nc):
        r0 = U(12 + 6 * j) * R1
        if rotc[j]:
            for b in range(U(cb)):
                e0, e1, e2 = W[b + R3], W[b + R7], W[b + R11]
                k = r0 + b
                d0, d1, d2 = e0 - W[k], e1 - W[k + R1], e2 - W[k + R2]
                n0, n1, n2 = W[k + R3], W[k + R4], W[k + R5]
                W[k] = n1 * d2 - n2 * d1
                W[k + R1] = n2 * d0 - n0 * d2
                W[k + R2] = n0 * d1 - n1 * d0
        if ref == REF_LOCAL:  # both blocks by C_IEᵀ
            for b in range(U(cb)):
                m00, m01, m02 = W[b], W[b + R1], W[b + R2]
                m10, m11, m12 = W[b + R4], W[b + R5], W[b + R6]
                m20, m21, m22 = W[b + R8], W[b + R9], W[b + R10]
                k = r0 + b
                x, y, z = W[k], W[k + R1], W[k + R2]
                W[k] = m00 * x + m10 * y + m20 * z
                W[k + R1] = m01 * x + m11 * y + m21 * z
                W[k + R2] = m02 * x + m12 * y + m22 * z
                k += R3
                x, y, z = W[k], W[k + R1], W[k + R2]
                W[k] = m00 * x + m10 * y + m20 * z
                W[k + R1] = m01 * x + m11 * y + m21 * z
                W[k + R2] = m02 * x + m12 * y + m22 * z
        elif ref == REF_WORLD:  # v_O = v_E + r_IE × ω
            for b in range(U(cb)):
                e0, e1, e2 = W[b + R3], W[b + R7], W[b + R11]
                k = r0 + b
                w0, w1, w2 = W[k + R3], W[k + R4], W[k + R5]
                W[k] += e1 * w2 - e2 * w1
                W[k + R1] += e2 * w0 - e0 * w2
                W[k + R2] += e0 * w1 - e1 * w0


@njit(**_iopts)
def _zero_rows(W, r, cb):
    """Rows r, r + 1, r + 2: the local reference's C_IEᵀ 0 (the single call transforms the
    zero columns too, which gives them the signs of C_IE's columns)."""
    r0 = U(r) * R1
    for b in range(U(cb)):
        k = r0 + b
        W[k] = W[b] * 0.0 + W[b + R4] * 0.0 + W[b + R8] * 0.0
        W[k + R1] = W[b + R1] * 0.0 + W[b + R5] * 0.0 + W[b + R9] * 0.0
        W[k + R2] = W[b + R2] * 0.0 + W[b + R6] * 0.0 + W[b + R10] * 0.0


@njit(**_iopts)
def _scatter(W, so, n, n0, cb, of):
    """of[n (n0 + b) + k] = W[so[k] + b] for k < n, b < cb: the block's lanes written out
    configuration by configuration (so: offsets of rows, unsigned)."""
    for b in range(U(cb)):
        a = U(n) * (U(n0) + b)
        for k in range(U(n)):
            of[a + k] = W[so[k] + b]


@njit(**_opts)
def jac_plan_batch(p, q, ref, J):
    """_core.jac_plan for a (B, nq) batch (C-contiguous), SOA configurations at a time:
    J (B, 6, nv), the frame's (or body point's) geometric Jacobian in ``ref``."""
    B, nq = q.shape
    nv = J.shape[-1]
    if nv == 0:
        return OK
    qf = q.reshape(-1)
    Jf = J.reshape(-1)
    nc, rotc, so = _columns(p, nv)
    z = 12 + 6 * nc
    W, QS, QOK, used, s0 = _scratch(p, nq, z + 3)
    W[z * SOA:] = 0.0
    st = OK
    for n0 in range(0, B, SOA):
        cb = min(SOA, B - n0)
        bad = _gather(qf, nq, used, n0, cb, QS)
        QOK[:] = 1
        _identity(W, 0, cb)
        r = 12
        for i in range(int(p[0])):
            o = PLAN_H + PLAN_R * i
            kind = p[o]
            if kind == K_FREE:
                _free_lin(p, o, cb, W, r)
            _rec(p, o, QS, s0, cb, W, QOK)
            if kind != K_FIXED:
                _col_rec(p, o, cb, W, r)
                r += 36 if kind == K_FREE else 6
        _finish(nc, rotc, ref, cb, W)
        if ref == REF_LOCAL and nc < nv:
            _zero_rows(W, z, cb)
        _scatter(W, so, 6 * nv, n0, cb, Jf)
        st = max(st, _status(qf, nq, n0, cb, bad, QOK))
    return st


# -- forward kinematics of every body ------------------------------------------------------
@njit(**_iopts)
def _copy12(A, ra, B, rb, cb):
    """Rows rb … rb + 11 of B = rows ra … ra + 11 of A (distinct arrays), lanes :cb."""
    a0, b0 = U(ra) * R1, U(rb) * R1
    for b in range(U(cb)):
        i, k = a0 + b, b0 + b
        B[k], B[k + R1], B[k + R2], B[k + R3] = A[i], A[i + R1], A[i + R2], A[i + R3]
        B[k + R4], B[k + R5], B[k + R6], B[k + R7] = A[i + R4], A[i + R5], A[i + R6], \
            A[i + R7]
        B[k + R8], B[k + R9], B[k + R10], B[k + R11] = A[i + R8], A[i + R9], A[i + R10], \
            A[i + R11]


@njit(**_opts)
def fk_plan_batch(p, q, T):
    """_core.fk_plan for a (B, nq) batch (C-contiguous): T (B, nb, 4, 4), SOA
    configurations at a time. The running pose (W, in place) is saved to WB (12 rows per
    body, then the world's) where a later body that is not the next one hangs from it."""
    B, nq = q.shape
    nb = int(p[0])
    qf = q.reshape(-1)
    Tf = T.reshape(-1)
    W, QS, QOK, used, s0 = _scratch(p, nq, 12)
    WB = np.empty(12 * (nb + 1) * SOA)
    _identity(WB, 12 * nb, SOA)
    keep = np.zeros(nb + 1, np.uint8)
    for i in range(nb):
        par = int(p[PLAN_H + PLAN_R * i + 4])
        if par >= 0 and par != i - 1:
            keep[par] = 1
    st = OK
    for n0 in range(0, B, SOA):
        cb = min(SOA, B - n0)
        bad = _gather(qf, nq, used, n0, cb, QS)
        QOK[:] = 1
        for i in range(nb):
            o = PLAN_H + PLAN_R * i
            par = int(p[o + 4])
            if par != i - 1 or i == 0:
                _copy12(WB, 12 * (par if par >= 0 else nb), W, 0, cb)
            _rec(p, o, QS, s0, cb, W, QOK)
            if keep[i]:
                _copy12(W, 0, WB, 12 * i, cb)
            _write_pose(W, 16 * nb, 16 * i, n0, cb, Tf)
        st = max(st, _status(qf, nq, n0, cb, bad, QOK))
    return st
