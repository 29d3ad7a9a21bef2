"""Structure-of-arrays rollout kernel for batches of quadrotors (SIMD lanes over vehicles).

Vehicles run in blocks of ``L`` lanes. A block's state is a flat array, component k of lane v
at ``k * L + v`` (17 rows: r, ξ, v, ω, 4 motor speeds; the motor rows are padding without
motor dynamics). Every pass is one loop over the lanes whose body is branch-free scalar code
with compile-time row offsets, so LLVM vectorizes it: per RKMK4 sub-step, the first stage's
rates, three passes that form the stage state x ⊕ c k and its rates and dexp⁻¹ together, and
the update; per control step the geometric controller and the unsaturated allocation.
Parameters come as one flat vector (:func:`pack_params`). The arithmetic is that of
``_kernels`` (``_rates_row``, ``rkmk4_rows``), ``_control_kernels.wrench_geometric`` and
``allocation._unsaturated`` term by term, to round-off: multiply-adds are fused, divisions by
constants are products with reciprocals, and cos(a/2), sin(a/2)/a of the attitude update are
their Taylor series (error < 1e-18 for a = h |δθ| ≤ ``A_SERIES``; beyond it, a sub-step
turning by more than 1 rad, the lane's state becomes NaN and
:func:`robodyn.rotorcraft.batch.rollout` reruns that vehicle on the row kernel). Ground effect,
rotor and frame drag have their own loop, so the plain model pays nothing for them. A
saturated allocation or a non-geometric controller is computed per lane with the
``allocation`` and ``_control_kernels`` functions themselves.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from robodyn.rotorcraft import _control_kernels as CK
from robodyn.rotorcraft import _kernels as K
from robodyn.rotorcraft.allocation import PRIORITIZED, allocate_speeds
from robodyn.rotorcraft.trajectories import NREF, ref_eval

L = 64  # lanes per block
NR = 4  # rotors (quadrotors only)
NXL = 17  # state rows of a block
NDL = 16  # tangent rows
NPRM = 64  # packed parameters: geo (4 × 8), sc (14), J (9), Jinv (9)
SC0, J0, JI0 = 32, 32 + K.NSC, 32 + K.NSC + 9
A_SERIES = 1.0  # rad per sub-step (200 rad/s at 5 ms)
CHUNK = 512  # control steps per reference table
_FM = {"contract"}  # fused multiply-adds (no reassociation)
_SIXTH, _TWELFTH = 1.0 / 6.0, 1.0 / 12.0  # products, not divisions, in the lanes


def pack_params(geo: np.ndarray, sc: np.ndarray, J: np.ndarray, Jinv: np.ndarray) -> np.ndarray:
    """One flat float64 vector of a quadrotor's kernel arrays (layout: see NPRM)."""
    return np.concatenate([geo.ravel(), sc, J.ravel(), Jinv.ravel()])


@njit(cache=True, error_model="numpy", fastmath=_FM, inline="always")
def _half_angle(a):
    """(cos(a/2), sin(a/2)/a) by their Taylor series in z = a²/4 (7 terms, Horner; the first
    term left out is below 1e-18 for a ≤ A_SERIES)."""
    z = 0.25 * a * a
    c = 1.0 - z * 0.005494505494505495
    s = 1.0 - z * 0.004761904761904762
    c = 1.0 - z * 0.007575757575757576 * c
    s = 1.0 - z * 0.00641025641025641 * s
    c = 1.0 - z * 0.011111111111111112 * c
    s = 1.0 - z * 0.00909090909090909 * s
    c = 1.0 - z * 0.017857142857142856 * c
    s = 1.0 - z * 0.013888888888888888 * s
    c = 1.0 - z * 0.03333333333333333 * c
    s = 1.0 - z * 0.023809523809523808 * s
    c = 1.0 - z * 0.08333333333333333 * c
    s = 1.0 - z * 0.05 * s
    c = 1.0 - z * 0.5 * c
    s = 1.0 - z * 0.16666666666666666 * s
    return c, 0.5 * s


