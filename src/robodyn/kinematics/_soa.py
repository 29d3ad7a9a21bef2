"""Structure-of-arrays batch kernels: frame poses, frame Jacobians, forward kinematics.

Every configuration of one model takes the same branches, so a batch is evaluated
``SOA`` configurations at a time, plan record after plan record (``_core``'s plans), each
step one loop over the block's configurations (the innermost loop, unit stride,
straight-line code for a constant joint kind: LLVM emits SIMD code for it). The block's
q is first copied into (coordinate, lane) order (``Qs``), so that the lanes read q with
unit stride and sin/cos (``_core._sincos``, branch-free) run in SIMD lanes too. The
workspace ``W`` holds rows × lanes: the running 3 × 4 pose (12 rows; forward kinematics:
12 rows per body and 12 for the world), and for a Jacobian 6 rows per joint column of
the frame's chain.

Each lane does exactly the arithmetic of the single-call kernel (``_core._record`` in
the same order, no fast-math, no FMA contraction), so a batch equals the loop of single
calls bit for bit. The results are written out (transposed) per block. Status codes are
those of the loop of single calls (the worst one): a block whose q is not finite in
lanes is checked configuration by configuration.

numba's cache keys on this file only: after editing ``_core._record`` or ``_sincos``
delete ``src/robodyn/kinematics/__pycache__/_soa*.nbi`` and ``*.nbc``.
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

_opts = {"cache": True, "fastmath": False}
# Helpers called once per block are inlined by numba; the per-record steps (one
# specialization per joint kind) are compiled as calls: inlining their specializations
# into every caller multiplied the cold compile time for no speed.
_iopts = {**_opts, "inline": "always"}


@njit(**_iopts)
def _gather(qf, nq, n0, cb, Qs, SC):
    """Qs[r, b] = q of configuration n0 + b, coordinate r; True if one is not finite."""
    for b in range(cb):
        k = (n0 + b) * nq
        for r in range(nq):
            Qs[r, b] = qf[k + r]
    for b in range(cb):
        SC[0, b] = 0.0
    for r in range(nq):
        for b in range(cb):
            SC[0, b] += Qs[r, b] - Qs[r, b]
    t = 0.0
    for b in range(cb):
        t += SC[0, b]
    return t != 0.0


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
def _lanes_sincos(Qs, iq, cb, SC):
    """SC[0 / 1, :cb] = sin / cos of row iq of Qs, as ``_sincos1`` gives them."""
    n = 0
    for b in range(cb):
        x = Qs[iq, b]
        SC[0, b], SC[1, b] = _sincos(x)
        if not abs(x) <= SC_BIG:
            n += 1
    if n:
        for b in range(cb):
            x = Qs[iq, b]
            if not abs(x) <= SC_BIG:
                SC[0, b], SC[1, b] = np.sin(x), np.cos(x)


@njit(**_opts)
def _step(kind, p, o, Qs, cb, W, src, dst, SC, QOK):
    """W[dst:dst + 12] = W[src:src + 12] · placement · T_joint of plan record o for the
    block's lanes (kind: a constant at every call site)."""
    sg, rot, a00, a01, a02, a10, a11, a12 = p[o + 1], p[o + 6], p[o + 7], p[o + 8], \
        p[o + 9], p[o + 10], p[o + 11], p[o + 12]
    a20, a21, a22, b0, b1, b2 = p[o + 13], p[o + 14], p[o + 15], p[o + 16], p[o + 17], p[o + 18]
    x, y, z = p[o + 19], p[o + 20], p[o + 21]
    iq = int(p[o + 2])
    if kind != K_FIXED and kind <= K_REV:
        _lanes_sincos(Qs, iq, cb, SC)
    for b in range(cb):
        q0 = q1 = q2 = q3 = q4 = q5 = q6 = sn = 0.0
        cs = 1.0
        if kind == K_FREE:
            q0, q1, q2, q3, q4, q5, q6 = Qs[iq, b], Qs[iq + 1, b], Qs[iq + 2, b], \
                Qs[iq + 3, b], Qs[iq + 4, b], Qs[iq + 5, b], Qs[iq + 6, b]
        elif kind == K_PRI:
            q0 = Qs[iq, b]
        elif kind != K_FIXED:
            sn, cs = SC[0, b], SC[1, b]
        okk, mm = _record(
            kind, sg, rot, a00, a01, a02, a10, a11, a12, a20, a21, a22, b0, b1, b2, x, y, z,
            (q0, q1, q2, q3, q4, q5, q6), (sn, cs),
            (W[src, b], W[src + 1, b], W[src + 2, b], W[src + 3, b], W[src + 4, b],
             W[src + 5, b], W[src + 6, b], W[src + 7, b], W[src + 8, b], W[src + 9, b],
             W[src + 10, b], W[src + 11, b]))
        m00, m01, m02, m03, m10, m11, m12, m13, m20, m21, m22, m23 = mm
        W[dst, b], W[dst + 1, b], W[dst + 2, b], W[dst + 3, b] = m00, m01, m02, m03
        W[dst + 4, b], W[dst + 5, b], W[dst + 6, b], W[dst + 7, b] = m10, m11, m12, m13
        W[dst + 8, b], W[dst + 9, b], W[dst + 10, b], W[dst + 11, b] = m20, m21, m22, m23
    if kind == K_FREE:  # _record's test of the quaternion, in a loop of its own
        for b in range(cb):
            w, x, y, z = Qs[iq + 3, b], Qs[iq + 4, b], Qs[iq + 5, b], Qs[iq + 6, b]
            if w * w + x * x + y * y + z * z < 1e-300:
                QOK[b] = 0


