"""solve_qp: every installed solver against the KKT conditions and a brute-force active-set
enumeration; infeasible problems raise; bad input raises."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from robodyn.control.wbc.qp import SOLVERS, available_solvers, solve_qp
from robodyn.errors import ConvergenceError, InfeasibleError, InputError, NonFiniteError, ShapeError

SOLVERS_HERE = available_solvers()


def random_qp(rng, n, m, p, psd=False):
    """A feasible QP: constraints built around a random point x0."""
    R = rng.standard_normal((n if not psd else max(1, n - 2), n))
    H = R.T @ R + (0.0 if psd else 0.1) * np.eye(n)
    f = rng.standard_normal(n)
    x0 = rng.standard_normal(n)
    A = rng.standard_normal((m, n))
    G = rng.standard_normal((p, n))
    h = G @ x0 + rng.uniform(0.0, 1.0, p)
    if psd:  # keep it bounded: a box around x0
        G = np.concatenate((G, np.eye(n), -np.eye(n)))
        h = np.concatenate((h, x0 + 2.0, -x0 + 2.0))
    return H, f, A, A @ x0, G, h


def kkt_violation(H, f, A, b, G, h, x, active_tol=1e-7):
    """Largest KKT violation at x: multipliers from the active rows by least squares."""
    act = G @ x - h >= -active_tol * (1 + np.abs(h))
    K = np.concatenate((A, G[act])).T
    lam, *_ = np.linalg.lstsq(K, -(H @ x + f), rcond=None)
    mu = lam[A.shape[0]:]
    scale = 1.0 + np.abs(H @ x).max() + np.abs(f).max()
    return max(
        np.abs(K @ lam + H @ x + f).max() / scale,  # stationarity
        np.abs(A @ x - b).max(initial=0.0) / (1 + np.abs(b).max(initial=0.0)),  # primal
        max(0.0, (G @ x - h).max(initial=0.0)) / (1 + np.abs(h).max(initial=0.0)),
        max(0.0, -mu.min(initial=0.0)) / scale,  # dual feasibility
    )


@pytest.mark.parametrize("solver", SOLVERS_HERE)
def test_random_qps_satisfy_kkt(solver):
    rng = np.random.default_rng(0)
    tol, act = (1e-6, 1e-7) if solver != "proxqp" else (1e-5, 1e-5)  # ProxQP: less exact
    false_infeasible = 0
    for _ in range(60):
        n = int(rng.integers(2, 12))
        m, p = int(rng.integers(0, n)), int(rng.integers(0, 2 * n))
        H, f, A, b, G, h = random_qp(rng, n, m, p, psd=bool(rng.random() < 0.3))
        try:
            res = solve_qp(H, f, A_eq=A, b_eq=b, G=G, h=h, solver=solver)
        except InfeasibleError:  # ProxQP calls a few feasible QPs infeasible: a raise, not x
            assert solver == "proxqp"
            false_infeasible += 1
            continue
        assert res.solver == solver and res.status == "optimal"
        assert kkt_violation(H, f, A, b, G, h, res.x, act) < tol
    assert false_infeasible <= 3


def brute_force(H, f, A, b, G, h):
    """min over every active set of the equality-constrained QP, keeping feasible points."""
    best, best_x = np.inf, None
    n = H.shape[0]
    for k in range(G.shape[0] + 1):
        for act in itertools.combinations(range(G.shape[0]), k):
            E = np.concatenate((A, G[list(act)]))
            e = np.concatenate((b, h[list(act)]))
            K = np.block([[H, E.T], [E, np.zeros((E.shape[0], E.shape[0]))]])
            try:
                sol = np.linalg.solve(K, np.concatenate((-f, e)))
            except np.linalg.LinAlgError:
                continue
            x = sol[:n]
            if (G @ x <= h + 1e-9).all() and np.allclose(E @ x, e, atol=1e-9):
                val = 0.5 * x @ H @ x + f @ x
                if val < best - 1e-12:
                    best, best_x = val, x
    return best_x


@pytest.mark.parametrize("solver", SOLVERS_HERE)
def test_tiny_qps_match_brute_force(solver):
    rng = np.random.default_rng(1)
    for _ in range(30):
        H, f, A, b, G, h = random_qp(rng, 3, int(rng.integers(0, 2)), int(rng.integers(1, 6)))
        x_ref = brute_force(H, f, A, b, G, h)
        x = solve_qp(H, f, A_eq=A, b_eq=b, G=G, h=h, solver=solver).x
        np.testing.assert_allclose(x, x_ref, atol=1e-6 if solver != "proxqp" else 1e-5)


INFEASIBLE = {
    "bounds": dict(G=[[1.0, 0.0], [-1.0, 0.0]], h=[-1.0, -1.0]),  # x0 ≤ −1 and x0 ≥ 1
    "equalities": dict(A_eq=[[1.0, 1.0], [1.0, 1.0]], b_eq=[1.0, 2.0]),
    "mixed": dict(A_eq=[[1.0, 0.0]], b_eq=[2.0], G=[[1.0, 1.0], [0.0, -1.0]], h=[1.0, 0.0]),
}


@pytest.mark.parametrize("solver", SOLVERS_HERE)
@pytest.mark.parametrize("case", INFEASIBLE)
def test_infeasible_qps_raise(solver, case):
    with pytest.raises(InfeasibleError, match=solver):
        solve_qp(np.eye(2), [0.3, -0.2], solver=solver, **INFEASIBLE[case])


def test_available_solvers_and_unknown_names():
    assert set(SOLVERS_HERE) <= set(SOLVERS) and "daqp" in SOLVERS_HERE
    with pytest.raises(InputError, match="unknown QP solver 'osqp'"):
        solve_qp(np.eye(2), np.zeros(2), solver="osqp")


def test_bad_input_raises():
    with pytest.raises(ShapeError, match="H"):
        solve_qp(np.ones((2, 3)), np.zeros(2))
    with pytest.raises(ShapeError, match="f"):
        solve_qp(np.eye(2), np.zeros(3))
    with pytest.raises(ShapeError, match="G"):
        solve_qp(np.eye(2), np.zeros(2), G=np.ones((1, 3)), h=[0.0])
    with pytest.raises(ShapeError, match="b_eq"):
        solve_qp(np.eye(2), np.zeros(2), A_eq=np.ones((2, 2)), b_eq=[0.0])
    with pytest.raises(NonFiniteError, match="H"):
        solve_qp(np.array([[np.nan, 0.0], [0.0, 1.0]]), np.zeros(2))
    with pytest.raises(NonFiniteError, match="h"):
        solve_qp(np.eye(2), np.zeros(2), G=np.eye(2), h=[np.inf, 0.0])
    with pytest.raises(InputError, match="both G and h"):
        solve_qp(np.eye(2), np.zeros(2), G=np.eye(2))
    with pytest.raises(InputError, match="symmetric"):
        solve_qp(np.array([[1.0, 1.0], [0.0, 1.0]]), np.zeros(2))


@pytest.mark.parametrize("solver", SOLVERS_HERE)
def test_non_convex_or_unbounded_never_returns_silently(solver):
    with pytest.raises(InputError, match="positive semi-definite"):
        solve_qp(np.diag([1.0, -1.0]), np.zeros(2), G=[[1.0, 0.0]], h=[1.0], solver=solver)
    with pytest.raises(ConvergenceError):  # min x0 over x0 ≥ … unbounded below
        solve_qp(np.zeros((2, 2)), [1.0, 0.0], G=[[0.0, 1.0]], h=[1.0], solver=solver)