@njit(cache=True, error_model="numpy", fastmath=_FM, inline="always")
def _rotor(prm, o, u, os_, c20, c21, c22, pz, vax, vay, vaz, wx, wy, wz, cst, aero):
    """Force, moment about the CoM and motor rate of the rotor whose geometry is prm[o : o + 8]
    (the loop body of ``_kernels._rates_row``; selects as blends, so the lanes have no branch;
    ``aero`` — ground effect, rotor drag — is a compile-time constant at every call)."""
    _, _, b, d, wmin, wmax, krd, mf, itau, R, gef = cst
    rxi, ryi, rzi = prm[o], prm[o + 1], prm[o + 2]
    nx_, ny_, nz_ = prm[o + 3], prm[o + 4], prm[o + 5]
    spin, eta = prm[o + 6], prm[o + 7]
    cu = np.minimum(np.maximum(u, wmin), wmax)
    om = mf * os_ + (1.0 - mf) * cu
    w2_ = eta * om * om
    T = b * w2_
    if aero:
        hz = pz + c20 * rxi + c21 * ryi + c22 * rzi
        # hz ≤ 0: R / (4 · 5e-324) = inf → the cap; without ground effect T / 1
        ratio = gef * np.minimum(R / (4.0 * np.maximum(hz, 5e-324)), K.GE_MAX_RATIO)
        T = T / (1.0 - ratio * ratio)
    Fx, Fy, Fz = T * nx_, T * ny_, T * nz_
    if aero:
        hx = vax + wy * rzi - wz * ryi
        hy = vay + wz * rxi - wx * rzi
        hh = vaz + wx * ryi - wy * rxi
        dn = hx * nx_ + hy * ny_ + hh * nz_
        k = -krd * om * eta
        Fx += k * (hx - dn * nx_)
        Fy += k * (hy - dn * ny_)
        Fz += k * (hh - dn * nz_)
    q = -spin * d * w2_
    return (Fx, Fy, Fz, ryi * Fz - rzi * Fy + q * nx_, rzi * Fx - rxi * Fz + q * ny_,
            rxi * Fy - ryi * Fx + q * nz_, (cu - os_) * itau)


@njit(cache=True, error_model="numpy", fastmath=_FM, inline="always")
def _consts(prm):
    """The scalars of ``_rates_core``, read (and inverted) once per block pass."""
    mf = 1.0 if prm[SC0 + K.NM] > 0.0 else 0.0
    itau = 1.0 / prm[SC0 + K.TAU] if mf > 0.0 else 0.0
    gef = 1.0 if prm[SC0 + K.GE] > 0.0 else 0.0
    return (1.0 / prm[SC0 + K.M], prm[SC0 + K.G], prm[SC0 + K.B], prm[SC0 + K.D],
            prm[SC0 + K.WMIN], prm[SC0 + K.WMAX], prm[SC0 + K.KRD], mf, itau, prm[SC0 + K.RADIUS],
            gef)


@njit(cache=True, error_model="numpy", fastmath=_FM, inline="always")
def _aero(prm):
    """Whether ground effect, rotor drag or frame drag is on (else the plain lane loop)."""
    return (prm[SC0 + K.GE] > 0.0 or prm[SC0 + K.KRD] != 0.0 or prm[SC0 + K.CDX] != 0.0
            or prm[SC0 + K.CDY] != 0.0 or prm[SC0 + K.CDZ] != 0.0)