@njit(**_opts)
def _rec(p, o, Qs, cb, W, src, dst, SC, QOK):
    """_step for plan record o, dispatched on its kind."""
    kind = p[o]
    if kind == K_FIXED:
        _step(K_FIXED, p, o, Qs, cb, W, src, dst, SC, QOK)
    elif kind == K_RZ:
        _step(K_RZ, p, o, Qs, cb, W, src, dst, SC, QOK)
    elif kind == K_RX:
        _step(K_RX, p, o, Qs, cb, W, src, dst, SC, QOK)
    elif kind == K_RY:
        _step(K_RY, p, o, Qs, cb, W, src, dst, SC, QOK)
    elif kind == K_REV:
        _step(K_REV, p, o, Qs, cb, W, src, dst, SC, QOK)
    elif kind == K_PRI:
        _step(K_PRI, p, o, Qs, cb, W, src, dst, SC, QOK)
    else:
        _step(K_FREE, p, o, Qs, cb, W, src, dst, SC, QOK)


@njit(**_iopts)
def _identity(W, r, n):
    """W[r:r + 12, :n] = the identity pose."""
    for b in range(n):
        for k in range(12):
            W[r + k, b] = 0.0
        W[r, b] = W[r + 5, b] = W[r + 10, b] = 1.0


# -- frame poses -------------------------------------------------------------------------
@njit(**_opts)
def pose_plan_batch(p, q, out):
    """_core.pose_plan for a (B, nq) batch (C-contiguous), SOA configurations at a time."""
    B, nq = q.shape
    qf = q.reshape(-1)
    of = out.reshape(-1)
    W = np.empty((12, SOA))
    Qs = np.empty((max(nq, 1), SOA))
    SC = np.empty((2, SOA))
    QOK = np.empty(SOA, np.uint8)
    st = OK
    for n0 in range(0, B, SOA):
        cb = min(SOA, B - n0)
        bad = _gather(qf, nq, n0, cb, Qs, SC)
        QOK[:] = 1
        _identity(W, 0, cb)
        for i in range(int(p[0])):
            _rec(p, PLAN_H + PLAN_R * i, Qs, cb, W, 0, 0, SC, QOK)
        for b in range(cb):
            a = 16 * (n0 + b)
            for k in range(12):
                of[a + k] = W[k, b]
            of[a + 12] = of[a + 13] = of[a + 14] = 0.0
            of[a + 15] = 1.0
        st = max(st, _status(qf, nq, n0, cb, bad, QOK))
    return st


