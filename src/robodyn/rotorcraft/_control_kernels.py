"""Compiled controller laws: state + reference → wrench U = (T, M_x, M_y, M_z) → rotor speeds.

One function per law, shared by the Python controller objects and the compiled rollouts.
Gains are packed in a flat array (layout in each function); ``ref`` is the 17-vector of
:func:`robodyn.rotorcraft.trajectories.ref_eval`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from robodyn.rotorcraft._kernels import quat_to_rotmat
from robodyn.rotorcraft.allocation import PRIORITIZED, _unsaturated, allocate_speeds

GEOMETRIC, CASCADE, THRUST_VECTOR = 0, 1, 2
NGAINS = 16


def workspace() -> np.ndarray:
    """The controllers' scratch arrays (R, R_d, R_dᵀR, three 3-vectors)."""
    return np.zeros((4, 3, 3))


@njit(cache=True, error_model="numpy", inline="always")
def _wrap(a):
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True, error_model="numpy", inline="always")
def _zyx(C):
    """(roll φ, pitch θ, yaw ψ) of C = C_z(ψ) C_y(θ) C_x(φ)."""
    s = -C[2, 0]
    s = 1.0 if s > 1.0 else (-1.0 if s < -1.0 else s)
    return math.atan2(C[2, 1], C[2, 2]), math.asin(s), math.atan2(C[1, 0], C[0, 0])


@njit(cache=True, error_model="numpy")
def _attitude_pd(phi_d, th_d, psi_d, psi_rate_d, C, w, g, U):
    """The course's attitude PD on roll-pitch-yaw; U[1:4] ← body torque.

    τ_χ = K_p (χ* − χ) + K_d (χ̇* − χ̇) with χ̇ = E_r⁻¹(χ) B_ω (E_r: ZYX, body frame), and the
    body torque M = E_r⁻ᵀ τ_χ (so that Mᵀ B_ω = τ_χᵀ χ̇). g[6:9] = K_p, g[9:12] = K_d.
    """
    phi, th, psi = _zyx(C)
    sp, cp = math.sin(phi), math.cos(phi)
    st, ct = math.sin(th), math.cos(th)
    ct = max(ct, 1e-6)
    # χ̇ = E_r⁻¹ ω
    dphi = w[0] + sp * st / ct * w[1] + cp * st / ct * w[2]
    dth = cp * w[1] - sp * w[2]
    dpsi = (sp * w[1] + cp * w[2]) / ct
    t_phi = g[6] * (phi_d - phi) - g[9] * dphi
    t_th = g[7] * (th_d - th) - g[10] * dth
    t_psi = g[8] * _wrap(psi_d - psi) + g[11] * (psi_rate_d - dpsi)
    # M = E_r⁻ᵀ τ:  E_rᵀ M = τ
    q = (t_psi + st * t_phi) / ct
    U[1] = t_phi
    U[2] = cp * t_th + sp * q
    U[3] = -sp * t_th + cp * q


@njit(cache=True, error_model="numpy")
def wrench_cascade(g, x, ref, m, grav, U, W):
    """The exercise-4 cascade: position P → body-velocity P → attitude PD (gravity feed-forward).

    v*_I = v_d + k_r ⊙ (r_d − r); with B_v = C_IBᵀ I_v and v*_B = C_IBᵀ v*_I:
    θ* = k_v,x (v*_x − v_x), φ* = −k_v,y (v*_y − v_y) (clipped to ±max tilt),
    T = m (g + k_v,z (v*_z − v_z)) / (cos φ cos θ); then :func:`_attitude_pd`.
    g[0:3] = k_r [1/s], g[3:6] = k_v, g[12] = max tilt [rad]. W: a (4, 3, 3) workspace.
    """
    C = W[0]
    quat_to_rotmat(x[3:7], C)
    vs = W[3, 0]
    for i in range(3):
        vs[i] = ref[3 + i] + g[i] * (ref[i] - x[i])
    bv = W[3, 1]
    bs = W[3, 2]
    for i in range(3):
        bv[i] = C[0, i] * x[7] + C[1, i] * x[8] + C[2, i] * x[9]
        bs[i] = C[0, i] * vs[0] + C[1, i] * vs[1] + C[2, i] * vs[2]
    tmax = g[12]
    th_d = min(max(g[3] * (bs[0] - bv[0]), -tmax), tmax)
    phi_d = min(max(-g[4] * (bs[1] - bv[1]), -tmax), tmax)
    phi, th, _ = _zyx(C)
    U[0] = max(m * (grav + g[5] * (bs[2] - bv[2])) / max(math.cos(phi) * math.cos(th), 0.2), 0.0)
    _attitude_pd(phi_d, th_d, ref[15], ref[16], C, x[10:13], g, U)