@njit(cache=True, error_model="numpy", fastmath=_FM, inline="always")
def _rates_core(prm, cst, aero, pz, qw, qx, qy, qz, vx, vy, vz, wx, wy, wz, o0, o1, o2, o3, u0, u1,
                u2, u3, w0, w1, w2):
    """The tangent rate (16 numbers) of one lane's state (``_kernels._rates_row``)."""
    im, g = cst[0], cst[1]
    c00, c01, c02, c10, c11, c12, c20, c21, c22 = K._rot(qw, qx, qy, qz)
    ax, ay, az = vx - w0, vy - w1, vz - w2
    vax = c00 * ax + c10 * ay + c20 * az
    vay = c01 * ax + c11 * ay + c21 * az
    vaz = c02 * ax + c12 * ay + c22 * az
    fx, fy, fz, mx, my, mz, m0 = _rotor(prm, 0, u0, o0, c20, c21, c22, pz, vax, vay, vaz, wx, wy,
                                        wz, cst, aero)
    Fx, Fy, Fz, Mx, My, Mz, m1 = _rotor(prm, 8, u1, o1, c20, c21, c22, pz, vax, vay, vaz, wx, wy,
                                        wz, cst, aero)
    fx, fy, fz, mx, my, mz = fx + Fx, fy + Fy, fz + Fz, mx + Mx, my + My, mz + Mz
    Fx, Fy, Fz, Mx, My, Mz, m2 = _rotor(prm, 16, u2, o2, c20, c21, c22, pz, vax, vay, vaz, wx,
                                        wy, wz, cst, aero)
    fx, fy, fz, mx, my, mz = fx + Fx, fy + Fy, fz + Fz, mx + Mx, my + My, mz + Mz
    Fx, Fy, Fz, Mx, My, Mz, m3 = _rotor(prm, 24, u3, o3, c20, c21, c22, pz, vax, vay, vaz, wx,
                                        wy, wz, cst, aero)
    fx, fy, fz, mx, my, mz = fx + Fx, fy + Fy, fz + Fz, mx + Mx, my + My, mz + Mz
    if aero:
        sp = math.sqrt(vax * vax + vay * vay + vaz * vaz)
        fx -= prm[SC0 + K.CDX] * sp * vax
        fy -= prm[SC0 + K.CDY] * sp * vay
        fz -= prm[SC0 + K.CDZ] * sp * vaz
    hx = prm[J0] * wx + prm[J0 + 1] * wy + prm[J0 + 2] * wz
    hy = prm[J0 + 3] * wx + prm[J0 + 4] * wy + prm[J0 + 5] * wz
    hz = prm[J0 + 6] * wx + prm[J0 + 7] * wy + prm[J0 + 8] * wz
    tx = mx - (wy * hz - wz * hy)
    ty = my - (wz * hx - wx * hz)
    tz = mz - (wx * hy - wy * hx)
    return (vx, vy, vz, wx, wy, wz,
            (c00 * fx + c01 * fy + c02 * fz) * im,
            (c10 * fx + c11 * fy + c12 * fz) * im,
            (c20 * fx + c21 * fy + c22 * fz) * im - g,
            prm[JI0] * tx + prm[JI0 + 1] * ty + prm[JI0 + 2] * tz,
            prm[JI0 + 3] * tx + prm[JI0 + 4] * ty + prm[JI0 + 5] * tz,
            prm[JI0 + 6] * tx + prm[JI0 + 7] * ty + prm[JI0 + 8] * tz,
            m0, m1, m2, m3)


@njit(cache=True, error_model="numpy", fastmath=_FM, inline="always")
def _store(Kd, v, r):
    """Kd[:, v] ← the 16 rates r (rows with compile-time offsets)."""
    Kd[v], Kd[L + v], Kd[2 * L + v], Kd[3 * L + v] = r[0], r[1], r[2], r[3]
    Kd[4 * L + v], Kd[5 * L + v], Kd[6 * L + v], Kd[7 * L + v] = r[4], r[5], r[6], r[7]
    Kd[8 * L + v], Kd[9 * L + v], Kd[10 * L + v], Kd[11 * L + v] = r[8], r[9], r[10], r[11]
    Kd[12 * L + v], Kd[13 * L + v], Kd[14 * L + v], Kd[15 * L + v] = r[12], r[13], r[14], r[15]


@njit(cache=True, error_model="numpy", fastmath=_FM, inline="always")
def _rates_lane(X, Uc, v, w0, w1, w2, prm, cst, aero, Kd):
    r = _rates_core(prm, cst, aero, X[2 * L + v], X[3 * L + v], X[4 * L + v], X[5 * L + v],
                    X[6 * L + v], X[7 * L + v], X[8 * L + v], X[9 * L + v], X[10 * L + v],
                    X[11 * L + v], X[12 * L + v], X[13 * L + v], X[14 * L + v],
                    X[15 * L + v], X[16 * L + v], Uc[v], Uc[L + v], Uc[2 * L + v],
                    Uc[3 * L + v], w0, w1, w2)
    _store(Kd, v, r)