# -- frame Jacobians ---------------------------------------------------------------------
# Rows 12 + 6 j … 12 + 6 j + 5 of W hold column j of the chain's joint columns (in plan
# order; ``cols`` maps them to columns of J): first the world axis n_k (angular rows) and
# the joint origin r_Ik (linear rows), as _core._chain_plan leaves them, then the columns.
@njit(**_opts)
def _cols(kind, p, o, cb, W, r):
    """Columns of record o's joint after its step (W[:12]: the pose up to its body)."""
    s, x, y, z = p[o + 1], p[o + 19], p[o + 20], p[o + 21]
    for b in range(cb):
        m00, m01, m02, m03 = W[0, b], W[1, b], W[2, b], W[3, b]
        m10, m11, m12, m13 = W[4, b], W[5, b], W[6, b], W[7, b]
        m20, m21, m22, m23 = W[8, b], W[9, b], W[10, b], W[11, b]
        if kind == K_FREE:  # angular columns: origin and the body's axes
            r3 = r + 18
            W[r3, b], W[r3 + 1, b], W[r3 + 2, b] = m03, m13, m23
            W[r3 + 3, b], W[r3 + 4, b], W[r3 + 5, b] = m00, m10, m20
            W[r3 + 6, b], W[r3 + 7, b], W[r3 + 8, b] = m03, m13, m23
            W[r3 + 9, b], W[r3 + 10, b], W[r3 + 11, b] = m01, m11, m21
            W[r3 + 12, b], W[r3 + 13, b], W[r3 + 14, b] = m03, m13, m23
            W[r3 + 15, b], W[r3 + 16, b], W[r3 + 17, b] = m02, m12, m22
        else:
            if kind == K_RX:
                n0, n1, n2 = m00 * s, m10 * s, m20 * s
            elif kind == K_RY:
                n0, n1, n2 = m01 * s, m11 * s, m21 * s
            elif kind == K_RZ:
                n0, n1, n2 = m02 * s, m12 * s, m22 * s
            else:
                n0 = m00 * x + m01 * y + m02 * z
                n1 = m10 * x + m11 * y + m12 * z
                n2 = m20 * x + m21 * y + m22 * z
            if kind == K_PRI:
                W[r, b], W[r + 1, b], W[r + 2, b] = n0, n1, n2
                W[r + 3, b] = W[r + 4, b] = W[r + 5, b] = 0.0
            else:
                W[r, b], W[r + 1, b], W[r + 2, b] = m03, m13, m23
                W[r + 3, b], W[r + 4, b], W[r + 5, b] = n0, n1, n2


