"""The compiled loop's hard-contact kernel: KKT forward dynamics, impact map and release, RK4.

:mod:`robodyn.sim._compiled` hands it a :class:`~robodyn.sim.robot.RobotSystem`
with :class:`~robodyn.sim.contacts.HardContacts` (and no soft contacts) under a
JointPD or a constant input. Per RK4 stage it solves what
:func:`robodyn.dynamics.constrained.constrained_forward_dynamics` solves, the
same way: u̇₀ = ABA(τ), and with the active contacts' world-aligned J_c (rows
``axes``, identically zero rows dropped), J̇_c u and the drift φ = r_C − r_C*,

    γ = −J̇_c u − k_d J_c u − k_p φ,   Λ⁻¹ = J_c M⁻¹ J_cᵀ,
    F_c = Λ (γ − J_c u̇₀),   u̇ = u̇₀ + M⁻¹ J_cᵀ F_c

(Cholesky of Λ⁻¹, least squares when it is singular, as ``_solve_psd``). After
each step it applies :meth:`RobotSystem.discrete_update`: a point with φ ≤ 0
and φ̇ < 0 becomes active, anchored on the surface below it, and
u⁺ = u⁻ − M⁻¹J_cᵀ (J_c M⁻¹J_cᵀ)⁻¹ J_c u⁻; then active contacts with a normal
force below −``force_tol`` are released, the most negative first. The events
come back with their times. The next step's first RK4 stage is at the state
the release check solved at: it reuses that solve's J_c, γ, M⁻¹ and factor of
Λ⁻¹ and only updates u̇₀ by M⁻¹ (τ − τ') for the new input. Results equal the
Python loop's to rounding.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

import robodyn.sim._compiled  # noqa: F401  (first: it drops this module's stale numba cache)
from robodyn.dynamics._aba import aba1 as _aba1
from robodyn.dynamics._crba import minv1 as _minv1
from robodyn.kinematics._core import (
    BAD_Q,
    REF_WORLD_ALIGNED,
    _bad_at,
    _frame_bias1,
)
from robodyn.sim._compiled_contacts import _pd, _point, _torques
from robodyn.sim.robot import _plus_kernel

__all__: list[str] = []

KKT_FAILED = 100  # status: the KKT / impact solve met a non-finite matrix
EV_FULL = -2  # status: the event buffer is full (the caller reruns with a larger one)
# HC (hard-contact constants): n (3), offset, radius, k_p, k_d, force_tol, release
H_OFF, H_RAD, H_KP, H_KD, H_FTOL, H_REL = 3, 4, 5, 6, 7, 8


def hard_tables(system):
    """(PL plans (nh, L), FS specs (nh, S), ints, floats, HC (9,), rows (na,) int64)."""
    from robodyn.kinematics._base import cache

    h = system.hard
    c = cache(system.model)
    plans = [c.plan(fr) for fr in h.frames]
    specs = [c.spec(fr) for fr in h.frames]
    PL = np.zeros((len(plans), max(p.shape[0] for p in plans)))
    for i, p in enumerate(plans):
        PL[i, :p.shape[0]] = p
    FS = np.zeros((len(specs), max(s.shape[0] for s in specs)))
    for i, s in enumerate(specs):
        FS[i, :s.shape[0]] = s
    n = h.plane.n
    kp, kd = (float(g) for g in h.baumgarte)
    HC = np.array([n[0], n[1], n[2], h.plane.offset, h.radius, kp, kd, h.force_tol,
                   1.0 if h.release else 0.0])
    rows = np.array(["xyz".index(ch) for ch in h.axes.lower()], dtype=np.int64)
    return PL, FS, c.ints, c.floats, HC, rows


@njit(cache=True)
def _tri_solve(C, m, rhs, out):
    """out = (C Cᵀ)⁻¹ rhs for the lower Cholesky factor C[:m, :m]."""
    for i in range(m):
        s = rhs[i]
        for k in range(i):
            s -= C[i, k] * out[k]
        out[i] = s / C[i, i]
    for i in range(m - 1, -1, -1):
        s = out[i]
        for k in range(i + 1, m):
            s -= C[k, i] * out[k]
        out[i] = s / C[i, i]


@njit(cache=True)
def _solve_psd(L, rhs, out, C):
    """out = L⁻¹ rhs for a symmetric PSD L: Cholesky (factor into C) when well conditioned
    (the diagonal of the factor above 1e-9 of its largest), else least squares (rcond
    1e-10). Returns 1 (Cholesky), 2 (least squares) or 0 when L or rhs is not finite."""
    m = L.shape[0]
    for i in range(m):
        if not np.isfinite(rhs[i]):
            return 0
        for j in range(m):
            if not np.isfinite(L[i, j]):
                return 0
    ok = True
    for j in range(m):
        s = L[j, j]
        for k in range(j):
            s -= C[j, k] * C[j, k]
        if not s > 0.0:
            ok = False
            break
        C[j, j] = np.sqrt(s)
        for i in range(j + 1, m):
            s = L[i, j]
            for k in range(j):
                s -= C[i, k] * C[j, k]
            C[i, j] = s / C[j, j]
    if ok:
        dmin, dmax = C[0, 0], C[0, 0]
        for j in range(m):
            dmin = min(dmin, C[j, j])
            dmax = max(dmax, C[j, j])
        ok = dmin > 1e-9 * dmax
    if ok:
        _tri_solve(C, m, rhs, out)
        return 1
    sol = np.linalg.lstsq(L, rhs.copy(), rcond=1e-10)[0]
    for i in range(m):
        out[i] = sol[i]
    return 2


@njit(cache=True)
def _stack(P, x, nq, nv, PL, FS, ints, floats, rows, act, want_bias, Jc, bias, R, Jb, T,
           E, W, b6):
    """Rows of J_c (m = n_active · na, nv) into Jc, J̇_c u into bias, positions into R."""
    na = rows.shape[0]
    st = 0
    m = 0
    for c in range(PL.shape[0]):
        if not act[c]:
            continue
        s, r0, r1, r2 = _point(PL[c], x, nv, Jb)
        st |= s
        R[m // na, 0], R[m // na, 1], R[m // na, 2] = r0, r1, r2
        if want_bias:
            st |= _frame_bias1(ints, floats, FS[c], x[:nq], x[nq:], REF_WORLD_ALIGNED, b6,
                               T, E, W)
        for a in range(na):
            for j in range(nv):
                Jc[m, j] = Jb[rows[a] * nv + j]
            if want_bias:
                bias[m] = b6[rows[a]]
            m += 1
    return st, m


@njit(cache=True)
def _keep(Jc, m, nv, keep):
    """The rows of Jc[:m] that are not identically zero (as ``_nonzero_rows``); their count."""
    big = 0.0
    for i in range(m):
        for j in range(nv):
            big = max(big, abs(Jc[i, j]))
    tol = 1e-12 * max(1.0, big)
    k = 0
    for i in range(m):
        rm = 0.0
        for j in range(nv):
            rm = max(rm, abs(Jc[i, j]))
        keep[i] = rm > tol
        if keep[i]:
            k += 1
    return k


@njit(cache=True)
def _project(Jc, m, nv, keep, mk, MI, rhs, sol, JMi, C):
    """JMi = J_k M⁻¹ (mk, nv); sol = (J_k M⁻¹ J_kᵀ)⁻¹ rhs (mk); the code of _solve_psd."""
    i2 = 0
    for i in range(m):
        if not keep[i]:
            continue
        for j in range(nv):
            s = 0.0
            for k in range(nv):
                s += Jc[i, k] * MI[k, j]
            JMi[i2, j] = s
        i2 += 1
    L = np.empty((mk, mk))
    i2 = 0
    for i in range(m):
        if not keep[i]:
            continue
        for a in range(mk):
            s = 0.0
            for k in range(nv):
                s += JMi[a, k] * Jc[i, k]
            L[a, i2] = s
        i2 += 1
    return _solve_psd(L, rhs[:mk], sol, C)


@njit(cache=True)
def _forces(active, keep, m, na, sol, F):
    """F[c, a] = the solution of row (c, a) (zero for dropped rows)."""
    i2 = 0
    for i in range(m):
        c = -1
        cnt = 0
        for cc in range(active.shape[0]):  # the contact of row i
            if active[cc]:
                if cnt == i // na:
                    c = cc
                    break
                cnt += 1
        if keep[i]:
            F[c, i % na] = sol[i2]
            i2 += 1


@njit(cache=True)
def _correct(Jc, bias, m, nv, keep, mk, JMi, C, rhs, sol, qdd):
    """The KKT solve on a factored Λ⁻¹: F_k = Λ (γ − J_k u̇₀), u̇ = u̇₀ + M⁻¹ J_kᵀ F_k."""
    i2 = 0
    for i in range(m):
        if not keep[i]:
            continue
        s2 = bias[i]
        for j in range(nv):
            s2 -= Jc[i, j] * qdd[j]
        rhs[i2] = s2
        i2 += 1
    _tri_solve(C, mk, rhs, sol)
    for j in range(nv):
        s2 = 0.0
        for a in range(mk):
            s2 += JMi[a, j] * sol[a]
        qdd[j] += s2


@njit(cache=True)
def _kkt(P, x, nq, nv, tau, mode, PL, FS, ints, floats, HC, rows, active, anchors, qdd, F,
         S):
    """q̈ (into qdd) and the forces F (nh, na) of the active contacts (the KKT system).

    The kinematics, M⁻¹ and the factor of Λ⁻¹ are kept (Z: valid, armed, m, mk): an armed
    call at the same state and modes (the first RK4 stage after the discrete update, which
    solved there) only redoes u̇₀ = u̇₀' + M⁻¹ (τ − τ') and the solve."""
    Jc, bias, R, Jb, T, E, W, b6, keep, MI, rhs, sol, JMi, C, a0s, taus, Z = S
    na = rows.shape[0]
    for c in range(F.shape[0]):
        for a in range(na):
            F[c, a] = 0.0
    any_act = False
    for c in range(active.shape[0]):
        any_act |= active[c]
    armed = Z[1] == 1
    Z[1] = 0
    if any_act and armed and Z[0] == 1:
        m, mk = Z[2], Z[3]
        for j in range(nv):
            s2 = a0s[j]
            for k in range(nv):
                dtk = tau[k] - taus[k]
                if dtk != 0.0:
                    s2 += MI[j, k] * dtk
            qdd[j] = s2
        _correct(Jc, bias, m, nv, keep, mk, JMi, C, rhs, sol, qdd)
        _forces(active, keep, m, na, sol, F)
        return 0
    Z[0] = 0
    st = _aba1(P, x[:nq], x[nq:], tau, qdd, mode)
    if st != 0:
        return st
    if not any_act:
        return 0
    s, m = _stack(P, x, nq, nv, PL, FS, ints, floats, rows, active, True, Jc, bias, R, Jb,
                  T, E, W, b6)
    if s != 0:
        return s
    kp, kd = HC[H_KP], HC[H_KD]
    ia = 0
    for c in range(active.shape[0]):  # γ = −J̇u − k_d J u − k_p (r − r*)
        if not active[c]:
            continue
        for a in range(na):
            i = ia * na + a
            g = -bias[i]
            if kd != 0.0:
                jv = 0.0
                for j in range(nv):
                    jv += Jc[i, j] * x[nq + j]
                g -= kd * jv
            if kp != 0.0:
                g -= kp * (R[ia, rows[a]] - anchors[c, rows[a]])
            bias[i] = g
        ia += 1
    mk = _keep(Jc, m, nv, keep)
    if mk == 0:
        return 0
    st = _minv1(P, x[:nq], MI)
    if st != 0:
        return st
    for j in range(nv):
        a0s[j] = qdd[j]
        taus[j] = tau[j]
    i2 = 0
    for i in range(m):
        if not keep[i]:
            continue
        s2 = bias[i]
        for j in range(nv):
            s2 -= Jc[i, j] * qdd[j]
        rhs[i2] = s2
        i2 += 1
    code = _project(Jc, m, nv, keep, mk, MI, rhs, sol, JMi, C)
    if code == 0:
        return KKT_FAILED
    for j in range(nv):
        s2 = 0.0
        for a in range(mk):
            s2 += JMi[a, j] * sol[a]
        qdd[j] += s2
    _forces(active, keep, m, na, sol, F)
    if code == 1:
        Z[0], Z[2], Z[3] = 1, m, mk
    return 0


@njit(cache=True)
def _deriv(P, x, nq, nv, act, u, lim, coul, veps, mode, PL, FS, ints, floats, HC, rows,
           active, anchors, tau, qdd, F, S, out):
    _torques(x, nq, nv, act, u, lim, coul, veps, tau)
    if _bad_at(x, 0, nq):
        return BAD_Q
    st = _kkt(P, x, nq, nv, tau, mode, PL, FS, ints, floats, HC, rows, active, anchors, qdd,
              F, S)
    for i in range(nv):
        out[i] = x[nq + i]
        out[nv + i] = qdd[i]
    return st


@njit(cache=True)
def _jump(P, x, t, nq, nv, act, u, lim, coul, veps, mode, PL, FS, ints, floats, HC, rows,
          active, anchors, tau, qdd, F, S, gap, EVT, EVI, ne):
    """RobotSystem.discrete_update on x (in place): touchdown + impact map, release. Returns
    (status, number of events); F holds the contact forces, gap the gaps φ (signals)."""
    Jc, bias, R, Jb, T, E, W, b6, keep, MI, rhs, sol, JMi, C, _, _, Z = S
    Z[0] = Z[1] = 0
    nh, na = PL.shape[0], rows.shape[0]
    n0, n1, n2 = HC[0], HC[1], HC[2]
    new = np.zeros(nh, dtype=np.bool_)
    anynew = False
    for c in range(nh):
        s, r0, r1, r2 = _point(PL[c], x, nv, Jb)
        if s != 0:
            return s, ne
        d0 = d1 = d2 = 0.0
        for j in range(nv):
            vj = x[nq + j]
            d0 += Jb[j] * vj
            d1 += Jb[j + nv] * vj
            d2 += Jb[j + 2 * nv] * vj
        phi = (r0 * n0 + r1 * n1 + r2 * n2) - HC[H_OFF] - HC[H_RAD]
        phid = d0 * n0 + d1 * n1 + d2 * n2
        gap[c] = phi
        if (not active[c]) and phi <= 0.0 and phid < 0.0:
            new[c] = True
            anynew = True
            anchors[c, 0] = r0 - phi * n0
            anchors[c, 1] = r1 - phi * n1
            anchors[c, 2] = r2 - phi * n2
            if ne >= EVT.shape[0]:
                return EV_FULL, ne
            EVT[ne], EVI[ne, 0], EVI[ne, 1] = t, 0, c
            ne += 1
    if anynew:
        for c in range(nh):
            active[c] |= new[c]
        s, m = _stack(P, x, nq, nv, PL, FS, ints, floats, rows, active, False, Jc, bias, R,
                      Jb, T, E, W, b6)
        if s != 0:
            return s, ne
        mk = _keep(Jc, m, nv, keep)
        if mk > 0:
            s = _minv1(P, x[:nq], MI)
            if s != 0:
                return s, ne
            i2 = 0
            for i in range(m):
                if not keep[i]:
                    continue
                s2 = 0.0
                for j in range(nv):
                    s2 += Jc[i, j] * x[nq + j]
                rhs[i2] = s2
                i2 += 1
            if _project(Jc, m, nv, keep, mk, MI, rhs, sol, JMi, C) == 0:
                return KKT_FAILED, ne
            for j in range(nv):
                s2 = 0.0
                for a in range(mk):
                    s2 += JMi[a, j] * sol[a]
                x[nq + j] -= s2
    for c in range(nh):
        for a in range(na):
            F[c, a] = 0.0
    rel = HC[H_REL] != 0.0
    while True:
        any_act = False
        for c in range(nh):
            any_act |= active[c]
        if not any_act:
            for c in range(nh):
                for a in range(na):
                    F[c, a] = 0.0
            break
        _torques(x, nq, nv, act, u, lim, coul, veps, tau)
        s = _kkt(P, x, nq, nv, tau, mode, PL, FS, ints, floats, HC, rows, active, anchors,
                 qdd, F, S)
        if s != 0:
            return s, ne
        kmin, fmin = -1, 0.0
        for c in range(nh):
            if not active[c]:
                continue
            fn = 0.0
            for a in range(na):
                fn += F[c, a] * HC[rows[a]]
            if kmin < 0 or fn < fmin:
                kmin, fmin = c, fn
        if not rel or fmin >= -HC[H_FTOL]:
            break
        active[kmin] = False
        if ne >= EVT.shape[0]:
            return EV_FULL, ne
        EVT[ne], EVI[ne, 0], EVI[ne, 1] = t, 1, kmin
        ne += 1
    return 0, ne


@njit(cache=True)
def _rollout(P, x0, nq, nv, act, qidx, kp, kd, qd, vd, uff, gcomp, lim, coul, veps, mode,
             PL, FS, ints, floats, HC, rows, active, anchors, sq, sv, fq, fv, t0, n, dt,
             every, log_every, bound2, XL, UL, EL, AL, FL, GL, EVT, EVI, NE):
    """One rollout; returns (status, step): 0 fine, −1 diverged, > 0 a kernel status, −2 the
    event buffer is full. active/anchors: the modes (updated in place); NE[0]: events."""
    nx, nd, nu = nq + nv, 2 * nv, act.shape[0]
    nh, na, nb = PL.shape[0], rows.shape[0], ints.shape[0]
    m = nh * na
    S = (np.empty((m, nv)), np.empty(m), np.empty((nh, 3)), np.empty(6 * nv),
         np.empty((nb + 1, 4, 4)), np.empty((4, 4)), np.empty((nb, 12)), np.empty(6),
         np.empty(m, dtype=np.bool_), np.empty((nv, nv)), np.empty(m), np.empty(m),
         np.empty((m, nv)), np.empty((m, m)), np.empty(nv), np.empty(nv),
         np.zeros(4, dtype=np.int64))
    Z = S[-1]
    man = fq.shape[0] > 0
    X = np.empty((1, nx))
    X[0, :] = x0
    Y = np.empty((1, nx))
    Y2 = np.empty((1, nx))
    Dl = np.empty((1, nd))
    x, y, y2, d = X[0], Y[0], Y2[0], Dl[0]
    k1, k2, k3, k4 = np.empty(nd), np.empty(nd), np.empty(nd), np.empty(nd)
    tau, qdd, g = np.empty(nv), np.empty(nv), np.empty(nv)
    F, F2, gap = np.zeros((nh, na)), np.zeros((nh, na)), np.zeros(nh)
    u, e = uff.copy(), np.zeros(nu)
    ne = 0
    j = 0
    for k in range(n):
        t = t0 + k * dt
        h = (t + dt) - t
        h2, h12, h6 = 0.5 * h, h / 12.0, h / 6.0
        if k % every == 0 and nu:
            _pd(P, x, nq, act, qidx, kp, kd, qd, vd, uff, gcomp, g, e, u)
        if k == 0:  # the Python loop makes x0 consistent (modes, impact) first
            st, ne = _jump(P, x, t, nq, nv, act, u, lim, coul, veps, mode, PL, FS,
                           ints, floats, HC, rows, active, anchors, tau, qdd, F, S, gap, EVT,
                           EVI, ne)
            if st != 0:
                NE[0] = ne
                return st, k
            Z[1] = 1  # the next KKT call (stage 1) is at the state the update solved at
        if k % log_every == 0:
            XL[j, :] = x
            UL[j, :] = u
            EL[j, :] = e
            for c in range(nh):
                AL[j, c] = 1.0 if active[c] else 0.0
                GL[j, c] = gap[c]
                for a in range(na):
                    FL[j, c, a] = F[c, a]
            j += 1
        st = _deriv(P, x, nq, nv, act, u, lim, coul, veps, mode, PL, FS, ints, floats, HC,
                    rows, active, anchors, tau, qdd, F2, S, k1)
        if man:
            for i in range(nd):
                d[i] = h2 * k1[i]
            _plus_kernel(X, Dl, nq, sq, sv, fq, fv, Y2)
            st |= _deriv(P, y2, nq, nv, act, u, lim, coul, veps, mode, PL, FS, ints, floats,
                         HC, rows, active, anchors, tau, qdd, F2, S, k2)
            for i in range(nd):
                d[i] = h2 * k2[i]
            _plus_kernel(X, Dl, nq, sq, sv, fq, fv, Y)
            st |= _deriv(P, y, nq, nv, act, u, lim, coul, veps, mode, PL, FS, ints, floats,
                         HC, rows, active, anchors, tau, qdd, F2, S, k3)
            for i in range(nd):
                d[i] = h * (k3[i] - 0.5 * k1[i])
            _plus_kernel(Y2, Dl, nq, sq, sv, fq, fv, Y)
            st |= _deriv(P, y, nq, nv, act, u, lim, coul, veps, mode, PL, FS, ints, floats,
                         HC, rows, active, anchors, tau, qdd, F2, S, k4)
            if st != 0:
                NE[0] = ne
                return st, k
            for i in range(nd):
                d[i] = (3.0 * k1[i] + 2.0 * (k2[i] + k3[i]) - k4[i]) * h12
            _plus_kernel(X, Dl, nq, sq, sv, fq, fv, Y)
            for i in range(nd):
                d[i] = (2.0 * (k2[i] + k3[i]) + 3.0 * k4[i] - k1[i]) * h12
            _plus_kernel(Y, Dl, nq, sq, sv, fq, fv, X)
        else:
            for i in range(nd):
                y[i] = x[i] + h2 * k1[i]
            st |= _deriv(P, y, nq, nv, act, u, lim, coul, veps, mode, PL, FS, ints, floats,
                         HC, rows, active, anchors, tau, qdd, F2, S, k2)
            for i in range(nd):
                y[i] = x[i] + h2 * k2[i]
            st |= _deriv(P, y, nq, nv, act, u, lim, coul, veps, mode, PL, FS, ints, floats,
                         HC, rows, active, anchors, tau, qdd, F2, S, k3)
            for i in range(nd):
                y[i] = x[i] + h * k3[i]
            st |= _deriv(P, y, nq, nv, act, u, lim, coul, veps, mode, PL, FS, ints, floats,
                         HC, rows, active, anchors, tau, qdd, F2, S, k4)
            if st != 0:
                NE[0] = ne
                return st, k
            for i in range(nd):
                x[i] = x[i] + h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])
        st, ne = _jump(P, x, t + dt, nq, nv, act, u, lim, coul, veps, mode, PL, FS, ints,
                       floats, HC, rows, active, anchors, tau, qdd, F, S, gap, EVT, EVI, ne)
        if st != 0:
            NE[0] = ne
            return st, k
        Z[1] = 1
        s = 0.0
        for i in range(nx):
            s += x[i] * x[i]
        if not s <= bound2:
            XL[j, :] = x
            NE[0] = ne
            return -1, k + 1
    XL[j, :] = x
    UL[j, :] = u
    EL[j, :] = e
    for c in range(nh):
        AL[j, c] = 1.0 if active[c] else 0.0
        GL[j, c] = gap[c]
        for a in range(na):
            FL[j, c, a] = F[c, a]
    NE[0] = ne
    return 0, n


@njit(cache=True, parallel=True)
def _rollouts(P, X0, nq, nv, act, qidx, kp, kd, QD, vd, UF, gcomp, lim, coul, veps, mode,
              PL, FS, ints, floats, HC, rows, ACT, ANC, sq, sv, fq, fv, t0, n, dt, every,
              log_every, bound2, XL, UL, EL, AL, FL, GL, EVT, EVI, NE, ST):
    for b in prange(X0.shape[0]):
        Pb = P.copy()  # the plan carries the kernels' scratch: one per thread
        st, k = _rollout(Pb, X0[b], nq, nv, act, qidx, kp, kd, QD[b], vd, UF[b], gcomp, lim,
                         coul, veps, mode, PL, FS, ints, floats, HC, rows, ACT[b], ANC[b], sq,
                         sv, fq, fv, t0, n, dt, every, log_every, bound2, XL[b], UL[b], EL[b],
                         AL[b], FL[b], GL[b], EVT[b], EVI[b], NE[b])
        ST[b, 0], ST[b, 1] = st, k


def run_hard(system, X0, P, args, QD, vd, UF, tail, loop, batched, t0, n, dt, controller,
             every, log_every, n_log):
    """The hard-contact part of :func:`robodyn.sim._compiled.run` (same return value).

    The modes start as the Python loop's ``_init_modes`` leaves them; a single run leaves
    ``events``, ``active`` and ``anchors`` in ``system.hard`` as the Python loop does (a
    batch returns them per rollout in the info: ``contact_events`` etc.)."""
    import math
    import time

    from robodyn.sim._compiled import PARALLEL_MIN, _error

    h = system.hard
    nq, nv = system.nq, system.nv
    B, nh, nu = X0.shape[0], len(h.frames), system.nu
    PL, FS, ints, floats, HC, rows = hard_tables(system)
    na = rows.shape[0]
    ACT = np.zeros((B, nh), dtype=np.bool_)
    ANC = np.zeros((B, nh, 3))
    for b in range(B):  # the initial modes, by the Python route
        h.reset()
        system._init_modes(X0[b])
        ACT[b], ANC[b] = h.active, h.anchors
    cap = 64 + 8 * nh
    XL = np.full((B, n_log, nq + nv), np.nan)
    UL, EL = np.zeros((B, n_log, nu)), np.zeros((B, n_log, nu))
    AL, GL = np.zeros((B, n_log, nh)), np.zeros((B, n_log, nh))
    FL = np.zeros((B, n_log, nh, na))
    ST, NE = np.zeros((B, 2), dtype=np.int64), np.zeros((B, 1), dtype=np.int64)
    gcomp, lim, coul, veps, mode = tail
    mid = (PL, FS, ints, floats, HC, rows)
    man = (system._sq, system._sv, system._fq, system._fv, float(t0))
    while True:
        EVT, EVI = np.zeros((B, cap)), np.zeros((B, cap, 2), dtype=np.int64)
        A, AN = ACT.copy(), ANC.copy()
        wall0 = time.perf_counter()
        if B < PARALLEL_MIN:
            Pb = P.copy()
            for b in range(B):
                ST[b] = _rollout(Pb, X0[b], *args, QD[b], vd, UF[b], gcomp, lim, coul, veps,
                                 mode, *mid, A[b], AN[b], *man, *loop, XL[b], UL[b], EL[b],
                                 AL[b], FL[b], GL[b], EVT[b], EVI[b], NE[b])
        else:
            _rollouts(P, X0, *args, QD, vd, UF, gcomp, lim, coul, veps, mode, *mid, A, AN,
                      *man, *loop, XL, UL, EL, AL, FL, GL, EVT, EVI, NE, ST)
        wall = time.perf_counter() - wall0
        if not (ST[:, 0] == EV_FULL).any():
            break
        cap *= 8
    T = t0 + dt * np.minimum(np.arange(n_log) * log_every, n)
    kinds = ("touchdown", "release")
    events = [[(float(EVT[b, i]), kinds[EVI[b, i, 0]], str(h.frames[EVI[b, i, 1]]))
               for i in range(NE[b, 0])] for b in range(B)]
    last = B - 1
    h.reset()
    h.initialized = True
    h.active, h.anchors, h.events = A[last].copy(), AN[last].copy(), list(events[last])
    bad = np.flatnonzero(ST[:, 0] != 0)
    if bad.size:
        b = int(bad[0])
        raise _error(int(ST[b, 0]), int(ST[b, 1]), b, XL[b], UL[b], T, t0, dt, log_every,
                     n_log)
    pick = (lambda a: a.transpose(1, 0, *range(2, a.ndim))) if batched else (lambda a: a[0])
    sig = {} if controller is None else {"q_error": pick(EL)}
    sig.update(contact_active=pick(AL), contact_force=pick(FL), contact_gap=pick(GL))
    info = {"engine": "compiled", "wall_time": wall,
            "controller_calls": 0 if controller is None else math.ceil(n / every),
            "controller": None if controller is None else "JointPD"}
    if batched:
        info.update(contact_events=events, contact_active_final=A.copy(),
                    contact_anchors=AN.copy())
    return T, pick(XL), pick(UL), sig, info
