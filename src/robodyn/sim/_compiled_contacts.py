"""The compiled loop's general kernel: floating or fixed base, soft contacts, joint PD, RK4.

:mod:`robodyn.sim._compiled` hands it the runs its fixed-base kernel cannot take:
a floating base (the state on the manifold, x ⊕ δ through
:func:`robodyn.sim.robot._plus_kernel`, RK4 in the commutator-free Lie-group form
of :class:`~robodyn.sim.integrators.RK4`) and/or
:class:`~robodyn.sim.contacts.SoftContact` sets. Per RK4 stage and contact point
it walks the point's frame plan (the kinematics core's ``_chain_plan``, as
``jac_plan`` does) for its world position r and world-aligned J_P, then applies
SoftContact's law

    φ = n·r − d − ρ,   f_n = max(0, −K φ − D φ̇) (φ < 0),
    f_t = −μ f_n v_t / √(‖v_t‖² + ε²),   τ_c = Σ J_Pᵀ (f_n n + f_t),

and calls ``aba1(P, q, v, τ + τ_c, q̈, mode)``. Results equal the Python loop's
to rounding.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

import robodyn.sim._compiled  # noqa: F401  (first: it drops this module's stale numba cache)
from robodyn.dynamics._aba import aba1 as _aba1
from robodyn.dynamics._rnea import gravity1 as _gravity1
from robodyn.kinematics._core import (
    BAD_Q,
    K_FIXED,
    K_FREE,
    K_PRI,
    PLAN_H,
    PLAN_R,
    _bad_at,
    _chain_plan,
)
from robodyn.sim.robot import _plus_kernel

__all__: list[str] = []

# columns of the contact-point table CP
C_N0, C_N1, C_N2, C_OFF, C_RAD, C_K, C_D, C_MU, C_EPS2 = range(9)


def contact_tables(system) -> tuple[np.ndarray, np.ndarray]:
    """(PL (nc, L) frame plans padded with zeros, CP (nc, 9) plane and law per point)."""
    from robodyn.kinematics._base import cache

    c = cache(system.model)
    plans, rows = [], []
    for sc in system.contacts:
        n = sc.plane.n
        for fr in sc.frames:
            plans.append(c.plan(fr))
            rows.append([n[0], n[1], n[2], sc.plane.offset, sc.radius, sc.stiffness,
                         sc.damping, sc.friction, sc.eps ** 2])
    L = max((p.shape[0] for p in plans), default=PLAN_H)
    PL = np.zeros((len(plans), L))
    for i, p in enumerate(plans):
        PL[i, :p.shape[0]] = p
    return PL, np.array(rows, dtype=float).reshape(-1, 9)


@njit(cache=True)
def _torques(x, nq, nv, act, u, lim, coul, veps, tau):
    """τ = Sᵀ clip(u, ±lim) − τ_c tanh(v / v_ε) (the loops' joint torques)."""
    for i in range(nv):
        tau[i] = 0.0
    for i in range(act.shape[0]):
        ui = u[i]
        if ui > lim[i]:
            ui = lim[i]
        elif ui < -lim[i]:
            ui = -lim[i]
        tau[act[i]] = ui
    for i in range(nv):
        if coul[i] != 0.0:
            tau[i] -= coul[i] * np.tanh(x[nq + i] / veps)


@njit(cache=True)
def _pd(P, x, nq, act, qidx, kp, kd, qd, vd, uff, gcomp, g, e, u):
    """u = K_p e + K_d (v_d − v) + u_ff (+ g(q)), e = q_d − q: JointPD at a controller tick."""
    if gcomp:
        _gravity1(P, x[:nq], g)
    for i in range(act.shape[0]):
        e[i] = qd[i] - x[qidx[i]]
        u[i] = kp[i] * e[i] + kd[i] * (vd[i] - x[nq + act[i]]) + uff[i]
        if gcomp:
            u[i] += g[act[i]]


@njit(cache=True)
def _jp_columns(p, J, e0, e1, e2, nv):
    """Linear rows of the rotational columns after ``_chain_plan``: n_k × (r_IE − r_Ik)
    (as ``_jac_plan`` does), for the frame plan p at world position e."""
    for i in range(int(p[0])):
        o = PLAN_H + PLAN_R * i
        kind = p[o]
        if kind == K_FIXED or kind == K_PRI:
            continue
        cc = int(p[o + 3])
        nc = 1
        if kind == K_FREE:
            cc += 3
            nc = 3
        for j in range(cc, cc + nc):
            d0, d1, d2 = e0 - J[j], e1 - J[j + nv], e2 - J[j + 2 * nv]
            a0, a1, a2 = J[j + 3 * nv], J[j + 4 * nv], J[j + 5 * nv]
            J[j] = a1 * d2 - a2 * d1
            J[j + nv] = a2 * d0 - a0 * d2
            J[j + 2 * nv] = a0 * d1 - a1 * d0


@njit(cache=True)
def _point(p, x, nv, J):
    """(status, r0, r1, r2): the frame's world position and its world-aligned J (6 nv, as
    ``_jac_plan``) at q = x[:nq]."""
    for k in range(6 * nv):
        J[k] = 0.0
    pw = _chain_plan(p, x, 0, J, 0, nv, True)
    e0, e1, e2 = pw[4], pw[8], pw[12]
    _jp_columns(p, J, e0, e1, e2, nv)
    return pw[0], e0, e1, e2


@njit(cache=True)
def _deriv(P, x, nq, nv, act, u, lim, coul, veps, mode, PL, CP, tau, qdd, J, out):
    """out = (v, q̈) with q̈ = ABA(q, v, Sᵀ clip(u) − τ_c tanh(v/v_ε) + Σ J_Pᵀ F)."""
    _torques(x, nq, nv, act, u, lim, coul, veps, tau)
    if PL.shape[0] > 0 and _bad_at(x, 0, nq):
        return BAD_Q
    st = 0
    for c in range(PL.shape[0]):
        p = PL[c]
        for k in range(6 * nv):
            J[k] = 0.0
        pw = _chain_plan(p, x, 0, J, 0, nv, True)  # (status, world_T_frame's 3 × 4 rows)
        st |= pw[0]
        e0, e1, e2 = pw[4], pw[8], pw[12]
        n0, n1, n2 = CP[c, C_N0], CP[c, C_N1], CP[c, C_N2]
        phi = (e0 * n0 + e1 * n1 + e2 * n2) - CP[c, C_OFF] - CP[c, C_RAD]
        if not phi < 0.0:
            continue
        _jp_columns(p, J, e0, e1, e2, nv)
        r0 = r1 = r2 = 0.0  # ṙ = J_P v
        for j in range(nv):
            vj = x[nq + j]
            r0 += J[j] * vj
            r1 += J[j + nv] * vj
            r2 += J[j + 2 * nv] * vj
        phid = r0 * n0 + r1 * n1 + r2 * n2
        fn = -CP[c, C_K] * phi - CP[c, C_D] * phid
        if not fn > 0.0:
            continue
        f0, f1, f2 = fn * n0, fn * n1, fn * n2
        mu = CP[c, C_MU]
        if mu != 0.0:
            t0, t1, t2 = r0 - phid * n0, r1 - phid * n1, r2 - phid * n2
            w = mu * fn / np.sqrt(t0 * t0 + t1 * t1 + t2 * t2 + CP[c, C_EPS2])
            f0, f1, f2 = f0 - w * t0, f1 - w * t1, f2 - w * t2
        for j in range(nv):
            tau[j] += J[j] * f0 + J[j + nv] * f1 + J[j + 2 * nv] * f2
    st |= _aba1(P, x[:nq], x[nq:], tau, qdd, mode)
    for i in range(nv):
        out[i] = x[nq + i]
        out[nv + i] = qdd[i]
    return st


@njit(cache=True)
def _rollout(P, x0, nq, nv, act, qidx, kp, kd, qd, vd, uff, gcomp, lim, coul, veps, mode,
             PL, CP, sq, sv, fq, fv, t0, n, dt, every, log_every, bound2, XL, UL, EL):
    """One rollout; returns (status, step): 0 fine, −1 diverged, > 0 a kernel status."""
    nx, nd, nu = nq + nv, 2 * nv, act.shape[0]
    man = fq.shape[0] > 0  # a free joint: x ⊕ δ on the manifold, RK4 in Lie-group form
    X = np.empty((1, nx))
    X[0, :] = x0
    Y = np.empty((1, nx))
    Y2 = np.empty((1, nx))
    Dl = np.empty((1, nd))
    x, y, y2, d = X[0], Y[0], Y2[0], Dl[0]
    k1, k2, k3, k4 = np.empty(nd), np.empty(nd), np.empty(nd), np.empty(nd)
    tau, qdd, g, J = np.empty(nv), np.empty(nv), np.empty(nv), np.empty(6 * nv)
    u, e = uff.copy(), np.zeros(nu)
    j = 0
    for k in range(n):
        t = t0 + k * dt  # the Python loop's step: h = (t + dt) − t, as rounded there
        h = (t + dt) - t
        h2, h6, h12 = 0.5 * h, h / 6.0, h / 12.0
        if k % every == 0 and nu:
            _pd(P, x, nq, act, qidx, kp, kd, qd, vd, uff, gcomp, g, e, u)
        if k % log_every == 0:
            XL[j, :] = x
            UL[j, :] = u
            EL[j, :] = e
            j += 1
        st = _deriv(P, x, nq, nv, act, u, lim, coul, veps, mode, PL, CP, tau, qdd, J, k1)
        if man:
            for i in range(nd):
                d[i] = h2 * k1[i]
            _plus_kernel(X, Dl, nq, sq, sv, fq, fv, Y2)
            st |= _deriv(P, y2, nq, nv, act, u, lim, coul, veps, mode, PL, CP, tau, qdd, J, k2)
            for i in range(nd):
                d[i] = h2 * k2[i]
            _plus_kernel(X, Dl, nq, sq, sv, fq, fv, Y)
            st |= _deriv(P, y, nq, nv, act, u, lim, coul, veps, mode, PL, CP, tau, qdd, J, k3)
            for i in range(nd):
                d[i] = h * (k3[i] - 0.5 * k1[i])
            _plus_kernel(Y2, Dl, nq, sq, sv, fq, fv, Y)
            st |= _deriv(P, y, nq, nv, act, u, lim, coul, veps, mode, PL, CP, tau, qdd, J, k4)
            if st != 0:
                return st, k
            for i in range(nd):  # x ⊕ a ⊕ b
                d[i] = (3.0 * k1[i] + 2.0 * (k2[i] + k3[i]) - k4[i]) * h12
            _plus_kernel(X, Dl, nq, sq, sv, fq, fv, Y)
            for i in range(nd):
                d[i] = (2.0 * (k2[i] + k3[i]) + 3.0 * k4[i] - k1[i]) * h12
            _plus_kernel(Y, Dl, nq, sq, sv, fq, fv, X)
        else:  # a vector space (nq = nv): classical RK4
            for i in range(nd):
                y[i] = x[i] + h2 * k1[i]
            st |= _deriv(P, y, nq, nv, act, u, lim, coul, veps, mode, PL, CP, tau, qdd, J, k2)
            for i in range(nd):
                y[i] = x[i] + h2 * k2[i]
            st |= _deriv(P, y, nq, nv, act, u, lim, coul, veps, mode, PL, CP, tau, qdd, J, k3)
            for i in range(nd):
                y[i] = x[i] + h * k3[i]
            st |= _deriv(P, y, nq, nv, act, u, lim, coul, veps, mode, PL, CP, tau, qdd, J, k4)
            if st != 0:
                return st, k
            for i in range(nd):
                x[i] = x[i] + h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i])
        s = 0.0
        for i in range(nx):
            s += x[i] * x[i]
        if not s <= bound2:
            XL[j, :] = x
            return -1, k + 1
    XL[j, :] = x
    UL[j, :] = u
    EL[j, :] = e
    return 0, n


@njit(cache=True, parallel=True)
def _rollouts(P, X0, nq, nv, act, qidx, kp, kd, QD, vd, UF, gcomp, lim, coul, veps, mode,
              PL, CP, sq, sv, fq, fv, t0, n, dt, every, log_every, bound2, XL, UL, EL, ST):
    for b in prange(X0.shape[0]):
        Pb = P.copy()  # the plan carries the kernels' scratch: one per thread
        st, k = _rollout(Pb, X0[b], nq, nv, act, qidx, kp, kd, QD[b], vd, UF[b], gcomp, lim,
                         coul, veps, mode, PL, CP, sq, sv, fq, fv, t0, n, dt, every, log_every,
                         bound2, XL[b], UL[b], EL[b])
        ST[b, 0], ST[b, 1] = st, k