@njit(cache=True, error_model="numpy", fastmath=_FM)
def _rates_lanes(X, Uc, w0, w1, w2, prm, Kd):
    """Kd ← f(X, Uc) for every lane (the first RKMK4 stage); one loop with aerodynamic effects
    and one without, so that the lanes have no branch."""
    cst = _consts(prm)
    if _aero(prm):
        for v in range(L):
            _rates_lane(X, Uc, v, w0, w1, w2, prm, cst, True, Kd)
    else:
        for v in range(L):
            _rates_lane(X, Uc, v, w0, w1, w2, prm, cst, False, Kd)


@njit(cache=True, error_model="numpy", fastmath=_FM, inline="always")
def _qstep(w, x, y, z, a0, a1, a2):
    """ξ ⊗ exp(a) normalized (``_kernels._oplus_row``); NaN beyond |a| = A_SERIES."""
    a = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
    c, s = _half_angle(a)
    c += math.sqrt(np.minimum(A_SERIES - a, 0.0))  # + 0, or NaN beyond the series' range
    bw, bx, by, bz = c, s * a0, s * a1, s * a2
    ow = w * bw - x * bx - y * by - z * bz
    ox = w * bx + x * bw + y * bz - z * by
    oy = w * by - x * bz + y * bw + z * bx
    oz = w * bz + x * by - y * bx + z * bw
    n = 1.0 / math.sqrt(ow * ow + ox * ox + oy * oy + oz * oz)
    return ow * n, ox * n, oy * n, oz * n


@njit(cache=True, error_model="numpy", fastmath=_FM, inline="always")
def _stage_lane(X, Kp, c, Uc, v, w0, w1, w2, prm, cst, aero, Kd):
    th0, th1, th2 = c * Kp[3 * L + v], c * Kp[4 * L + v], c * Kp[5 * L + v]
    qw, qx, qy, qz = _qstep(X[3 * L + v], X[4 * L + v], X[5 * L + v], X[6 * L + v],
                            th0, th1, th2)
    r = _rates_core(prm, cst, aero, X[2 * L + v] + c * Kp[2 * L + v], qw, qx, qy, qz,
                    X[7 * L + v] + c * Kp[6 * L + v], X[8 * L + v] + c * Kp[7 * L + v],
                    X[9 * L + v] + c * Kp[8 * L + v], X[10 * L + v] + c * Kp[9 * L + v],
                    X[11 * L + v] + c * Kp[10 * L + v], X[12 * L + v] + c * Kp[11 * L + v],
                    X[13 * L + v] + c * Kp[12 * L + v], X[14 * L + v] + c * Kp[13 * L + v],
                    X[15 * L + v] + c * Kp[14 * L + v], X[16 * L + v] + c * Kp[15 * L + v],
                    Uc[v], Uc[L + v], Uc[2 * L + v], Uc[3 * L + v], w0, w1, w2)
    _store(Kd, v, r)
    # J_r⁻¹(θ) ω ≈ ω + ½ θ×ω + 1/12 θ×(θ×ω)
    e0, e1, e2 = r[3], r[4], r[5]
    c0 = th1 * e2 - th2 * e1
    c1 = th2 * e0 - th0 * e2
    c2 = th0 * e1 - th1 * e0
    cc0 = th1 * c2 - th2 * c1
    cc1 = th2 * c0 - th0 * c2
    cc2 = th0 * c1 - th1 * c0
    Kd[3 * L + v] = e0 + 0.5 * c0 + cc0 * _TWELFTH
    Kd[4 * L + v] = e1 + 0.5 * c1 + cc1 * _TWELFTH
    Kd[5 * L + v] = e2 + 0.5 * c2 + cc2 * _TWELFTH


