"""One interface to the dense QP solvers used by whole-body control.

    min_x ½ xᵀ H x + fᵀ x   s.t.   A_eq x = b_eq,   G x ≤ h

Each solver is called through its own Python API (DAQP, quadprog, ProxQP), not through
``qpsolvers`` (about 50 µs of overhead per call). DAQP is the default: on WBC-sized
problems it is the fastest and exact (an active-set method). H must be symmetric positive
semi-definite; a singular H gets a tiny proximal term (DAQP's automatic one, ``1e-12·‖H‖``
on the diagonal for quadprog). The answer is checked for feasibility before it is returned:
an infeasible problem raises :class:`~robodyn.errors.InfeasibleError`, any other failure
:class:`~robodyn.errors.ConvergenceError`, never a silent wrong x.

>>> import numpy as np
>>> res = solve_qp(np.eye(2), [-1.0, -1.0], G=[[1.0, 1.0]], h=[1.0])   # closest point to (1, 1)
>>> res.x, res.status
(array([0.5, 0.5]), 'optimal')
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass
from functools import cache

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike

from robodyn.errors import (
    ConvergenceError,
    InfeasibleError,
    InputError,
    NonFiniteError,
    ShapeError,
)

__all__ = ["SOLVERS", "QPResult", "available_solvers", "solve_qp"]

#: Every solver name :func:`solve_qp` knows, whether installed or not.
SOLVERS: tuple[str, ...] = ("daqp", "quadprog", "proxqp")
_MODULES = {"daqp": "daqp", "quadprog": "quadprog", "proxqp": "proxsuite"}
_INF = 1e30  # DAQP's "no bound"


@dataclass(frozen=True)
class QPResult:
    """The solution of :func:`solve_qp`: x, the solver that found it, its iteration count
    (None where the solver does not say) and status (``"optimal"``)."""

    x: np.ndarray
    solver: str
    iterations: int | None
    status: str


@cache
def available_solvers() -> tuple[str, ...]:
    """The installed solvers among ``("daqp", "quadprog", "proxqp")``, in that order.

    >>> "daqp" in available_solvers()
    True
    """
    return tuple(s for s in SOLVERS if importlib.util.find_spec(_MODULES[s]) is not None)


def check_solver(solver: str) -> str:
    """Return ``solver`` if it is known and installed, else raise InputError naming the options."""
    if solver not in SOLVERS:
        raise InputError(f"unknown QP solver {solver!r}; choose one of {SOLVERS}")
    if solver not in available_solvers():
        raise InputError(
            f"QP solver {solver!r} is not installed (pip install {_MODULES[solver]}); "
            f"installed: {available_solvers()}"
        )
    return solver


def _matrix(name: str, M, n: int) -> np.ndarray:
    M = np.asarray(M, dtype=float)
    if M.ndim == 1 and M.size == n and n > 0:
        M = M[None, :]
    if M.ndim != 2 or M.shape[1] != n:
        raise ShapeError(f"{name} must have shape (m, {n}), got {M.shape}")
    if not np.isfinite(M).all():
        raise NonFiniteError(f"{name} contains NaN or infinity")
    return M


def _vector(name: str, v, m: int, of: str) -> np.ndarray:
    v = np.atleast_1d(np.asarray(v, dtype=float))
    if v.shape != (m,):
        raise ShapeError(f"{name} must have shape ({m},) to match {of}, got {v.shape}")
    if not np.isfinite(v).all():
        raise NonFiniteError(f"{name} contains NaN or infinity")
    return v


def _pair(names: tuple[str, str], M, v, n: int) -> tuple[np.ndarray, np.ndarray]:
    if (M is None) != (v is None):
        raise InputError(f"give both {names[0]} and {names[1]} or neither")
    if M is None:
        return np.zeros((0, n)), np.zeros(0)
    M = _matrix(names[0], M, n)
    return M, _vector(names[1], v, M.shape[0], f"{names[0]} {M.shape}")


def solve_qp(
    H: ArrayLike,
    f: ArrayLike,
    *,
    A_eq: ArrayLike | None = None,
    b_eq: ArrayLike | None = None,
    G: ArrayLike | None = None,
    h: ArrayLike | None = None,
    solver: str = "daqp",
    feasibility_tol: float = 1e-6,
) -> QPResult:
    """Solve min ½ xᵀHx + fᵀx s.t. A_eq x = b_eq, G x ≤ h with ``solver``.

    H (n, n) symmetric PSD, f (n,), A_eq (m, n), b_eq (m,), G (p, n), h (p,).
    ``feasibility_tol`` (relative to the scale of the rows) bounds the constraint violation
    accepted from the solver; a larger one raises ConvergenceError.

    Raises InfeasibleError when the constraints have no common point, ConvergenceError on
    any other solver failure, InputError / ShapeError / NonFiniteError on bad input.

    >>> solve_qp(np.eye(2), [0.0, 0.0], A_eq=[[1.0, 1.0]], b_eq=[2.0], solver="quadprog").x
    array([1., 1.])
    """
    check_solver(solver)
    H = np.asarray(H, dtype=float)
    if H.ndim != 2 or H.shape[0] != H.shape[1]:
        raise ShapeError(f"H must be a square matrix (n, n), got {H.shape}")
    n = H.shape[0]
    if not np.isfinite(H).all():
        raise NonFiniteError("H contains NaN or infinity")
    f = _vector("f", f, n, f"H {H.shape}")
    A_eq, b_eq = _pair(("A_eq", "b_eq"), A_eq, b_eq, n)
    G, h = _pair(("G", "h"), G, h, n)
    if not np.allclose(H, H.T, rtol=1e-10, atol=1e-12 * max(1.0, np.abs(H).max(initial=0.0))):
        raise InputError("H must be symmetric")
    H = 0.5 * (H + H.T)
    if n and np.linalg.eigvalsh(H)[0] < -1e-10 * max(1.0, np.abs(H).max()):
        raise InputError(f"H must be positive semi-definite (solver {solver})")
    x, iterations = _SOLVE[solver](H, f, A_eq, b_eq, G, h)
    if x.shape != (n,) or not np.isfinite(x).all():
        raise ConvergenceError(f"{solver} returned a non-finite or misshaped x")
    _check_feasible(solver, x, A_eq, b_eq, G, h, feasibility_tol)
    return QPResult(x=x, solver=solver, iterations=iterations, status="optimal")


def _check_feasible(solver, x, A_eq, b_eq, G, h, tol) -> None:
    if A_eq.shape[0]:
        r = np.abs(A_eq @ x - b_eq)
        scale = 1.0 + np.abs(b_eq) + np.abs(A_eq) @ np.abs(x)
        if (r > tol * scale).any():
            raise ConvergenceError(
                f"{solver} returned x violating A_eq x = b_eq by {r.max():.3g}"
            )
    if G.shape[0]:
        r = G @ x - h
        scale = 1.0 + np.abs(h) + np.abs(G) @ np.abs(x)
        if (r > tol * scale).any():
            raise ConvergenceError(f"{solver} returned x violating G x ≤ h by {r.max():.3g}")


_DAQP_STATUS = {
    -1: "infeasible",
    -2: "cycling",
    -3: "unbounded",
    -4: "iteration limit",
    -5: "non-convex (H not PSD?)",
    -6: "overdetermined initial active set",
}


def _daqp(H, f, A_eq, b_eq, G, h):
    import daqp

    m, p = A_eq.shape[0], G.shape[0]
    A = np.ascontiguousarray(np.concatenate((A_eq, G)))
    bu = np.concatenate((b_eq, h))
    bl = np.concatenate((b_eq, np.full(p, -_INF)))
    sense = np.zeros(m + p, dtype=np.int32)
    sense[:m] = 5
    x, _, flag, info = daqp.solve(np.ascontiguousarray(H), f, A, bu, bl, sense)
    if flag == -6 and m:  # dependent equality rows: infeasible, or drop the redundant ones
        keep = _independent_rows(A_eq, b_eq)
        return _daqp(H, f, A_eq[keep], b_eq[keep], G, h)
    if flag == -1:
        raise InfeasibleError("daqp: the QP's constraints are infeasible")
    if flag == -3:
        raise ConvergenceError("daqp: the QP is unbounded below")
    if flag not in (1, 2):
        raise ConvergenceError(f"daqp failed: exit flag {flag} ({_DAQP_STATUS.get(flag, '?')})")
    return np.asarray(x, dtype=float), int(info["iterations"])


def _independent_rows(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Indices of independent rows of A x = b; InfeasibleError if the system is inconsistent."""
    x, *_ = np.linalg.lstsq(A, b, rcond=None)
    if np.abs(A @ x - b).max() > 1e-9 * (1.0 + np.abs(b).max()):
        raise InfeasibleError("daqp: the equality constraints A_eq x = b_eq are inconsistent")
    _, R, piv = scipy.linalg.qr(A.T, mode="economic", pivoting=True)
    d = np.abs(R.diagonal())
    return np.sort(piv[: np.count_nonzero(d > 1e-10 * max(1.0, d.max(initial=0.0)))])


