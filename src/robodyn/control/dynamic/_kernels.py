"""Compiled per-tick cores of the dynamic controllers (small dense algebra in numba).

A controller tick is a handful of 6×7 products and two small Cholesky solves;
numpy's and scipy's linalg calls cost 5–30 µs each at these sizes (call
overhead, BLAS threads), the compiled loops below a few hundred ns. The
Python layer computes J, J̇ q̇, M, b + g with robodyn's kernels and passes them in.
Each core returns 0 on success, 1 when a factorized matrix is not positive
definite (M, or J M⁻¹ Jᵀ without damping at a singularity).
"""

from __future__ import annotations

import numpy as np
from numba import njit

_RCOND = 1e-12


@njit(cache=True)
def _cholesky(A, L) -> bool:
    """L Lᵀ = A (lower L); False when a pivot is ≤ rcond × max diag(A)."""
    n = A.shape[0]
    dmax = 0.0
    for i in range(n):
        if A[i, i] > dmax:
            dmax = A[i, i]
    tol = _RCOND * dmax
    if not dmax > 0.0:
        return False
    for j in range(n):
        s = A[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        if not s > tol:
            return False
        d = np.sqrt(s)
        L[j, j] = d
        for i in range(j + 1, n):
            s = A[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            L[i, j] = s / d
        for i in range(j):
            L[i, j] = 0.0
    return True


@njit(cache=True)
def _chol_solve(L, b) -> None:
    """b ← (L Lᵀ)⁻¹ b in place, b (n,) or (n, k) (column by column)."""
    n = L.shape[0]
    for c in range(b.shape[1]):
        for i in range(n):
            s = b[i, c]
            for k in range(i):
                s -= L[i, k] * b[k, c]
            b[i, c] = s / L[i, i]
        for i in range(n - 1, -1, -1):
            s = b[i, c]
            for k in range(i + 1, n):
                s -= L[k, i] * b[k, c]
            b[i, c] = s / L[i, i]


@njit(cache=True)
def pose_error(Td, T, out) -> None:
    """out (6,) = [r* − r; Δφ], Δφ the rotation vector of C* Cᵀ (via its unit quaternion)."""
    for i in range(3):
        out[i] = Td[i, 3] - T[i, 3]
    R = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            s = 0.0
            for k in range(3):
                s += Td[i, k] * T[j, k]
            R[i, j] = s
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    if tr > 0.0:                                                   # Shepperd's method
        s = 2.0 * np.sqrt(tr + 1.0)
        w, x = 0.25 * s, (R[2, 1] - R[1, 2]) / s
        y, z = (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        w, x = (R[2, 1] - R[1, 2]) / s, 0.25 * s
        y, z = (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s
    elif R[1, 1] > R[2, 2]:
        s = 2.0 * np.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        w, x = (R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s
        y, z = 0.25 * s, (R[1, 2] + R[2, 1]) / s
    else:
        s = 2.0 * np.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        w, x = (R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s
        y, z = (R[1, 2] + R[2, 1]) / s, 0.25 * s
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    sn = np.sqrt(x * x + y * y + z * z)
    f = 2.0 / w if sn < 1e-12 else 2.0 * np.arctan2(sn, w) / sn
    out[3], out[4], out[5] = f * x, f * y, f * z


@njit(cache=True)
def lambda_torque(M, J, h, r, damping, f_add, tau0, use_tau0, tau) -> int:
    """τ = Jᵀ (Λ (r + J M⁻¹ (h − τ₀)) + f_add) + τ₀, Λ = (J M⁻¹ Jᵀ + λ² I)⁻¹.

    With r = ẇ* − J̇ q̇ and h = b + g this is Jᵀ (Λ ẇ* + μ + p + f_add) + Nᵀ τ₀
    (N = I − M⁻¹ Jᵀ Λ J). τ₀ enters only when ``use_tau0``.
    """
    n, m = M.shape[0], J.shape[0]
    L = np.empty((n, n))
    if not _cholesky(M, L):
        return 1
    X = np.empty((n, m))                                           # M⁻¹ Jᵀ
    for i in range(n):
        for a in range(m):
            X[i, a] = J[a, i]
    _chol_solve(L, X)
    A = np.empty((m, m))
    for a in range(m):
        for b in range(m):
            s = 0.0
            for i in range(n):
                s += J[a, i] * X[i, b]
            A[a, b] = s
        A[a, a] += damping * damping
    La = np.empty((m, m))
    if not _cholesky(A, La):
        return 1
    y = np.empty(m)
    for a in range(m):
        s = r[a]
        for i in range(n):
            s += X[i, a] * (h[i] - tau0[i] if use_tau0 else h[i])
        y[a] = s
    _chol_solve(La, y.reshape(m, 1))
    for i in range(n):
        s = tau0[i] if use_tau0 else 0.0
        for a in range(m):
            s += J[a, i] * (y[a] + f_add[a])
        tau[i] = s
    return 0


@njit(cache=True)
def pinv_torque(M, J, h, r, v, damping, posture_kd, tau) -> int:
    """τ = M q̈ + h, q̈ = J⁺ r − (I − J⁺ J) k q̇ with J⁺ = Jᵀ (J Jᵀ + λ² I)⁻¹ (m ≤ n) or
    (Jᵀ J + λ² I)⁻¹ Jᵀ (m > n): the damped pseudo-inverse of inverse-dynamics control."""
    n, m = M.shape[0], J.shape[0]
    qdd = np.empty(n)
    kv = np.empty(n)
    for i in range(n):
        kv[i] = posture_kd * v[i]
    rr = np.empty(m)                                               # r + J k q̇ (null space)
    for a in range(m):
        s = r[a]
        if posture_kd != 0.0:
            for i in range(n):
                s += J[a, i] * kv[i]
        rr[a] = s
    if m <= n:
        A = np.empty((m, m))
        for a in range(m):
            for b in range(a, m):
                s = 0.0
                for i in range(n):
                    s += J[a, i] * J[b, i]
                A[a, b] = s
                A[b, a] = s
            A[a, a] += damping * damping
        La = np.empty((m, m))
        if not _cholesky(A, La):
            return 1
        _chol_solve(La, rr.reshape(m, 1))
        for i in range(n):
            s = -kv[i] if posture_kd != 0.0 else 0.0
            for a in range(m):
                s += J[a, i] * rr[a]
            qdd[i] = s
    else:
        A = np.empty((n, n))
        for i in range(n):
            for j in range(i, n):
                s = 0.0
                for a in range(m):
                    s += J[a, i] * J[a, j]
                A[i, j] = s
                A[j, i] = s
            A[i, i] += damping * damping
        La = np.empty((n, n))
        if not _cholesky(A, La):
            return 1
        for i in range(n):
            s = 0.0
            for a in range(m):
                s += J[a, i] * rr[a]
            qdd[i] = s
        _chol_solve(La, qdd.reshape(n, 1))
        if posture_kd != 0.0:
            for i in range(n):
                qdd[i] -= kv[i]
    for i in range(n):
        s = h[i]
        for j in range(n):
            s += M[i, j] * qdd[j]
        tau[i] = s
    return 0


@njit(cache=True)
def pd_torque(kp, kd, q_des, v_des, x, g, e, tau) -> None:
    """e = q* − q, τ = K_p e + K_d (q̇* − q̇) + g for x = (q, v) (g = 0: no compensation)."""
    n = kp.shape[0]
    for i in range(n):
        e[i] = q_des[i] - x[i]
        tau[i] = kp[i] * e[i] + kd[i] * (v_des[i] - x[n + i]) + g[i]