@njit(cache=True, error_model="numpy")
def _desired_frame(Fx, Fy, Fz, psi, Cd):
    """C_d = [b1 b2 b3]: b3 ∥ F, b1 in the plane of b3 and (cos ψ, sin ψ, 0)."""
    nf = math.sqrt(Fx * Fx + Fy * Fy + Fz * Fz)
    b3x, b3y, b3z = Fx / nf, Fy / nf, Fz / nf
    c1x, c1y = math.cos(psi), math.sin(psi)
    # b2 = b3 × c1 / |…|
    b2x, b2y, b2z = -b3z * c1y, b3z * c1x, b3x * c1y - b3y * c1x
    n2 = math.sqrt(b2x * b2x + b2y * b2y + b2z * b2z)
    b2x, b2y, b2z = b2x / n2, b2y / n2, b2z / n2
    Cd[0, 0] = b2y * b3z - b2z * b3y
    Cd[1, 0] = b2z * b3x - b2x * b3z
    Cd[2, 0] = b2x * b3y - b2y * b3x
    Cd[0, 1], Cd[1, 1], Cd[2, 1] = b2x, b2y, b2z
    Cd[0, 2], Cd[1, 2], Cd[2, 2] = b3x, b3y, b3z
    return nf


@njit(cache=True, error_model="numpy")
def _thrust_vector(g, x, ref, m, grav, F):
    """F* = m (a_d + k_p ⊙ (r_d − r) + k_d ⊙ (v_d − v) + g e_z), tilt-limited to g[12]."""
    for i in range(3):
        F[i] = m * (ref[6 + i] + g[i] * (ref[i] - x[i]) + g[3 + i] * (ref[3 + i] - x[7 + i]))
    F[2] += m * grav
    F[2] = max(F[2], 1e-3 * m * grav)
    tmax = g[12]
    h = math.sqrt(F[0] * F[0] + F[1] * F[1])
    hmax = F[2] * math.tan(tmax)
    if h > hmax:
        F[0] *= hmax / h
        F[1] *= hmax / h


@njit(cache=True, error_model="numpy")
def wrench_thrust_vector(g, x, ref, m, grav, U, W):
    """Position control through a desired thrust vector and attitude (course lecture).

    F* from :func:`_thrust_vector`; C* = [b1 b2 b3] with b3 = F*/|F*| and the reference yaw;
    (φ*, θ*, ψ*) = ZYX angles of C*; T = F*ᵀ C_IB e_z; torque from :func:`_attitude_pd`.
    g[0:3] = k_p [1/s²], g[3:6] = k_d [1/s], g[6:12] attitude K_p, K_d, g[12] max tilt.
    """
    C = W[0]
    quat_to_rotmat(x[3:7], C)
    F = W[3, 0]
    _thrust_vector(g, x, ref, m, grav, F)
    Cd = W[1]
    _desired_frame(F[0], F[1], F[2], ref[15], Cd)
    phi_d, th_d, psi_d = _zyx(Cd)
    U[0] = max(F[0] * C[0, 2] + F[1] * C[1, 2] + F[2] * C[2, 2], 0.0)
    _attitude_pd(phi_d, th_d, psi_d, ref[16], C, x[10:13], g, U)