def _quadprog(H, f, A_eq, b_eq, G, h):
    import quadprog

    n = H.shape[0]
    # quadprog: min ½xᵀGx − aᵀx s.t. Cᵀx ≥ b, the first meq rows as equalities
    C = np.concatenate((A_eq, -G)).T
    b = np.concatenate((b_eq, -h))
    if C.shape[1] == 0:  # quadprog needs at least one row: 0 ≥ −1
        C, b = np.zeros((n, 1)), -np.ones(1)
    scale = max(1.0, np.abs(H).max(initial=0.0))
    # (nearly) singular H: proximal-point iterations, exact at convergence
    rho = 1e-4 * scale if np.linalg.eigvalsh(H)[0] < 1e-8 * scale else 0.0
    Hr = H + rho * np.eye(n)
    x, iterations = np.zeros(n), 0
    for _ in range(200 if rho else 1):
        try:
            out = quadprog.solve_qp(Hr, -(f - rho * x), C, b, A_eq.shape[0])
        except ValueError as e:
            msg = str(e)
            if "inconsistent" in msg:
                raise InfeasibleError(
                    f"quadprog: the QP's constraints are infeasible ({msg})") from e
            raise ConvergenceError(f"quadprog failed: {msg}") from e
        step = np.abs(out[0] - x).max()
        x, iterations = np.asarray(out[0], dtype=float), iterations + int(out[3][0])
        if not rho or step <= 1e-11 * (1.0 + np.abs(x).max()):
            break
    else:
        raise ConvergenceError("quadprog: proximal iterations did not converge (unbounded QP?)")
    return x, iterations


def _proxqp(H, f, A_eq, b_eq, G, h):
    from proxsuite import proxqp

    p = G.shape[0]
    for pre in (True, False):  # the preconditioner sometimes misleads it into "infeasible"
        r = proxqp.dense.solve(H, f, A_eq, b_eq, G, np.full(p, -1e20), h, eps_abs=1e-9,
                               max_iter=10_000, compute_preconditioner=pre)
        if r.info.status == proxqp.PROXQP_SOLVED:
            break
    status = r.info.status
    if status == proxqp.PROXQP_PRIMAL_INFEASIBLE:
        raise InfeasibleError("proxqp: the QP's constraints are infeasible (proxqp's verdict)")
    if status == proxqp.PROXQP_DUAL_INFEASIBLE:
        raise ConvergenceError("proxqp: the QP is unbounded below (dual infeasible)")
    if status != proxqp.PROXQP_SOLVED:
        raise ConvergenceError(f"proxqp failed: {status}")
    return np.array(r.x, dtype=float), int(r.info.iter)


_SOLVE = {"daqp": _daqp, "quadprog": _quadprog, "proxqp": _proxqp}