@njit(**_opts)
def _free_lin(p, o, cb, W, r):
    """A free joint's translation columns, C_IJ = C_I,parent · C_parent,J (before its step)."""
    l00, l01, l02, l10, l11, l12 = p[o + 7], p[o + 8], p[o + 9], p[o + 10], p[o + 11], \
        p[o + 12]
    l20, l21, l22 = p[o + 13], p[o + 14], p[o + 15]
    for b in range(cb):
        m00, m01, m02 = W[0, b], W[1, b], W[2, b]
        m10, m11, m12 = W[4, b], W[5, b], W[6, b]
        m20, m21, m22 = W[8, b], W[9, b], W[10, b]
        # as _core._mul: (m · l) + 0 · 0 for the translation, dropped
        W[r, b] = m00 * l00 + m01 * l10 + m02 * l20
        W[r + 1, b] = m10 * l00 + m11 * l10 + m12 * l20
        W[r + 2, b] = m20 * l00 + m21 * l10 + m22 * l20
        W[r + 6, b] = m00 * l01 + m01 * l11 + m02 * l21
        W[r + 7, b] = m10 * l01 + m11 * l11 + m12 * l21
        W[r + 8, b] = m20 * l01 + m21 * l11 + m22 * l21
        W[r + 12, b] = m00 * l02 + m01 * l12 + m02 * l22
        W[r + 13, b] = m10 * l02 + m11 * l12 + m12 * l22
        W[r + 14, b] = m20 * l02 + m21 * l12 + m22 * l22
        W[r + 3, b] = W[r + 4, b] = W[r + 5, b] = 0.0
        W[r + 9, b] = W[r + 10, b] = W[r + 11, b] = 0.0
        W[r + 15, b] = W[r + 16, b] = W[r + 17, b] = 0.0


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
    """(number of chain columns, their columns of J, 1 where n_k × (r_IE − r_Ik) is due)."""
    nc = 0
    for i in range(int(p[0])):
        kind = p[PLAN_H + PLAN_R * i]
        nc += 6 if kind == K_FREE else (0 if kind == K_FIXED else 1)
    cols = np.empty(max(nc, 1), np.int64)
    rotc = np.zeros(max(nc, 1), np.uint8)
    j = 0
    for i in range(int(p[0])):
        o = PLAN_H + PLAN_R * i
        kind = p[o]
        iv = int(p[o + 3])
        if kind == K_FREE:
            for k in range(6):
                cols[j + k] = iv + k
                rotc[j + k] = k >= 3
            j += 6
        elif kind != K_FIXED:
            cols[j] = iv
            rotc[j] = kind != K_PRI
            j += 1
    return nc, cols, rotc


@njit(**_iopts)
def _finish(nc, rotc, ref, cb, W):
    """Linear rows of rotational columns, n_k × (r_IE − r_Ik), then the reference (as
    _core._jac_plan, column by column)."""
    for j in range(nc):
        r = 12 + 6 * j
        if rotc[j]:
            for b in range(cb):
                e0, e1, e2 = W[3, b], W[7, b], W[11, b]
                d0, d1, d2 = e0 - W[r, b], e1 - W[r + 1, b], e2 - W[r + 2, b]
                n0, n1, n2 = W[r + 3, b], W[r + 4, b], W[r + 5, b]
                W[r, b] = n1 * d2 - n2 * d1
                W[r + 1, b] = n2 * d0 - n0 * d2
                W[r + 2, b] = n0 * d1 - n1 * d0
        if ref == REF_LOCAL:  # both blocks by C_IEᵀ
            for b in range(cb):
                m00, m01, m02 = W[0, b], W[1, b], W[2, b]
                m10, m11, m12 = W[4, b], W[5, b], W[6, b]
                m20, m21, m22 = W[8, b], W[9, b], W[10, b]
                for blk in range(0, 6, 3):
                    x, y, z = W[r + blk, b], W[r + blk + 1, b], W[r + blk + 2, b]
                    W[r + blk, b] = m00 * x + m10 * y + m20 * z
                    W[r + blk + 1, b] = m01 * x + m11 * y + m21 * z
                    W[r + blk + 2, b] = m02 * x + m12 * y + m22 * z
        elif ref == REF_WORLD:  # v_O = v_E + r_IE × ω
            for b in range(cb):
                e0, e1, e2 = W[3, b], W[7, b], W[11, b]
                w0, w1, w2 = W[r + 3, b], W[r + 4, b], W[r + 5, b]
                W[r, b] += e1 * w2 - e2 * w1
                W[r + 1, b] += e2 * w0 - e0 * w2
                W[r + 2, b] += e0 * w1 - e1 * w0