@njit(cache=True, error_model="numpy", fastmath=_FM)
def _stage_rates_lanes(X, Kp, c, Uc, w0, w1, w2, prm, Kd):
    """Kd ← dexp⁻¹(θ) f(X ⊕ θ) with θ = c Kp: a later RKMK4 stage, state and rate in one pass
    (``_kernels._oplus_row``, ``_rates_row``, ``_dexpinv_row``)."""
    cst = _consts(prm)
    if _aero(prm):
        for v in range(L):
            _stage_lane(X, Kp, c, Uc, v, w0, w1, w2, prm, cst, True, Kd)
    else:
        for v in range(L):
            _stage_lane(X, Kp, c, Uc, v, w0, w1, w2, prm, cst, False, Kd)


@njit(cache=True, error_model="numpy", fastmath=_FM)
def _final_lanes(X, K1, K2, K3, K4, h, Out):
    """Out ← X ⊕ h (K1 + 2 K2 + 2 K3 + K4) / 6 (the RKMK4 update)."""
    for v in range(L):
        d0 = (K1[v] + 2.0 * K2[v] + 2.0 * K3[v] + K4[v]) * _SIXTH
        d1 = (K1[L + v] + 2.0 * K2[L + v] + 2.0 * K3[L + v] + K4[L + v]) * _SIXTH
        d2 = (K1[2 * L + v] + 2.0 * K2[2 * L + v] + 2.0 * K3[2 * L + v] + K4[2 * L + v]) * _SIXTH
        d3 = (K1[3 * L + v] + 2.0 * K2[3 * L + v] + 2.0 * K3[3 * L + v] + K4[3 * L + v]) * _SIXTH
        d4 = (K1[4 * L + v] + 2.0 * K2[4 * L + v] + 2.0 * K3[4 * L + v] + K4[4 * L + v]) * _SIXTH
        d5 = (K1[5 * L + v] + 2.0 * K2[5 * L + v] + 2.0 * K3[5 * L + v] + K4[5 * L + v]) * _SIXTH
        Out[v] = X[v] + h * d0
        Out[L + v] = X[L + v] + h * d1
        Out[2 * L + v] = X[2 * L + v] + h * d2
        (Out[3 * L + v], Out[4 * L + v], Out[5 * L + v],
         Out[6 * L + v]) = _qstep(X[3 * L + v], X[4 * L + v], X[5 * L + v], X[6 * L + v],
                                  h * d3, h * d4, h * d5)
        for k in range(7, NXL):
            j = (k - 1) * L + v
            Out[k * L + v] = X[k * L + v] + h * ((K1[j] + 2.0 * K2[j] + 2.0 * K3[j] + K4[j])
                                                 * _SIXTH)


