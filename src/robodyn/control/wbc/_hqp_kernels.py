"""Compiled helpers of the hierarchical QP (one call instead of a dozen small numpy calls)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def refine(M, r0, z, G, h, ftol):
    """Björck's augmented system on the active rows of G z ≤ h (see hqp._refine).

    Returns (z_refined, 1) when the refined point is feasible and no worse, else (z, 0).
    Raises (numba's LinAlgError) when the augmented matrix is singular."""
    m, r = M.shape
    p = G.shape[0]
    act = np.empty(p, np.int64)
    k = 0
    g = G @ z - h
    for i in range(p):
        if g[i] >= -1e-7 * (1.0 + abs(h[i])):
            act[k] = i
            k += 1
    nk = m + r + k
    K = np.zeros((nk, nk))
    rhs = np.zeros(nk)
    big = 1.0
    for i in range(m):
        for j in range(r):
            big = max(big, abs(M[i, j]))
    for i in range(m):
        K[i, i] = 1.0
        rhs[i] = r0[i]
        for j in range(r):
            K[i, m + j] = M[i, j]
            K[m + j, i] = M[i, j]
    for j in range(r):
        K[m + j, m + j] = -1e-14 * big * big
    for a in range(k):
        i = act[a]
        rhs[m + r + a] = h[i]
        for j in range(r):
            K[m + j, m + r + a] = G[i, j]
            K[m + r + a, m + j] = G[i, j]
    sol = np.linalg.solve(K, rhs)
    zr = sol[m:m + r].copy()
    for j in range(r):
        if not np.isfinite(zr[j]):
            return z, 0
    gr = G @ zr - h
    for i in range(p):
        if gr[i] > ftol * (1.0 + abs(h[i])):
            return z, 0
    if np.linalg.norm(M @ zr - r0) <= np.linalg.norm(M @ z - r0) + 1e-12:
        return zr, 1
    return z, 0
