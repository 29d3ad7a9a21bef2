"""Hierarchical least squares / QP: strict priorities solved by a null-space cascade.

Level k (k = 1 highest) solves, over the freedom the levels above left, x = x* + N z
(N an orthonormal basis of the null space of the higher equality rows),

    min_{z, w}  ‖A_k (x* + N z) − b_k‖²_W + ‖w‖²
    s.t.        C_k (x* + N z) − d_k ≤ w,  w ≥ 0        (slacks, only if the level has C)
                C_j (x* + N z) ≤ d_j + w_j*   for every higher level j (its optimal slacks kept)

then x* ← x* + N z*, N ← N · null(A_k N) (rank with ``tol``, pivoted QR). Rows within a
level have equal priority (weights W); a level with A_k N ≈ 0 and no inequalities is
skipped. After the last level x is the minimum-norm point of what freedom is left.
This is the lecture's hierarchical optimization (Bellicoso et al.) over x = (u̇, F_c, τ).

Fast paths: a level with no inequalities at or above it is a plain least-squares step; a
least-squares step that already satisfies every inequality kept so far is the QP's answer
(convexity); otherwise one QP call (DAQP by default).

>>> import numpy as np
>>> hi = Level(A=[[1.0, 0.0]], b=[1.0], name="hi")
>>> lo = Level(A=[[1.0, 1.0]], b=[0.0], C=[[0.0, -1.0]], d=[0.5], name="lo")  # x1 ≥ −0.5
>>> res = solve_hierarchy([hi, lo])
>>> res.x.round(6) + 0.0                     # hi exact; lo trades its row against its slack
array([ 1.  , -0.75])
>>> [round(r.slack, 6) for r in res.levels], res.nullspace_dim
([0.0, 0.25], 0)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike
from scipy.linalg import lapack

from robodyn.control.wbc.qp import (
    _DAQP_STATUS,
    _SOLVE,
    available_solvers,
    check_solver,
    solve_qp,
)
from robodyn.errors import (
    ConvergenceError,
    InfeasibleError,
    InputError,
    NonFiniteError,
    ShapeError,
)

__all__ = ["HQPResult", "HierarchicalQP", "Level", "LevelReport", "solve_hierarchy"]

ON_INFEASIBLE = ("raise", "report")
_INF = 1e30
_KEPT_MARGIN = 1e-9
# DAQP settings, tried in turn: eps_prox > 0 runs proximal-point iterations (exact minimizers
# of a singular H); primal_tol bounds the violation of inactive rows (1e-10 gave false
# "infeasible" exits on degenerate levels)
_DAQP_TRIES = (
    {"primal_tol": 1e-9, "eps_prox": 1e-6},
    {"primal_tol": 1e-7, "eps_prox": 1e-4},
    {"primal_tol": 1e-6},
)


@dataclass
class Level:
    """One priority level: minimize ‖A x − b‖² (rows weighted by ``weight``) and the slacks
    of C x ≤ d, all with equal priority. b and d default to zeros. ``hard=True``: the level
    must hold exactly (residual and slack ≤ tol), else InfeasibleError (or a report)."""

    A: ArrayLike | None = None
    b: ArrayLike | None = None
    C: ArrayLike | None = None
    d: ArrayLike | None = None
    name: str = ""
    weight: ArrayLike | float = 1.0
    hard: bool = False


@dataclass
class LevelReport:
    """How a level came out at the final x: residual ‖A x − b‖ (unweighted), slack
    max(0, C x − d).max(), rank_added (new directions fixed), skipped (fully determined
    by the levels above), active (inequality rows at their bound), feasible (False only
    for a hard level that failed under ``on_infeasible="report"``), qp (a QP was solved)."""

    name: str
    residual: float
    slack: float
    rank_added: int
    skipped: bool
    active: int
    feasible: bool = True
    qp: bool = False


@dataclass
class HQPResult:
    """x, one report per level (in order), the solver, and nullspace_dim: the dimension of
    the freedom left after all levels (taken by the minimum-norm choice)."""

    x: np.ndarray
    levels: list[LevelReport]
    solver: str
    nullspace_dim: int
    qp_calls: int = 0

    def report(self, name: str) -> LevelReport:
        """The report of the level called ``name``."""
        for r in self.levels:
            if r.name == name:
                return r
        raise InputError(f"no level named {name!r}; levels: {[r.name for r in self.levels]}")


@dataclass
class _Prepared:
    name: str
    A: np.ndarray  # (m, n) unweighted
    b: np.ndarray
    As: np.ndarray  # √W A
    bs: np.ndarray
    C: np.ndarray  # (p, n)
    d: np.ndarray
    hard: bool
    scale: float = field(default=0.0)  # largest row norm of As


def _array2(what: str, M, n: int | None) -> np.ndarray:
    M = np.asarray(M, dtype=float)
    if M.ndim == 1:
        M = M[None, :]
    if M.ndim != 2 or (n is not None and M.shape[1] != n):
        want = f"(rows, {n})" if n is not None else "(rows, n)"
        raise ShapeError(f"{what} must have shape {want}, got {M.shape}")
    if not np.isfinite(M).all():
        raise NonFiniteError(f"{what} contains NaN or infinity")
    return M


def _vector(what: str, v, m: int) -> np.ndarray:
    v = np.zeros(m) if v is None else np.atleast_1d(np.asarray(v, dtype=float))
    if v.shape != (m,):
        raise ShapeError(f"{what} must have shape ({m},), got {v.shape}")
    if not np.isfinite(v).all():
        raise NonFiniteError(f"{what} contains NaN or infinity")
    return v


def _width(levels: Sequence[Level]) -> int | None:
    for L in levels:
        for M in (L.A, L.C):
            if M is not None:
                M = np.asarray(M)
                return int(M.shape[-1]) if M.ndim >= 1 else None
    return None


def _prepare(levels: Sequence[Level], n: int) -> list[_Prepared]:
    out = []
    for i, L in enumerate(levels):
        if not isinstance(L, Level):
            raise InputError(f"levels[{i}] must be a Level, got {type(L).__name__}")
        name = L.name or f"level {i}"
        if L.A is None and L.b is not None:
            raise InputError(f"level {name!r}: b given without A")
        if L.C is None and L.d is not None:
            raise InputError(f"level {name!r}: d given without C")
        A = np.zeros((0, n)) if L.A is None else _array2(f"level {name!r}: A", L.A, n)
        b = _vector(f"level {name!r}: b", L.b, A.shape[0])
        C = np.zeros((0, n)) if L.C is None else _array2(f"level {name!r}: C", L.C, n)
        d = _vector(f"level {name!r}: d", L.d, C.shape[0])
        w = L.weight
        if isinstance(w, float | int) and w == 1:        # the common case: no scaling
            As, bs = A, b
        else:
            w = np.asarray(w, dtype=float)
            if w.ndim == 0:
                w = np.full(A.shape[0], float(w))
            if w.shape != (A.shape[0],):
                raise ShapeError(f"level {name!r}: weight must be a scalar or "
                                 f"({A.shape[0]},), got {w.shape}")
            if not np.isfinite(w).all() or (w < 0).any():
                raise InputError(f"level {name!r}: weights must be finite and ≥ 0")
            s = np.sqrt(w)
            As, bs = A * s[:, None], b * s
        p = _Prepared(name, A, b, As, bs, C, d, bool(L.hard))
        p.scale = float(np.sqrt((As * As).sum(axis=1).max())) if A.shape[0] else 0.0
        out.append(p)
    return out


def _range_null(M: np.ndarray, r0: np.ndarray, thresh: float):
    """Pivoted QR of Mᵀ (Mᵀ P = Q R): rank k (|R_ii| > thresh), the min-norm least-squares
    z = argmin ‖M z − r0‖ within range(Mᵀ) and Q (r, r), whose last r − k columns span null(M)."""
    m, r = M.shape
    qr, jpvt, tau, _, info = lapack.dgeqp3(M.T)
    kmax = min(m, r)
    diag = np.abs(qr.diagonal()[:kmax])
    k = int(np.count_nonzero(diag > thresh))
    a = np.zeros((r, r), order="F")
    a[:, :kmax] = qr[:, :kmax]
    Q, _, info2 = lapack.dorgqr(a, tau, overwrite_a=1)
    if info or info2:
        raise ConvergenceError(f"LAPACK QR failed (info {info}, {info2})")
    if k == 0:
        return 0, np.zeros(r), Q
    c = r0[jpvt - 1]
    if k == m:  # M (m ≤ r) full row rank: R11ᵀ y = Pᵀ r0
        y, info = lapack.dtrtrs(qr[:k, :k], c, lower=0, trans=1)
    else:  # min ‖R_kᵀ y − Pᵀ r0‖, R_k (k, m) of full row rank
        Rk = np.triu(qr[:k, :])
        _, y, info = lapack.dgels(Rk, c[:, None].copy(), trans="T")
        y = y[:k, 0]
    if info:
        raise ConvergenceError(f"LAPACK triangular solve failed (info {info})")
    return k, Q[:, :k] @ y, Q


class HierarchicalQP:
    """A reusable hierarchical QP solver for a fixed number of variables n.

    ``solve(levels)`` returns an :class:`HQPResult`; see :func:`solve_hierarchy`.

    >>> hqp = HierarchicalQP(2)
    >>> hqp.solve([Level(A=[[1.0, 1.0]], b=[2.0])]).x       # min-norm point of x0 + x1 = 2
    array([1., 1.])
    """

    def __init__(self, n: int, *, solver: str = "daqp", tol: float = 1e-8,
                 regularization: float = 1e-10, on_infeasible: str = "raise",
                 feasibility_tol: float = 1e-10):
        if not isinstance(n, int | np.integer) or n < 1:
            raise InputError(f"n must be a positive integer, got {n!r}")
        if on_infeasible not in ON_INFEASIBLE:
            raise InputError(f"on_infeasible must be one of {ON_INFEASIBLE}, got {on_infeasible!r}")
        for what, v in (("tol", tol), ("regularization", regularization),
                        ("feasibility_tol", feasibility_tol)):
            if not (np.isfinite(v) and v >= 0):
                raise InputError(f"{what} must be finite and ≥ 0, got {v!r}")
        self.n = int(n)
        self.solver = check_solver(solver)
        self.tol = float(tol)
        self.regularization = float(regularization)
        self.on_infeasible = on_infeasible
        self.feasibility_tol = float(feasibility_tol)
        self._eye = np.eye(self.n)

    # -- the cascade -------------------------------------------------------------------
    def solve(self, levels: Sequence[Level]) -> HQPResult:
        """Solve the hierarchy ``levels`` (highest priority first)."""
        n = self.n
        prep = _prepare(levels, n)
        x = np.zeros(n)
        N = self._eye
        Ck = np.zeros((0, n))  # kept inequalities of the levels solved so far
        uk = np.zeros(0)  # their bounds d_j + w_j*
        info = []  # (rank, skipped, qp, feasible)
        qp_calls = 0
        ftol = self.feasibility_tol
        for L in prep:
            r = N.shape[1]
            p = L.C.shape[0]
            rank, skipped, used_qp = 0, False, False
            if r == 0:
                skipped = True
            else:
                if L.A.shape[0]:
                    M = L.As @ N
                    r0 = L.bs - L.As @ x
                    thr = self.tol * L.scale
                    if np.abs(M).max() <= thr / max(1.0, np.sqrt(M.size)):
                        rank, z, Q = 0, None, None      # nothing left for this level's rows
                    else:
                        rank, z, Q = _range_null(M, r0, thr)
                else:
                    M, r0, z, Q = None, None, None, None
                if rank == 0 and p == 0:
                    skipped = True
                else:
                    x_new = x if z is None else x + N @ z
                    need_qp = False
                    if p and (L.C @ x_new - L.d > ftol * (1.0 + np.abs(L.d))).any():
                        need_qp = True
                    elif Ck.shape[0] and (Ck @ x_new - uk > ftol * (1.0 + np.abs(uk))).any():
                        need_qp = True
                    if need_qp:
                        if M is None:
                            M, r0 = np.zeros((0, r)), np.zeros(0)
                        z = None
                        if L.hard and M.shape[0] and self.solver == "daqp":
                            z = self._hard_qp(L, M, r0, N, x, Ck, uk)
                        if z is None:
                            z = self._level_qp(L, M, r0, N, x, Ck, uk)
                        if p == 0 and M.shape[0] and self.solver == "daqp":
                            z = _refine(M, r0, z, Ck @ N, uk - Ck @ x, ftol)
                        x_new = x + N @ z
                        used_qp = True
                        qp_calls += 1
                    x = x_new
                    if rank:
                        N = N @ Q[:, rank:]
            if p:
                Ck = np.concatenate((Ck, L.C))
                uk = np.concatenate((uk, L.d + np.maximum(0.0, L.C @ x - L.d)))
            feasible = True
            if L.hard:
                feasible = self._check_hard(L, x)
            info.append((rank, skipped, used_qp, feasible))
        nullspace_dim = N.shape[1]
        if nullspace_dim:  # the minimum-norm point of the remaining freedom
            z = -(N.T @ x)
            x_new = x + N @ z
            if Ck.shape[0] and (Ck @ x_new - uk > ftol * (1.0 + np.abs(uk))).any():
                z = self._qp(np.eye(nullspace_dim), N.T @ x, np.zeros((0, 0)), np.zeros(0),
                             Ck @ N, uk - Ck @ x, "minimum-norm step")
                x_new = x + N @ z
                qp_calls += 1
            x = x_new
        reports = [self._report(L, x, *i) for L, i in zip(prep, info)]
        return HQPResult(x=x, levels=reports, solver=self.solver,
                         nullspace_dim=nullspace_dim, qp_calls=qp_calls)

    def _hard_qp(self, L, M, r0, N, x, Ck, uk):
        """A hard level as what it must be: min ½‖z‖² s.t. M z = r0 and every inequality
        (its own and the kept ones) hard — a strictly convex QP that DAQP solves exactly,
        with no slack variables. None when infeasible (the slack formulation then says by
        how much)."""
        r = N.shape[1]
        G = np.concatenate((L.C, Ck)) @ N
        h = np.concatenate((L.d - L.C @ x, np.maximum(uk - Ck @ x, 0.0)))
        h = h + _KEPT_MARGIN * (1.0 + np.abs(h))
        try:
            res = solve_qp(self._eye_r(r), np.zeros(r), A_eq=M, b_eq=r0, G=G, h=h,
                           solver="daqp")
        except (InfeasibleError, ConvergenceError):
            return None
        return res.x

    def _eye_r(self, r: int) -> np.ndarray:
        return self._eye[:r, :r]

    def _level_qp(self, L, M, r0, N, x, Ck, uk):
        """The level's QP over (w, z): H = blockdiag(I, MᵀM + εI), f = (0, −Mᵀ r0), ε the
        regularization (DAQP; the others take the singular H as it is).

        A level of inequalities only first tries them as hard constraints, min ½‖z‖²: if
        that is feasible, w = 0 is optimal and the slack variables are not needed."""
        r = N.shape[1]
        if not L.A.shape[0] and self.solver == "daqp":
            G = np.concatenate((L.C, Ck)) @ N
            h = np.concatenate((L.d - L.C @ x, np.maximum(uk - Ck @ x, 0.0)))
            z = self._daqp(np.eye(r), np.zeros(r), np.zeros((0, r)), np.zeros(0), G, h,
                           L.name, infeasible_ok=True)
            if z is not None and (G @ z - h <= 1e-9 * (1.0 + np.abs(h))).all():
                return z
        H = M.T @ M
        if self.solver == "daqp":  # quadprog and ProxQP handle the singular H themselves
            H.flat[:: r + 1] += self.regularization * max(1.0, L.scale**2)
        f = -(M.T @ r0)
        G = np.concatenate((L.C @ N, Ck @ N))
        h = np.concatenate((L.d - L.C @ x, uk - Ck @ x))
        z = self._qp(H, f, G[: L.C.shape[0]], h[: L.C.shape[0]], G[L.C.shape[0]:],
                     h[L.C.shape[0]:], L.name)
        return z

    def _qp(self, H, f, Cs, hs, G, h, name):
        """min ½zᵀHz + fᵀz + ½‖w‖²  s.t.  Cs z − w ≤ hs, w ≥ 0, G z ≤ h; returns z."""
        p, r = Cs.shape[0], H.shape[0]
        # z = 0 stays feasible where x* is off a kept bound by rounding; the 1e-9 margin keeps
        # dependent rows active at one point (a friction pyramid at zero force) from making
        # the active-set solvers report a false infeasibility
        h = np.maximum(h, 0.0) + _KEPT_MARGIN * (1.0 + np.abs(h))
        if Cs.size == 0:
            Cs = np.zeros((p, r))
        if self.solver == "daqp":
            try:
                return self._daqp(H, f, Cs, hs, G, h, name)
            except ConvergenceError:
                if "quadprog" not in available_solvers():
                    raise
                # DAQP's false "infeasible" on a degenerate level: quadprog (Goldfarb-Idnani
                # with proximal iterations) as the fallback, on the same problem
                return self._generic(H, f, Cs, hs, G, h, name, "quadprog")
        return self._generic(H, f, Cs, hs, G, h, name, self.solver)

    def _generic(self, H, f, Cs, hs, G, h, name, solver):
        p, r = Cs.shape[0], H.shape[0]
        Hf = np.zeros((p + r, p + r))
        Hf[:p, :p] = np.eye(p)
        Hf[p:, p:] = H
        ff = np.concatenate((np.zeros(p), f))
        Gf = np.zeros((2 * p + G.shape[0], p + r))
        Gf[:p, :p] = -np.eye(p)
        Gf[:p, p:] = Cs
        Gf[p:2 * p, :p] = -np.eye(p)
        Gf[2 * p:, p:] = G
        hf = np.concatenate((hs, np.zeros(p), h))
        try:
            v, _ = _SOLVE[solver](Hf, ff, np.zeros((0, p + r)), np.zeros(0), Gf, hf)
        except (InfeasibleError, ConvergenceError) as e:
            raise ConvergenceError(f"level {name!r}: {e}") from e
        return v[p:]

    def _daqp(self, H, f, Cs, hs, G, h, name, infeasible_ok=False):
        import daqp

        p, r = Cs.shape[0], H.shape[0]
        nv = p + r
        Hf = np.zeros((nv, nv))
        Hf.flat[: p * (nv + 1): nv + 1] = 1.0
        Hf[p:, p:] = H
        ff = np.zeros(nv)
        ff[p:] = f
        m = p + G.shape[0]
        A = np.zeros((m, nv))
        A.flat[: p * (nv + 1): nv + 1] = -1.0
        A[:p, p:] = Cs
        A[p:, p:] = G
        bu = np.empty(p + m)
        bl = np.empty(p + m)
        bu[:p] = _INF  # simple bounds 0 ≤ w
        bl[:p] = 0.0
        bu[p:2 * p] = hs
        bu[2 * p:] = h
        bl[p:] = -_INF
        sense = np.zeros(p + m, dtype=np.int32)
        for settings in _DAQP_TRIES:  # a tighter primal_tol first; looser if that fails
            v, _, flag, _ = daqp.solve(Hf, ff, A, bu, bl, sense, **settings)
            if flag in (1, 2) or (infeasible_ok and flag == -1):
                break
        if infeasible_ok and flag == -1:
            return None
        if flag not in (1, 2):
            raise ConvergenceError(
                f"level {name!r}: daqp failed with exit flag {flag} "
                f"({_DAQP_STATUS.get(flag, '?')}) on a problem whose z = 0 is feasible"
            )
        return np.asarray(v[p:])

    def _check_hard(self, L, x) -> bool:
        res = L.A @ x - L.b
        sl = L.C @ x - L.d
        ok = True
        if res.size and np.abs(res).max() > self.tol * (1.0 + np.abs(L.b).max()
                                                        + np.abs(L.A @ x).max()):
            ok, what = False, f"residual ‖A x − b‖ = {np.linalg.norm(res):.3g}"
        elif sl.size and sl.max() > self.tol * (1.0 + np.abs(L.d).max()):
            ok, what = False, f"slack max(C x − d) = {sl.max():.3g}"
        if not ok and self.on_infeasible == "raise":
            raise InfeasibleError(
                f"hard level {L.name!r} cannot hold given the levels above: {what} "
                f"(tol {self.tol:g}, solver {self.solver})", level=L.name)
        return ok

    def _report(self, L, x, rank, skipped, used_qp, feasible) -> LevelReport:
        residual = float(np.linalg.norm(L.A @ x - L.b)) if L.A.shape[0] else 0.0
        if L.C.shape[0]:
            g = L.C @ x - L.d
            slack = float(max(0.0, g.max()))
            active = int(np.count_nonzero(g >= -max(self.tol, 1e-9) * (1.0 + np.abs(L.d))))
        else:
            slack, active = 0.0, 0
        return LevelReport(L.name, residual, slack, rank, skipped, active, feasible, used_qp)


def _refine(M, r0, z, G, h, ftol):
    """Least-squares refinement of a level's QP answer on its active set: the QP works on the
    normal equations (MᵀM) with proximal iterations, accurate only to ~1e-6 in the task
    residual. With the active kept rows G_a z = h_a held exactly, min ‖M z − r0‖ is solved
    through Björck's augmented system [I M 0; Mᵀ −δI G_aᵀ; 0 G_a 0] (ρ, z, λ) = (r0, 0, h_a)
    (no squaring of cond(M); δ ~ 1e-14 keeps it regular when M is rank deficient). Kept
    when feasible and no worse (compiled: :func:`robodyn.control.wbc._hqp_kernels.refine`)."""
    from robodyn.control.wbc._hqp_kernels import refine

    try:
        zr, _ = refine(np.ascontiguousarray(M), np.ascontiguousarray(r0), np.ascontiguousarray(z),
                       np.ascontiguousarray(G), np.ascontiguousarray(h), float(ftol))
    except Exception:          # a singular augmented matrix: keep the QP's answer
        return z
    return zr


def solve_hierarchy(
    levels: Sequence[Level],
    n: int | None = None,
    *,
    solver: str = "daqp",
    tol: float = 1e-8,
    regularization: float = 1e-10,
    on_infeasible: str = "raise",
) -> HQPResult:
    """Solve a strict hierarchy of least-squares / inequality levels (highest first).

    n (the number of variables) defaults to the width of the first level's A or C. tol
    decides ranks (relative to each level's largest row) and whether a hard level holds;
    regularization is the Tikhonov term of each level's QP. ``on_infeasible="raise"``
    raises InfeasibleError(level=name) when a hard level fails, ``"report"`` marks it
    ``feasible=False`` and goes on.

    >>> eom = Level(A=[[1.0, -1.0, 0.0]], b=[0.0], name="eom", hard=True)
    >>> lim = Level(C=[[0.0, 1.0, 0.0]], d=[0.5], name="limit", hard=True)
    >>> task = Level(A=[[1.0, 0.0, 0.0]], b=[2.0], name="task")
    >>> res = solve_hierarchy([eom, lim, task])
    >>> res.x.round(6) + 0.0, round(res.report("task").residual, 6)
    (array([0.5, 0.5, 0. ]), 1.5)
    """
    if on_infeasible not in ON_INFEASIBLE:
        raise InputError(f"on_infeasible must be one of {ON_INFEASIBLE}, got {on_infeasible!r}")
    check_solver(solver)
    if n is None:
        n = _width(levels)
        if n is None:
            raise InputError("cannot infer n: no level has A or C; pass n")
    return HierarchicalQP(n, solver=solver, tol=tol, regularization=regularization,
                          on_infeasible=on_infeasible).solve(levels)
