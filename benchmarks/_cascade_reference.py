"""Baseline for benchmarks/wbc.py: the hierarchy solved by a straightforward Python cascade
over ``qpsolvers``, with explicit locking of the higher levels (no null-space elimination,
no fast paths), as one would first write it.

Level k:  min_{x, w} ‖√W (A_k x − b_k)‖² + ‖w‖² + ε‖x‖²
          s.t.  A_j x = A_j x*  (j < k),   C_j x ≤ d_j + w_j*  (j < k),
                C_k x − d_k ≤ w,  w ≥ 0,
one ``qpsolvers.solve_qp`` call per level. ``random_anymal_hierarchy`` builds an
ANYmal-sized test problem (n = 48: u̇ 18, F_c 12, τ 18).
"""

from __future__ import annotations

import numpy as np


def cascade_solve(levels, n: int, solver: str = "daqp", eps: float = 1e-8) -> np.ndarray:
    """``levels``: robodyn ``Level`` objects or dicts with A, b, C, d, weight. Returns x."""
    import qpsolvers

    x = np.zeros(n)
    locked_A, locked_b = [], []
    kept_C, kept_u = [], []
    for L in levels:
        get = L.get if isinstance(L, dict) else lambda k, L=L: getattr(L, k, None)
        A, b, C, d = get("A"), get("b"), get("C"), get("d")
        A = np.zeros((0, n)) if A is None else np.atleast_2d(np.asarray(A, float))
        b = np.zeros(A.shape[0]) if b is None else np.asarray(b, float)
        C = np.zeros((0, n)) if C is None else np.atleast_2d(np.asarray(C, float))
        d = np.zeros(C.shape[0]) if d is None else np.asarray(d, float)
        w = get("weight")
        s = np.sqrt(np.broadcast_to(1.0 if w is None else np.asarray(w, float), (A.shape[0],)))
        As, bs = A * s[:, None], b * s
        p = C.shape[0]
        P = np.zeros((n + p, n + p))
        P[:n, :n] = As.T @ As + eps * np.eye(n)
        P[n:, n:] = np.eye(p)
        q = np.concatenate((-(As.T @ bs), np.zeros(p)))
        G = np.vstack([np.hstack((Cj, np.zeros((Cj.shape[0], p)))) for Cj in kept_C]
                      + [np.hstack((C, -np.eye(p))), np.hstack((np.zeros((p, n)), -np.eye(p)))])
        h = np.concatenate([*kept_u, d, np.zeros(p)])
        Aeq = (np.hstack((np.vstack(locked_A), np.zeros((sum(len(a) for a in locked_A), p))))
               if locked_A else None)
        beq = np.concatenate(locked_b) if locked_A else None
        sol = qpsolvers.solve_qp(P, q, G if G.shape[0] else None, h if G.shape[0] else None,
                                 Aeq, beq, solver=solver)
        if sol is None:
            raise RuntimeError(f"qpsolvers/{solver} found no solution")
        x = sol[:n]
        if A.shape[0]:
            locked_A.append(As)
            locked_b.append(As @ x)
        if p:
            kept_C.append(C)
            kept_u.append(d + np.maximum(0.0, C @ x - d))
    return x


def random_anymal_hierarchy(rng, levels: int = 4):
    """An ANYmal-C-sized hierarchy over x = (u̇ 18, F_c 12, τ 18), n = 48, as dicts, feasible
    by construction (the level-1 and level-2 rows hold at a random standing point):

    1. equations of motion [M −J_cᵀ −I] x = −b − g (18 rows), τ_base = 0 (6), contacts
       J_c u̇ = −J̇_c u (12); hard;
    2. friction pyramids (4 contacts × 4 edges) + unilateral rows (4), torque limits
       |τ_j| ≤ 80 (24 rows); hard;
    3. base motion (6 rows);
    4. joint posture (12 rows) and torque / force minimization (30 rows, weight 1e-3).

    ``levels`` > 4 inserts extra 6-row motion tasks before the last level."""
    nu, nf, nt = 18, 12, 18
    n = nu + nf + nt
    R = rng.standard_normal((nu, nu))
    M = R @ R.T + nu * np.eye(nu)
    Jc = rng.standard_normal((nf, nu))
    eom = np.hstack((M, -Jc.T, -np.eye(nu, nt)))
    base_tau = np.hstack((np.zeros((6, nu + nf)), np.eye(6, nt)))  # τ_base = 0
    contact = np.hstack((Jc, np.zeros((nf, nf + nt))))
    mu = 0.7
    rows = []
    for c in range(4):  # F = (fx, fy, fz): |fx|, |fy| ≤ μ fz (4 edges), fz ≥ 0
        for sx, sy in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            r = np.zeros(n)
            r[nu + 3 * c: nu + 3 * c + 3] = (sx, sy, -mu)
            rows.append(r)
        r = np.zeros(n)
        r[nu + 3 * c + 2] = -1.0
        rows.append(r)
    tau_lim = np.hstack((np.zeros((12, nu + nf + 6)), np.eye(12)))
    # a feasible standing point: forces inside the cones, torques inside the limits
    F = np.column_stack((rng.uniform(-20, 20, 4), rng.uniform(-20, 20, 4),
                         rng.uniform(80, 150, 4))).ravel()
    tau = np.concatenate((np.zeros(6), rng.uniform(-60, 60, 12)))
    udot = rng.standard_normal(nu)
    x0 = np.concatenate((udot, F, tau))
    A1 = np.vstack((eom, base_tau, contact))
    hier = [
        {"A": A1, "b": A1 @ x0, "name": "eom+contacts", "hard": True},
        {"C": np.vstack((np.array(rows), tau_lim, -tau_lim)),
         "d": np.concatenate((np.zeros(20), np.full(24, 80.0))), "name": "limits", "hard": True},
        {"A": np.hstack((rng.standard_normal((6, nu)), np.zeros((6, nf + nt)))),
         "b": rng.standard_normal(6) * 5.0, "name": "base"},
        {"A": np.vstack((np.hstack((np.zeros((12, 6)), np.eye(12), np.zeros((12, nf + nt)))),
                         np.sqrt(1e-3) * np.hstack((np.zeros((30, nu)), np.eye(30))))),
         "b": np.concatenate((rng.standard_normal(12) * 5.0, np.zeros(30))), "name": "posture"},
    ]
    for i in range(levels - 4):
        hier.insert(-1, {"A": rng.standard_normal((6, n)), "b": rng.standard_normal(6),
                         "name": f"motion {i}"})
    return hier[:levels]