@njit(cache=True, error_model="numpy", fastmath=_FM)
def _geometric_lanes(X, g, ref, cpsi, spsi, prm, Uw):
    """Uw ← the wrench of ``_control_kernels.wrench_geometric`` for every lane."""
    m, grav = prm[SC0 + K.M], prm[SC0 + K.G]
    J00, J01, J02, J10, J11, J12, J20, J21, J22 = (prm[J0], prm[J0 + 1], prm[J0 + 2],
                                                   prm[J0 + 3], prm[J0 + 4], prm[J0 + 5],
                                                   prm[J0 + 6], prm[J0 + 7], prm[J0 + 8])
    g0, g1, g2, g3, g4, g5 = g[0], g[1], g[2], g[3], g[4], g[5]
    g6, g7, g8, g9, g10, g11 = g[6], g[7], g[8], g[9], g[10], g[11]
    r0, r1, r2, r3, r4, r5 = ref[0], ref[1], ref[2], ref[3], ref[4], ref[5]
    ma0, ma1, ma2 = m * ref[6], m * ref[7], m * ref[8]
    jx, jy, jz = m * ref[9], m * ref[10], m * ref[11]
    yr = ref[16]
    fmin = 1e-3 * m * grav
    for v in range(L):
        R00, R01, R02, R10, R11, R12, R20, R21, R22 = K._rot(X[3 * L + v], X[4 * L + v],
                                                             X[5 * L + v], X[6 * L + v])
        F0 = -g0 * (X[v] - r0) - g3 * (X[7 * L + v] - r3) + ma0
        F1 = -g1 * (X[L + v] - r1) - g4 * (X[8 * L + v] - r4) + ma1
        F2 = -g2 * (X[2 * L + v] - r2) - g5 * (X[9 * L + v] - r5) + ma2
        F2 += m * grav
        F2 = np.maximum(F2, fmin)
        # _desired_frame
        nf = math.sqrt(F0 * F0 + F1 * F1 + F2 * F2)
        b3x, b3y, b3z = F0 / nf, F1 / nf, F2 / nf
        b2x, b2y, b2z = -b3z * spsi, b3z * cpsi, b3x * spsi - b3y * cpsi
        n2 = math.sqrt(b2x * b2x + b2y * b2y + b2z * b2z)
        b2x, b2y, b2z = b2x / n2, b2y / n2, b2z / n2
        D00 = b2y * b3z - b2z * b3y
        D10 = b2z * b3x - b2x * b3z
        D20 = b2x * b3y - b2y * b3x
        D01, D11, D21 = b2x, b2y, b2z
        D02, D12, D22 = b3x, b3y, b3z
        Uw[v] = np.maximum(F0 * R02 + F1 * R12 + F2 * R22, 0.0)
        pj = jx * D02 + jy * D12 + jz * D22
        dbx, dby, dbz = (jx - pj * D02) / nf, (jy - pj * D12) / nf, (jz - pj * D22) / nf
        Od0 = -(dbx * D01 + dby * D11 + dbz * D21)
        Od1 = dbx * D00 + dby * D10 + dbz * D20
        Od2 = yr * D22
        E00 = D00 * R00 + D10 * R10 + D20 * R20
        E01 = D00 * R01 + D10 * R11 + D20 * R21
        E02 = D00 * R02 + D10 * R12 + D20 * R22
        E10 = D01 * R00 + D11 * R10 + D21 * R20
        E11 = D01 * R01 + D11 * R11 + D21 * R21
        E12 = D01 * R02 + D11 * R12 + D21 * R22
        E20 = D02 * R00 + D12 * R10 + D22 * R20
        E21 = D02 * R01 + D12 * R11 + D22 * R21
        E22 = D02 * R02 + D12 * R12 + D22 * R22
        eR0 = 0.5 * (E21 - E12)
        eR1 = 0.5 * (E02 - E20)
        eR2 = 0.5 * (E10 - E01)
        wd0 = E00 * Od0 + E10 * Od1 + E20 * Od2
        wd1 = E01 * Od0 + E11 * Od1 + E21 * Od2
        wd2 = E02 * Od0 + E12 * Od1 + E22 * Od2
        w0, w1, w2 = X[10 * L + v], X[11 * L + v], X[12 * L + v]
        h0 = J00 * w0 + J01 * w1 + J02 * w2
        h1 = J10 * w0 + J11 * w1 + J12 * w2
        h2 = J20 * w0 + J21 * w1 + J22 * w2
        c0 = w1 * wd2 - w2 * wd1
        c1 = w2 * wd0 - w0 * wd2
        c2 = w0 * wd1 - w1 * wd0
        Uw[L + v] = (-g6 * eR0 - g9 * (w0 - wd0) + (w1 * h2 - w2 * h1)
                     - (J00 * c0 + J01 * c1 + J02 * c2))
        Uw[2 * L + v] = (-g7 * eR1 - g10 * (w1 - wd1) + (w2 * h0 - w0 * h2)
                         - (J10 * c0 + J11 * c1 + J12 * c2))
        Uw[3 * L + v] = (-g8 * eR2 - g11 * (w2 - wd2) + (w0 * h1 - w1 * h0)
                         - (J20 * c0 + J21 * c1 + J22 * c2))


