"""Brute-force reference for the hierarchical QP: one full-space QP per level, with the
higher levels locked explicitly, solved with quadprog.

Level k:  min_{x, w} ½‖√W_k (A_k x − b_k)‖² + ½‖w‖²
          s.t.  E x = E x_{k−1}        (E: orthonormal basis of the rows A_1 … A_{k−1}, by SVD)
                C_j x ≤ d_j + w_j*     (j < k, the higher levels' optimal slacks)
                C_k x − d_k ≤ w,  w ≥ 0.

quadprog needs a positive definite Hessian: the singular one is handled by proximal-point
iterations min f(x, w) + ½ρ‖(x, w) − (x_i, w_i)‖², which converge to an exact minimizer
(no regularization bias). Nothing here shares code with robodyn.control.wbc.
"""

from __future__ import annotations

import numpy as np
import quadprog

RHO = 1e-6
ITERATIONS = 200


def _orth_rows(A: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    if A.shape[0] == 0:
        return A
    _, s, Vt = np.linalg.svd(A, full_matrices=False)
    if s.size == 0 or s[0] == 0:
        return np.zeros((0, A.shape[1]))
    return Vt[s > tol * max(1.0, s[0])]


def _level(As, bs, C, d, E, e, Ck, uk, x0):
    n, p = x0.size, C.shape[0]
    nv = n + p
    H = np.zeros((nv, nv))
    H[:n, :n] = As.T @ As
    H[n:, n:] = np.eye(p)
    f = np.zeros(nv)
    f[:n] = -(As.T @ bs)
    # quadprog: min ½vᵀGv − aᵀv s.t. Cqᵀ v ≥ bq (first meq equalities)
    rows, rhs = [], []
    for M, u in ((E, e),):
        rows.append(np.hstack((M, np.zeros((M.shape[0], p)))))
        rhs.append(u)
    meq = E.shape[0]
    rows.append(-np.hstack((Ck, np.zeros((Ck.shape[0], p)))))
    rhs.append(-(np.maximum(uk, Ck @ x0) + 1e-10 * (1 + np.abs(uk))))  # x0 stays feasible
    rows.append(-np.hstack((C, -np.eye(p))))
    rhs.append(-d)
    rows.append(np.hstack((np.zeros((p, n)), np.eye(p))))
    rhs.append(np.zeros(p))
    rows.append(np.zeros((1, nv)))  # 0 ≥ −1: quadprog needs at least one constraint
    rhs.append([-1.0])
    Cq = np.concatenate(rows).T
    bq = np.concatenate(rhs)
    v = np.concatenate((x0, np.maximum(0.0, C @ x0 - d)))
    for _ in range(ITERATIONS):
        v_new = quadprog.solve_qp(H + RHO * np.eye(nv), -(f - RHO * v), Cq, bq, meq)[0]
        if np.abs(v_new - v).max() < 1e-13 * (1 + np.abs(v).max()):
            v = v_new
            break
        v = v_new
    return v[:n]


def reference_hierarchy(levels, n: int):
    """Solve ``levels`` (a list of dicts with A, b, C, d, weight; None where absent) level
    by level. Returns (x, [(residual, slack), ...]) at the final x, residual unweighted."""
    x = np.zeros(n)
    locked = np.zeros((0, n))
    Ck, uk = np.zeros((0, n)), np.zeros(0)
    prepared = []
    for L in levels:
        A = np.zeros((0, n)) if L.get("A") is None else np.atleast_2d(np.asarray(L["A"], float))
        b = np.zeros(A.shape[0]) if L.get("b") is None else np.asarray(L["b"], float)
        C = np.zeros((0, n)) if L.get("C") is None else np.atleast_2d(np.asarray(L["C"], float))
        d = np.zeros(C.shape[0]) if L.get("d") is None else np.asarray(L["d"], float)
        s = np.sqrt(np.broadcast_to(np.asarray(L.get("weight", 1.0), float), (A.shape[0],)))
        As, bs = A * s[:, None], b * s
        E = _orth_rows(locked)
        if E.shape[0] < n:  # else x is fixed by the levels above
            x = _level(As, bs, C, d, E, E @ x, Ck, uk, x)
        locked = np.concatenate((locked, As))
        Ck = np.concatenate((Ck, C))
        uk = np.concatenate((uk, d + np.maximum(0.0, C @ x - d)))
        prepared.append((A, b, C, d))
    out = []
    for A, b, C, d in prepared:
        res = float(np.linalg.norm(A @ x - b)) if A.shape[0] else 0.0
        sl = float(max(0.0, (C @ x - d).max())) if C.shape[0] else 0.0
        out.append((res, sl))
    return x, out
