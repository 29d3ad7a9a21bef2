"""The hierarchical QP against a brute-force reference (full-space QPs with explicit
locking, quadprog), strict priority, skipped levels, hard levels and bad input."""

from __future__ import annotations

import numpy as np
import pytest

from robodyn.control.wbc.hqp import HierarchicalQP, Level, solve_hierarchy
from robodyn.control.wbc.qp import available_solvers
from robodyn.errors import InfeasibleError, InputError, NonFiniteError, ShapeError

pytest.importorskip("quadprog")
from _hqp_reference import reference_hierarchy

KINDS = ("eq", "eq", "ineq", "mixed", "rankdef", "dup", "zero", "redundant", "infeasible")


def random_level(rng, n, kind, higher):
    """One random level of a given kind (as a dict); ``higher``: the A's above it."""
    L: dict = {}
    if kind in ("eq", "mixed", "rankdef", "dup", "zero", "redundant"):
        m = int(rng.integers(1, n + 1))
        A = rng.standard_normal((m, n))
        if kind == "rankdef" and m > 1:
            A = rng.standard_normal((m, 1)) @ rng.standard_normal((1, n)) + (
                rng.standard_normal((m, m - 2)) @ rng.standard_normal((m - 2, n)) if m > 2 else 0
            )
        if kind == "dup":
            A = np.concatenate((A, A[:1]))
        if kind == "zero":
            A = np.concatenate((A, np.zeros((1, n))))
        if kind == "redundant" and higher:
            H = np.concatenate(higher)
            A = rng.standard_normal((int(rng.integers(1, 4)), H.shape[0])) @ H
        L["A"] = A
        L["b"] = rng.standard_normal(A.shape[0])
        if rng.random() < 0.3:
            L["weight"] = rng.uniform(0.2, 5.0, A.shape[0])
    if kind in ("ineq", "mixed", "infeasible"):
        p = int(rng.integers(1, 2 * n))
        C = rng.standard_normal((p, n))
        d = rng.uniform(-1.0, 1.0, p)
        if kind == "infeasible":  # c x ≤ d and −c x ≤ −d − 1 cannot both hold
            C = np.concatenate((C, -C[:1]))
            d = np.concatenate((d, [-d[0] - rng.uniform(0.5, 2.0)]))
        L["C"], L["d"] = C, d
    return L


def random_hierarchy(rng):
    n = int(rng.integers(2, 9))
    levels, higher = [], []
    for _ in range(int(rng.integers(1, 6))):
        L = random_level(rng, n, KINDS[int(rng.integers(len(KINDS)))], higher)
        if "A" in L:
            s = np.sqrt(np.broadcast_to(L.get("weight", 1.0), len(L["A"])))
            higher.append(L["A"] * s[:, None])
        levels.append(L)
    return n, levels


def to_levels(dicts):
    return [Level(**d, name=f"L{i}") for i, d in enumerate(dicts)]


def assert_matches_reference(res, ref, scale):
    for rep, (r_ref, s_ref) in zip(res.levels, ref):
        assert rep.residual == pytest.approx(r_ref, abs=2e-6 * scale), rep
        assert rep.slack == pytest.approx(s_ref, abs=2e-6 * scale), rep


@pytest.mark.parametrize("seed", range(8))
def test_random_hierarchies_match_reference(seed):
    rng = np.random.default_rng(seed)
    for _ in range(30):
        n, dicts = random_hierarchy(rng)
        res = solve_hierarchy(to_levels(dicts), n)
        _, ref = reference_hierarchy(dicts, n)
        assert_matches_reference(res, ref, 1.0 + np.abs(res.x).max())


@pytest.mark.parametrize("solver", [s for s in available_solvers() if s != "daqp"])
def test_other_solvers_match_reference(solver):
    rng = np.random.default_rng(99)
    for _ in range(25):
        n, dicts = random_hierarchy(rng)
        res = solve_hierarchy(to_levels(dicts), n, solver=solver)
        assert res.solver == solver
        _, ref = reference_hierarchy(dicts, n)
        assert_matches_reference(res, ref, 1e2 * (1.0 + np.abs(res.x).max()))


def test_strict_priority_lower_levels_never_hurt_higher():
    rng = np.random.default_rng(7)
    for _ in range(40):
        n, dicts = random_hierarchy(rng)
        full = solve_hierarchy(to_levels(dicts), n)
        for k in range(1, len(dicts)):
            part = solve_hierarchy(to_levels(dicts[:k]), n)
            for hi, lo in zip(part.levels, full.levels[:k]):
                assert lo.residual <= hi.residual + 1e-7 * (1 + hi.residual)
                assert lo.slack <= hi.slack + 1e-7 * (1 + hi.slack)


def test_equality_only_rank_and_nullspace_against_matrix_rank():
    rng = np.random.default_rng(3)
    for _ in range(40):
        n = int(rng.integers(2, 9))
        dicts = [random_level(rng, n, k, []) for k in rng.choice(["eq", "rankdef", "dup", "zero"],
                                                                   size=int(rng.integers(1, 5)))]
        res = solve_hierarchy(to_levels(dicts), n)
        ranks = [np.linalg.matrix_rank(np.concatenate([d["A"] for d in dicts[: k + 1]]))
                 for k in range(len(dicts))]
        added = np.diff([0, *ranks])
        assert [r.rank_added for r in res.levels] == list(added)
        assert res.nullspace_dim == n - ranks[-1]
        assert [r.skipped for r in res.levels] == [a == 0 for a in added]
        assert res.qp_calls == 0
        # the final x is the minimum-norm point of the remaining freedom: x ⊥ null(A)
        A = np.concatenate([d["A"] for d in dicts])
        _, s, Vt = np.linalg.svd(A)
        null = Vt[np.count_nonzero(s > 1e-9 * s[0]):]
        assert np.abs(null @ res.x).max(initial=0.0) < 1e-8 * (1 + np.abs(res.x).max())