@njit(cache=True, error_model="numpy", fastmath=_FM)
def _alloc_lanes(Uw, A, P, lo, hi, amode, Uc, flag):
    """Uc ← √(A⁺ U) where that is the exact, unsaturated allocation (``_unsaturated``), or
    √clip(A⁺ U) (``clip``); flag[v] = 1 where the full prioritized allocation is needed."""
    P0 = (P[0, 0], P[1, 0], P[2, 0], P[3, 0])
    P1 = (P[0, 1], P[1, 1], P[2, 1], P[3, 1])
    P2 = (P[0, 2], P[1, 2], P[2, 2], P[3, 2])
    P3 = (P[0, 3], P[1, 3], P[2, 3], P[3, 3])
    A0 = (A[0, 0], A[0, 1], A[0, 2], A[0, 3])
    A1 = (A[1, 0], A[1, 1], A[1, 2], A[1, 3])
    A2 = (A[2, 0], A[2, 1], A[2, 2], A[2, 3])
    A3 = (A[3, 0], A[3, 1], A[3, 2], A[3, 3])
    los = (lo[0], lo[1], lo[2], lo[3])
    his = (hi[0], hi[1], hi[2], hi[3])
    dead = False
    for i in range(NR):
        dead = dead or his[i] <= los[i]
    if amode != PRIORITIZED:  # clip
        for v in range(L):
            U0, U1, U2, U3 = Uw[v], Uw[L + v], Uw[2 * L + v], Uw[3 * L + v]
            for i in range(NR):
                x = P0[i] * U0 + P1[i] * U1 + P2[i] * U2 + P3[i] * U3
                Uc[i * L + v] = math.sqrt(np.minimum(np.maximum(x, los[i]), his[i]))
            flag[v] = 0.0
        return
    for v in range(L):
        U0, U1, U2, U3 = Uw[v], Uw[L + v], Uw[2 * L + v], Uw[3 * L + v]
        bad = dead
        e0, e1, e2, e3 = U0, U1, U2, U3
        for i in range(NR):
            x = P0[i] * U0 + P1[i] * U1 + P2[i] * U2 + P3[i] * U3
            bad = bad | (x < los[i]) | (x > his[i])
            Uc[i * L + v] = math.sqrt(x)
            e0 -= A0[i] * x
            e1 -= A1[i] * x
            e2 -= A2[i] * x
            e3 -= A3[i] * x
        err = e0 * e0 + e1 * e1 + e2 * e2 + e3 * e3
        rn = U0 * U0 + U1 * U1 + U2 * U2 + U3 * U3
        exact = (err <= 1e-24 * rn) | (err <= 1e-28)
        flag[v] = np.float64(bad) + (1.0 - np.float64(exact))  # ≠ 0: the full allocation