@njit(**_iopts)
def _write_jac(nc, cols, ref, nv, n0, cb, W, Jf):
    """Jf (row-major 6 × nv per configuration) from the block's columns; the other columns
    are zero, in the local reference C_IEᵀ 0 (whose signs the single call gives them)."""
    full = nc == nv
    for b in range(cb):
        a = 6 * nv * (n0 + b)
        if not full:
            if ref == REF_LOCAL:
                z0 = W[0, b] * 0.0 + W[4, b] * 0.0 + W[8, b] * 0.0
                z1 = W[1, b] * 0.0 + W[5, b] * 0.0 + W[9, b] * 0.0
                z2 = W[2, b] * 0.0 + W[6, b] * 0.0 + W[10, b] * 0.0
            else:
                z0 = z1 = z2 = 0.0
            for blk in range(0, 6 * nv, 3 * nv):
                for k in range(a + blk, a + blk + nv):
                    Jf[k] = z0
                for k in range(a + blk + nv, a + blk + 2 * nv):
                    Jf[k] = z1
                for k in range(a + blk + 2 * nv, a + blk + 3 * nv):
                    Jf[k] = z2
        for j in range(nc):
            k = a + cols[j]
            r = 12 + 6 * j
            Jf[k], Jf[k + nv], Jf[k + 2 * nv] = W[r, b], W[r + 1, b], W[r + 2, b]
            Jf[k + 3 * nv], Jf[k + 4 * nv], Jf[k + 5 * nv] = W[r + 3, b], W[r + 4, b], \
                W[r + 5, b]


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
    nc, cols, rotc = _columns(p, nv)
    W = np.empty((12 + 6 * nc, SOA))
    Qs = np.empty((max(nq, 1), SOA))
    SC = np.empty((2, SOA))
    QOK = np.empty(SOA, np.uint8)
    st = OK
    for n0 in range(0, B, SOA):
        cb = min(SOA, B - n0)
        bad = _gather(qf, nq, n0, cb, Qs, SC)
        QOK[:] = 1
        _identity(W, 0, cb)
        r = 12
        for i in range(int(p[0])):
            o = PLAN_H + PLAN_R * i
            kind = p[o]
            if kind == K_FREE:
                _free_lin(p, o, cb, W, r)
            _rec(p, o, Qs, cb, W, 0, 0, SC, QOK)
            if kind != K_FIXED:
                _col_rec(p, o, cb, W, r)
                r += 36 if kind == K_FREE else 6
        _finish(nc, rotc, ref, cb, W)
        _write_jac(nc, cols, ref, nv, n0, cb, W, Jf)
        st = max(st, _status(qf, nq, n0, cb, bad, QOK))
    return st


# -- forward kinematics of every body ------------------------------------------------------
@njit(**_opts)
def fk_plan_batch(p, q, T):
    """_core.fk_plan for a (B, nq) batch (C-contiguous): T (B, nb, 4, 4), SOA
    configurations at a time (12 rows per body; rows 12 nb … 12 nb + 11: the world)."""
    B, nq = q.shape
    nb = int(p[0])
    qf = q.reshape(-1)
    Tf = T.reshape(-1)
    W = np.empty((12 * (nb + 1), SOA))
    Qs = np.empty((max(nq, 1), SOA))
    SC = np.empty((2, SOA))
    QOK = np.empty(SOA, np.uint8)
    _identity(W, 12 * nb, SOA)
    st = OK
    for n0 in range(0, B, SOA):
        cb = min(SOA, B - n0)
        bad = _gather(qf, nq, n0, cb, Qs, SC)
        QOK[:] = 1
        for i in range(nb):
            o = PLAN_H + PLAN_R * i
            par = int(p[o + 4])
            _rec(p, o, Qs, cb, W, 12 * (par if par >= 0 else nb), 12 * int(p[o + 5]), SC, QOK)
        for b in range(cb):
            a = 16 * nb * (n0 + b)
            for i in range(nb):
                for k in range(12):
                    Tf[a + 16 * i + k] = W[12 * i + k, b]
                Tf[a + 16 * i + 12] = Tf[a + 16 * i + 13] = Tf[a + 16 * i + 14] = 0.0
                Tf[a + 16 * i + 15] = 1.0
        st = max(st, _status(qf, nq, n0, cb, bad, QOK))
    return st