def test_equality_levels_match_the_lecture_recursion():
    # x = Σ N_i x_i, x_i = (J_i N_i)⁺ (w_i − J_i Σ_{k<i} N_k x_k) (the summary's formula)
    rng = np.random.default_rng(11)
    n = 7
    tasks = [(rng.standard_normal((m, n)), rng.standard_normal(m)) for m in (2, 3, 4)]
    x, N = np.zeros(n), np.eye(n)
    for J, w in tasks:
        JN = J @ N
        x = x + np.linalg.pinv(JN, rcond=1e-10) @ (w - J @ x)
        N = N - np.linalg.pinv(JN, rcond=1e-10) @ JN
    res = solve_hierarchy([Level(A=J, b=w) for J, w in tasks])
    np.testing.assert_allclose(res.x, x, atol=1e-9)


def test_redundant_level_is_skipped():
    rng = np.random.default_rng(5)
    A1 = rng.standard_normal((3, 5))
    res = solve_hierarchy([Level(A=A1, b=np.ones(3)), Level(A=A1[:2] + A1[2], b=[1.0, 2.0])])
    assert res.levels[1].skipped and res.levels[1].rank_added == 0
    assert res.levels[0].rank_added == 3 and res.nullspace_dim == 2
    # everything fixed: an inequality level below has nothing left to move
    full = solve_hierarchy([Level(A=np.eye(3), b=[1.0, 2.0, 3.0]),
                            Level(C=[[1.0, 0.0, 0.0]], d=[0.0], name="ineq")])
    assert full.levels[1].skipped and full.levels[1].slack == pytest.approx(1.0)
    assert full.nullspace_dim == 0


def test_infeasible_inequality_level_reports_slack_and_hard_raises():
    # x0 ≤ 1 and x0 ≥ 2: the least-squares compromise of the slacks is x0 = 1.5
    soft = Level(C=[[1.0, 0.0], [-1.0, 0.0]], d=[1.0, -2.0], name="box")
    task = Level(A=[[1.0, 1.0]], b=[4.0], name="task")
    res = solve_hierarchy([soft, task])
    assert res.levels[0].slack == pytest.approx(0.5, abs=1e-8)
    assert res.x[0] == pytest.approx(1.5, abs=1e-8)
    assert res.levels[1].residual == pytest.approx(0.0, abs=1e-8)
    assert res.levels[0].active == 2
    hard = Level(C=soft.C, d=soft.d, name="box", hard=True)
    with pytest.raises(InfeasibleError) as e:
        solve_hierarchy([hard, task])
    assert e.value.level == "box" and "box" in str(e.value)
    rep = solve_hierarchy([hard, task], on_infeasible="report")
    assert not rep.levels[0].feasible and rep.levels[1].feasible


def test_hard_equality_level_conflicting_with_higher_raises():
    top = Level(A=[[1.0, 0.0]], b=[1.0], name="top")
    eom = Level(A=[[1.0, 0.0]], b=[2.0], name="eom", hard=True)
    with pytest.raises(InfeasibleError) as e:
        solve_hierarchy([top, eom])
    assert e.value.level == "eom"
    ok = solve_hierarchy([top, Level(A=[[1.0, 1.0]], b=[2.0], hard=True)])
    np.testing.assert_allclose(ok.x, [1.0, 1.0], atol=1e-12)


def test_reusable_solver_gives_the_same_answer_each_time():
    rng = np.random.default_rng(2)
    hqp = HierarchicalQP(6)
    for _ in range(10):
        _, dicts = random_hierarchy(np.random.default_rng(int(rng.integers(1 << 30))))
        n = np.asarray(dicts[0].get("A", dicts[0].get("C"))).shape[1]
        if n != 6:
            continue
        a = hqp.solve(to_levels(dicts))
        b = solve_hierarchy(to_levels(dicts), 6)
        np.testing.assert_array_equal(a.x, b.x)


def test_bad_input():
    good = Level(A=np.eye(3), b=np.zeros(3))
    with pytest.raises(ShapeError, match="level 'w'"):
        solve_hierarchy([good, Level(A=np.eye(2), b=np.zeros(2), name="w")])
    with pytest.raises(ShapeError):
        solve_hierarchy([Level(A=np.eye(3), b=np.zeros(2))])
    with pytest.raises(NonFiniteError, match="NaN"):
        solve_hierarchy([Level(A=[[np.nan, 0.0, 0.0]], b=[0.0])])
    with pytest.raises(NonFiniteError):
        solve_hierarchy([good, Level(C=np.eye(3), d=[0.0, np.inf, 0.0])])
    with pytest.raises(InputError, match="unknown QP solver 'osqp'"):
        solve_hierarchy([good], solver="osqp")
    with pytest.raises(InputError, match="on_infeasible"):
        solve_hierarchy([good], on_infeasible="ignore")
    with pytest.raises(InputError, match="weight"):
        solve_hierarchy([Level(A=np.eye(3), b=np.zeros(3), weight=-1.0)])
    with pytest.raises(ShapeError, match="weight"):
        solve_hierarchy([Level(A=np.eye(3), b=np.zeros(3), weight=[1.0, 2.0])])
    with pytest.raises(InputError, match="cannot infer n"):
        solve_hierarchy([Level()])
    with pytest.raises(InputError, match="Level"):
        solve_hierarchy([good, (np.eye(3), np.zeros(3))])
    with pytest.raises(InputError, match="b given without A"):
        solve_hierarchy([good, Level(b=[1.0])])
    with pytest.raises(InputError):
        HierarchicalQP(0)