@njit(cache=True, error_model="numpy")
def wrench_geometric(g, x, ref, m, grav, J, U, W):
    """Lee, Leok & McClamroch (2010), geometric tracking on SE(3), z up.

    F* = −k_x e_x − k_v e_v + m (a_d + g e_z);  T = F*ᵀ R e_z;  R_d = [b1d b2d b3d], b3d = F*/|F*|;
    e_R = ½ (R_dᵀR − RᵀR_d)^∨,  e_Ω = Ω − RᵀR_d Ω_d,
    M = −k_R e_R − k_Ω e_Ω + Ω × JΩ − J (Ω^ RᵀR_d Ω_d),
    with Ω_d from the jerk feed-forward (ḃ3d = (Ḟ − (b3dᵀḞ) b3d)/|F*|, Ḟ ≈ m j_d),
    Ω̇_d neglected. g[0:3] = k_x [N/m], g[3:6] = k_v [N s/m], g[6:9] = k_R [N m/rad],
    g[9:12] = k_Ω [N m s/rad].
    """
    R = W[0]
    quat_to_rotmat(x[3:7], R)
    F = W[3, 0]
    for i in range(3):
        F[i] = -g[i] * (x[i] - ref[i]) - g[3 + i] * (x[7 + i] - ref[3 + i]) + m * ref[6 + i]
    F[2] += m * grav
    F[2] = max(F[2], 1e-3 * m * grav)
    Rd = W[1]
    nf = _desired_frame(F[0], F[1], F[2], ref[15], Rd)
    U[0] = max(F[0] * R[0, 2] + F[1] * R[1, 2] + F[2] * R[2, 2], 0.0)
    # Ω_d from ḃ3d
    jx, jy, jz = m * ref[9], m * ref[10], m * ref[11]
    pj = jx * Rd[0, 2] + jy * Rd[1, 2] + jz * Rd[2, 2]
    dbx, dby, dbz = (jx - pj * Rd[0, 2]) / nf, (jy - pj * Rd[1, 2]) / nf, (jz - pj * Rd[2, 2]) / nf
    Od = W[3, 1]
    Od[0] = -(dbx * Rd[0, 1] + dby * Rd[1, 1] + dbz * Rd[2, 1])
    Od[1] = dbx * Rd[0, 0] + dby * Rd[1, 0] + dbz * Rd[2, 0]
    Od[2] = ref[16] * Rd[2, 2]
    # E = R_dᵀ R, e_R = ½ (E − Eᵀ)^∨
    E = W[2]
    for i in range(3):
        for j in range(3):
            E[i, j] = Rd[0, i] * R[0, j] + Rd[1, i] * R[1, j] + Rd[2, i] * R[2, j]
    eR0 = 0.5 * (E[2, 1] - E[1, 2])
    eR1 = 0.5 * (E[0, 2] - E[2, 0])
    eR2 = 0.5 * (E[1, 0] - E[0, 1])
    # RᵀR_d Ω_d = Eᵀ Ω_d
    wd = W[3, 2]
    for i in range(3):
        wd[i] = E[0, i] * Od[0] + E[1, i] * Od[1] + E[2, i] * Od[2]
    w0, w1, w2 = x[10], x[11], x[12]
    h0 = J[0, 0] * w0 + J[0, 1] * w1 + J[0, 2] * w2
    h1 = J[1, 0] * w0 + J[1, 1] * w1 + J[1, 2] * w2
    h2 = J[2, 0] * w0 + J[2, 1] * w1 + J[2, 2] * w2
    c0 = w1 * wd[2] - w2 * wd[1]
    c1 = w2 * wd[0] - w0 * wd[2]
    c2 = w0 * wd[1] - w1 * wd[0]
    U[1] = (-g[6] * eR0 - g[9] * (w0 - wd[0]) + (w1 * h2 - w2 * h1)
            - (J[0, 0] * c0 + J[0, 1] * c1 + J[0, 2] * c2))
    U[2] = (-g[7] * eR1 - g[10] * (w1 - wd[1]) + (w2 * h0 - w0 * h2)
            - (J[1, 0] * c0 + J[1, 1] * c1 + J[1, 2] * c2))
    U[3] = (-g[8] * eR2 - g[11] * (w2 - wd[2]) + (w0 * h1 - w1 * h0)
            - (J[2, 0] * c0 + J[2, 1] * c1 + J[2, 2] * c2))


@njit(cache=True, error_model="numpy")
def control_wrench(kind, g, x, ref, m, grav, J, U, W):
    """U ← the wrench of controller ``kind``; W a (4, 3, 3) workspace (see :func:`workspace`)."""
    if kind == GEOMETRIC:
        wrench_geometric(g, x, ref, m, grav, J, U, W)
    elif kind == CASCADE:
        wrench_cascade(g, x, ref, m, grav, U, W)
    else:
        wrench_thrust_vector(g, x, ref, m, grav, U, W)


@njit(cache=True, error_model="numpy")
def control_speeds(kind, g, x, ref, m, grav, J, A, P, lo, hi, amode, U, out, tmp, W):
    """out ← rotor-speed command; U ← the commanded wrench."""
    control_wrench(kind, g, x, ref, m, grav, J, U, W)
    if amode == PRIORITIZED and _unsaturated(A, P, U, lo, hi, out):  # the common case, inline
        for i in range(out.shape[0]):
            out[i] = math.sqrt(out[i])
        return
    allocate_speeds(A, P, U, lo, hi, amode, out, tmp)