@njit(cache=True, error_model="numpy", fastmath=_FM)
def _block(X, Ul, b0, s0, ns, tab, dtc, nsub, kind, gains, A, P, lo, hi, amode, wind, wdt,
           prm, log_every, X_out, U_out):
    """Vehicles b0 … b0 + L − 1 (those < N) through control steps s0 … s0 + ns − 1."""
    N, nx = X.shape
    nb = min(L, N - b0)
    S = np.empty(NXL * L)
    Y = np.empty(NXL * L)
    K1 = np.empty(NDL * L)
    K2 = np.empty(NDL * L)
    K3 = np.empty(NDL * L)
    K4 = np.empty(NDL * L)
    Uw = np.empty(4 * L)
    Uc = np.empty(NR * L)
    flag = np.empty(L)
    for v in range(L):
        src = b0 + (v if v < nb else 0)
        for k in range(NXL):
            S[k * L + v] = X[src, k] if k < nx else 0.0
    xl = np.empty(nx)
    Uv = np.empty(4)
    out = np.empty(NR)
    tmp = np.zeros((2, NR))
    W = np.zeros((4, 3, 3))
    m, grav = prm[SC0 + K.M], prm[SC0 + K.G]
    J = prm[J0 : J0 + 9].reshape(3, 3).copy()
    h = dtc / nsub
    nw = wind.shape[0]
    for j in range(ns):
        s = s0 + j
        t = s * dtc
        ref = tab[j]
        if kind == CK.GEOMETRIC:
            _geometric_lanes(S, gains, ref, math.cos(ref[15]), math.sin(ref[15]), prm, Uw)
        else:
            for v in range(nb):
                for k in range(nx):
                    xl[k] = S[k * L + v]
                CK.control_wrench(kind, gains, xl, ref, m, grav, J, Uv, W)
                for a in range(4):
                    Uw[a * L + v] = Uv[a]
        _alloc_lanes(Uw, A, P, lo, hi, amode, Uc, flag)
        for v in range(nb):
            if flag[v] != 0.0:
                for a in range(4):
                    Uv[a] = Uw[a * L + v]
                allocate_speeds(A, P, Uv, lo, hi, amode, out, tmp)
                for i in range(NR):
                    Uc[i * L + v] = out[i]
        for q in range(nsub):
            kw = min(int((t + q * h) / wdt + 1e-9), nw - 1)
            w0, w1, w2 = wind[kw, 0], wind[kw, 1], wind[kw, 2]
            _rates_lanes(S, Uc, w0, w1, w2, prm, K1)
            _stage_rates_lanes(S, K1, 0.5 * h, Uc, w0, w1, w2, prm, K2)
            _stage_rates_lanes(S, K2, 0.5 * h, Uc, w0, w1, w2, prm, K3)
            _stage_rates_lanes(S, K3, h, Uc, w0, w1, w2, prm, K4)
            _final_lanes(S, K1, K2, K3, K4, h, Y)
            S, Y = Y, S
        if log_every > 0 and (s + 1) % log_every == 0:
            k = (s + 1) // log_every
            for v in range(nb):
                for c in range(nx):
                    X_out[k, b0 + v, c] = S[c * L + v]
                for c in range(NR):
                    U_out[k - 1, b0 + v, c] = Uc[c * L + v]
    for v in range(nb):
        for k in range(nx):
            X[b0 + v, k] = S[k * L + v]
        for k in range(NR):
            Ul[b0 + v, k] = Uc[k * L + v]


@njit(cache=True, error_model="numpy", fastmath=_FM)
def _ref_table(rkind, rdata, s0, ns, dtc, tab):
    for j in range(ns):
        ref_eval(rkind, rdata, (s0 + j) * dtc, tab[j])


@njit(cache=True, error_model="numpy", fastmath=_FM)
def rollout_serial(X, Ul, nsteps, dtc, nsub, kind, gains, rkind, rdata, A, P, lo, hi, amode,
                   wind, wdt, prm, log_every, X_out, U_out):
    """All vehicles of X (N, nx) through nsteps control steps, block after block."""
    tab = np.empty((min(CHUNK, nsteps), NREF))
    for s0 in range(0, nsteps, CHUNK):
        ns = min(CHUNK, nsteps - s0)
        _ref_table(rkind, rdata, s0, ns, dtc, tab)
        for b0 in range(0, X.shape[0], L):
            _block(X, Ul, b0, s0, ns, tab, dtc, nsub, kind, gains, A, P, lo, hi, amode, wind,
                   wdt, prm, log_every, X_out, U_out)


@njit(cache=True, error_model="numpy", parallel=True)
def rollout_parallel(X, Ul, nsteps, dtc, nsub, kind, gains, rkind, rdata, A, P, lo, hi, amode,
                     wind, wdt, prm, log_every, X_out, U_out):
    """:func:`rollout_serial` with the blocks in parallel (numba ``prange``)."""
    tab = np.empty((min(CHUNK, nsteps), NREF))
    nblk = (X.shape[0] + L - 1) // L
    for s0 in range(0, nsteps, CHUNK):
        ns = min(CHUNK, nsteps - s0)
        _ref_table(rkind, rdata, s0, ns, dtc, tab)
        for ib in prange(nblk):
            _block(X, Ul, ib * L, s0, ns, tab, dtc, nsub, kind, gains, A, P, lo, hi, amode,
                   wind, wdt, prm, log_every, X_out, U_out)
