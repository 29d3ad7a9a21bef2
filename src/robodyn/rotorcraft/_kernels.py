"""Compiled multicopter kernels: rigid-body rates, x ⊕ dx, and the RKMK4 step.

State  x = (I_r (3), ξ_IB (4, w x y z), I_v (3), B_ω (3), ω_rotor (nm)),  nx = 13 + nm
Tangent δ = (I_ṙ (3), B_δθ (3), I_v̇ (3), B_ω̇ (3), ω̇_rotor (nm)),        ndx = 12 + nm
(nm = n when the motors have a time constant, else 0.)

Packed parameters (see ``vehicle.pack``):
  geo (n, GEO): rotor position B_r_i (0:3), unit axis B_n_i (3:6), spin s_i (6), efficiency η_i (7)
  sc (NSC,): scalars, indices below; J, Jinv (3, 3).
Per rotor: T_i = η_i b ω_i² κ_ge,i along n_i, reaction torque −s_i η_i d ω_i² n_i, linear rotor
drag H_i = −k_rd ω_i (v_hub − (v_hub·n_i) n_i); frame drag D = −c ⊙ |v_a| v_a (body axes).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

GEO = 8
M, G, B, D, TAU, WMIN, WMAX, KRD, CDX, CDY, CDZ, RADIUS, GE, NM = range(14)
NSC = 14
GE_MAX_RATIO = 0.5  # Cheeseman-Bennett is used for R/(4 z) up to this value (z/R >= 0.5)


@njit(cache=True, error_model="numpy", inline="always")
def quat_to_rotmat(q, C):
    w, x, y, z = q[0], q[1], q[2], q[3]
    C[0, 0] = 1.0 - 2.0 * (y * y + z * z)
    C[0, 1] = 2.0 * (x * y - w * z)
    C[0, 2] = 2.0 * (x * z + w * y)
    C[1, 0] = 2.0 * (x * y + w * z)
    C[1, 1] = 1.0 - 2.0 * (x * x + z * z)
    C[1, 2] = 2.0 * (y * z - w * x)
    C[2, 0] = 2.0 * (x * z - w * y)
    C[2, 1] = 2.0 * (y * z + w * x)
    C[2, 2] = 1.0 - 2.0 * (x * x + y * y)


@njit(cache=True, error_model="numpy", inline="always")
def _clip(v, lo, hi):
    return lo if v < lo else (hi if v > hi else v)


@njit(cache=True, error_model="numpy", inline="always")
def _rot(w, x, y, z):
    """The 9 entries of C(ξ), row by row."""
    return (1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y),
            2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x),
            2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y))


@njit(cache=True, error_model="numpy")
def _rates_row(S, xr, orw, u, w0, w1, w2, geo, sc, J, Jinv):
    """S[orw, :ndx] = f(S[xr], u) for the wind (w0, w1, w2): the tangent rate of the state."""
    n = geo.shape[0]
    nm = int(sc[NM])
    c00, c01, c02, c10, c11, c12, c20, c21, c22 = _rot(S[xr, 3], S[xr, 4], S[xr, 5], S[xr, 6])
    wx, wy, wz = S[xr, 10], S[xr, 11], S[xr, 12]
    m, b, d = sc[M], sc[B], sc[D]
    # airspeed in the body frame
    ax, ay, az = S[xr, 7] - w0, S[xr, 8] - w1, S[xr, 9] - w2
    vax = c00 * ax + c10 * ay + c20 * az
    vay = c01 * ax + c11 * ay + c21 * az
    vaz = c02 * ax + c12 * ay + c22 * az
    fx = fy = fz = 0.0
    mx = my = mz = 0.0
    krd, ge, R = sc[KRD], sc[GE], sc[RADIUS]
    for i in range(n):
        if nm > 0:
            om = S[xr, 13 + i]
        else:
            om = _clip(u[i], sc[WMIN], sc[WMAX])
        rx, ry, rz = geo[i, 0], geo[i, 1], geo[i, 2]
        nx_, ny_, nz_ = geo[i, 3], geo[i, 4], geo[i, 5]
        eta = geo[i, 7]
        w2 = eta * om * om
        T = b * w2
        if ge > 0.0:
            hz = S[xr, 2] + c20 * rx + c21 * ry + c22 * rz
            ratio = R / (4.0 * hz) if hz > 0.0 else GE_MAX_RATIO
            ratio = min(ratio, GE_MAX_RATIO)
            T = T / (1.0 - ratio * ratio)
        Fx, Fy, Fz = T * nx_, T * ny_, T * nz_
        if krd != 0.0:
            hx = vax + wy * rz - wz * ry
            hy = vay + wz * rx - wx * rz
            hh = vaz + wx * ry - wy * rx
            dn = hx * nx_ + hy * ny_ + hh * nz_
            k = -krd * om * eta
            Fx += k * (hx - dn * nx_)
            Fy += k * (hy - dn * ny_)
            Fz += k * (hh - dn * nz_)
        q = -geo[i, 6] * d * w2
        fx += Fx
        fy += Fy
        fz += Fz
        mx += ry * Fz - rz * Fy + q * nx_
        my += rz * Fx - rx * Fz + q * ny_
        mz += rx * Fy - ry * Fx + q * nz_
    # parasitic frame drag
    sp = math.sqrt(vax * vax + vay * vay + vaz * vaz)
    fx -= sc[CDX] * sp * vax
    fy -= sc[CDY] * sp * vay
    fz -= sc[CDZ] * sp * vaz
    S[orw, 0] = S[xr, 7]
    S[orw, 1] = S[xr, 8]
    S[orw, 2] = S[xr, 9]
    S[orw, 3] = wx
    S[orw, 4] = wy
    S[orw, 5] = wz
    S[orw, 6] = (c00 * fx + c01 * fy + c02 * fz) / m
    S[orw, 7] = (c10 * fx + c11 * fy + c12 * fz) / m
    S[orw, 8] = (c20 * fx + c21 * fy + c22 * fz) / m - sc[G]
    # Euler: J ω̇ = M − ω × J ω
    hx = J[0, 0] * wx + J[0, 1] * wy + J[0, 2] * wz
    hy = J[1, 0] * wx + J[1, 1] * wy + J[1, 2] * wz
    hz = J[2, 0] * wx + J[2, 1] * wy + J[2, 2] * wz
    tx = mx - (wy * hz - wz * hy)
    ty = my - (wz * hx - wx * hz)
    tz = mz - (wx * hy - wy * hx)
    S[orw, 9] = Jinv[0, 0] * tx + Jinv[0, 1] * ty + Jinv[0, 2] * tz
    S[orw, 10] = Jinv[1, 0] * tx + Jinv[1, 1] * ty + Jinv[1, 2] * tz
    S[orw, 11] = Jinv[2, 0] * tx + Jinv[2, 1] * ty + Jinv[2, 2] * tz
    if nm > 0:
        tau = sc[TAU]
        for i in range(n):
            S[orw, 12 + i] = (_clip(u[i], sc[WMIN], sc[WMAX]) - S[xr, 13 + i]) / tau


@njit(cache=True, error_model="numpy")
def rates(x, u, wind, geo, sc, J, Jinv, out):
    """out = f(x, u): the tangent rate of the state (see the module docstring)."""
    nx = x.shape[0]
    S = np.empty((2, nx))
    for k in range(nx):
        S[0, k] = x[k]
    _rates_row(S, 0, 1, u, wind[0], wind[1], wind[2], geo, sc, J, Jinv)
    for k in range(nx - 1):
        out[k] = S[1, k]


@njit(cache=True, error_model="numpy", inline="always")
def _oplus_row(S, xr, dr, h, orw):
    """S[orw] = S[xr] ⊕ h·S[dr] (rows of one workspace; orw may equal xr)."""
    S[orw, 0] = S[xr, 0] + h * S[dr, 0]
    S[orw, 1] = S[xr, 1] + h * S[dr, 1]
    S[orw, 2] = S[xr, 2] + h * S[dr, 2]
    a0, a1, a2 = h * S[dr, 3], h * S[dr, 4], h * S[dr, 5]
    a = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
    if a < 1e-8:
        c, s = 1.0 - a * a / 8.0, 0.5 - a * a / 48.0
    else:
        c, s = math.cos(0.5 * a), math.sin(0.5 * a) / a
    bw, bx, by, bz = c, s * a0, s * a1, s * a2
    w, x, y, z = S[xr, 3], S[xr, 4], S[xr, 5], S[xr, 6]
    ow = w * bw - x * bx - y * by - z * bz
    ox = w * bx + x * bw + y * bz - z * by
    oy = w * by - x * bz + y * bw + z * bx
    oz = w * bz + x * by - y * bx + z * bw
    n = 1.0 / math.sqrt(ow * ow + ox * ox + oy * oy + oz * oz)
    S[orw, 3], S[orw, 4], S[orw, 5], S[orw, 6] = ow * n, ox * n, oy * n, oz * n
    for k in range(7, S.shape[1]):
        S[orw, k] = S[xr, k] + h * S[dr, k - 1]


@njit(cache=True, error_model="numpy")
def oplus(x, dx, h, out):
    """out = x ⊕ h·dx: r + h ṙ, ξ ⊗ exp(h δθ), and the vector parts added."""
    nx = x.shape[0]
    S = np.zeros((3, nx))
    for k in range(nx):
        S[0, k] = x[k]
    for k in range(nx - 1):
        S[1, k] = dx[k]
    _oplus_row(S, 0, 1, h, 2)
    for k in range(nx):
        out[k] = S[2, k]


@njit(cache=True, error_model="numpy", inline="always")
def _dexpinv_row(th0, th1, th2, S, r):
    """S[r, 3:6] ← J_r⁻¹(θ) S[r, 3:6] ≈ ω + ½ θ×ω + 1/12 θ×(θ×ω) (enough for 4th order)."""
    w0, w1, w2 = S[r, 3], S[r, 4], S[r, 5]
    c0 = th1 * w2 - th2 * w1
    c1 = th2 * w0 - th0 * w2
    c2 = th0 * w1 - th1 * w0
    cc0 = th1 * c2 - th2 * c1
    cc1 = th2 * c0 - th0 * c2
    cc2 = th0 * c1 - th1 * c0
    S[r, 3] = w0 + 0.5 * c0 + cc0 / 12.0
    S[r, 4] = w1 + 0.5 * c1 + cc1 / 12.0
    S[r, 5] = w2 + 0.5 * c2 + cc2 / 12.0


NWS = 7  # rows of the RKMK4 workspace: x, k1 … k4, θ, the stage state


@njit(cache=True, error_model="numpy")
def rkmk4_rows(S, u, w0, w1, w2, h, geo, sc, J, Jinv):
    """One Runge-Kutta-Munthe-Kaas step of order 4 on R³ × SO(3) × R^(6+nm), in place on S[0].

    Stages are evaluated at x ⊕ θ_s and their rotational part mapped back through
    dexp⁻¹ (θ̇ = J_r⁻¹(θ) ω), so the attitude stays on the group and the step is 4th order.
    S is an (NWS, nx) workspace (rows: x, k1 … k4, θ, stage state); no array views are made.
    """
    nd = S.shape[1] - 1
    _rates_row(S, 0, 1, u, w0, w1, w2, geo, sc, J, Jinv)
    _oplus_row(S, 0, 1, 0.5 * h, 6)
    _rates_row(S, 6, 2, u, w0, w1, w2, geo, sc, J, Jinv)
    _dexpinv_row(0.5 * h * S[1, 3], 0.5 * h * S[1, 4], 0.5 * h * S[1, 5], S, 2)
    _oplus_row(S, 0, 2, 0.5 * h, 6)
    _rates_row(S, 6, 3, u, w0, w1, w2, geo, sc, J, Jinv)
    _dexpinv_row(0.5 * h * S[2, 3], 0.5 * h * S[2, 4], 0.5 * h * S[2, 5], S, 3)
    _oplus_row(S, 0, 3, h, 6)
    _rates_row(S, 6, 4, u, w0, w1, w2, geo, sc, J, Jinv)
    _dexpinv_row(h * S[3, 3], h * S[3, 4], h * S[3, 5], S, 4)
    for j in range(nd):
        S[5, j] = (S[1, j] + 2.0 * S[2, j] + 2.0 * S[3, j] + S[4, j]) / 6.0
    _oplus_row(S, 0, 5, h, 0)


@njit(cache=True, error_model="numpy")
def rkmk4(x, u, wind, h, geo, sc, J, Jinv, ws, out):
    """out = one RKMK4 step from x (see :func:`rkmk4_rows`); ws an (NWS, nx) workspace."""
    nx = x.shape[0]
    for k in range(nx):
        ws[0, k] = x[k]
    rkmk4_rows(ws, u, wind[0], wind[1], wind[2], h, geo, sc, J, Jinv)
    for k in range(nx):
        out[k] = ws[0, k]


@njit(cache=True, error_model="numpy")
def rates_batch(X, U, wind, geo, sc, J, Jinv, out):
    for i in range(X.shape[0]):
        rates(X[i], U[i], wind[i], geo, sc, J, Jinv, out[i])
