"""Multi-task control: equal priority by weighted stacking, strict priority by the
recursive null-space formula of the summary, at velocity or acceleration level.

Equal priority: x = J̄⁺ w̄ with the rows of all tasks stacked (each scaled by √weight).
Strict priority (task 1 highest):

    x = Σ_i N_i x_i,   x_i = (J_i N_i)⁺ (w_i* − J_i Σ_{k<i} N_k x_k),
    N_1 = I,  N_{i+1} = N_i − (J_i N_i)⁺ (J_i N_i)  (the null space of J_1 … J_i).

x is q̇ (rows J q̇ = w*) or q̈ (rows J q̈ = ẇ* − J̇ q̇); the algebra is the same.

>>> import numpy as np
>>> hi = (np.array([[1.0, 0.0]]), np.array([1.0]))
>>> lo = (np.array([[1.0, 1.0]]), np.array([0.0]))       # conflicts with hi
>>> strict_priority([hi, lo])                             # hi exact, lo as well as it can
array([ 1., -1.])
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from robodyn._typing import ArrayLike, FloatArray
from robodyn.control.kinematic.pseudoinverse import damped_pinv, pinv
from robodyn.control.kinematic.tasks import Task, TaskRows
from robodyn.errors import InputError, ShapeError
from robodyn.model.model import Model

__all__ = ["equal_priority", "solve_acceleration", "solve_velocity", "strict_priority"]


def _rows(r) -> TaskRows:
    if isinstance(r, TaskRows):
        return r
    if isinstance(r, tuple | list) and len(r) in (2, 3):
        A = np.atleast_2d(np.asarray(r[0], dtype=float))
        b = np.atleast_1d(np.asarray(r[1], dtype=float))
        w = np.ones(A.shape[0]) if len(r) == 2 else np.broadcast_to(
            np.asarray(r[2], dtype=float), (A.shape[0],))
        if A.ndim != 2 or b.shape != (A.shape[0],):
            raise ShapeError(f"task rows need A (m, n) and b (m,), got {A.shape} and {b.shape}")
        if not (np.isfinite(A).all() and np.isfinite(b).all()):
            raise InputError("task rows contain NaN or infinity")
        return TaskRows(A, b, w)
    raise InputError(f"expected TaskRows or an (A, b[, weight]) tuple, got {type(r).__name__}")


def _stack(rows: Sequence[TaskRows], n: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    rows = [_rows(r) for r in rows]
    if not rows:
        if n is None:
            raise InputError("no tasks given")
        return np.zeros((0, n)), np.zeros(0)
    n = rows[0].A.shape[1] if n is None else n
    for r in rows:
        if r.A.shape[1] != n:
            raise ShapeError(f"every task needs {n} columns, got {r.A.shape[1]}")
    s = [np.sqrt(r.weight) for r in rows]
    A = np.concatenate([si[:, None] * r.A for si, r in zip(s, rows)])
    b = np.concatenate([si * r.b for si, r in zip(s, rows)])
    return A, b


def _inv(A: np.ndarray, damping: float) -> np.ndarray:
    return pinv(A) if damping == 0 else damped_pinv(A, damping)


def equal_priority(rows: Sequence, damping: float = 0.0) -> FloatArray:
    """x = J̄⁺ w̄: the weighted least-squares solution of all tasks' rows at once.

    ``rows``: :class:`TaskRows` or (A, b[, weight]) tuples; row i is scaled by √weight_i,
    so x minimizes Σ weight_i (A_i x − b_i)² (and ‖x‖ among minimizers, or
    + λ² ‖x‖² with ``damping`` λ).

    >>> import numpy as np
    >>> equal_priority([(np.eye(2), [1.0, 0.0]), (np.array([[1.0, 1.0]]), [0.0])])
    array([ 0.66666667, -0.33333333])
    """
    A, b = _stack(rows)
    return _inv(A, damping) @ b


def strict_priority(levels: Sequence, damping: float = 0.0, rcond: float = 1e-10) -> FloatArray:
    """x = Σ N_i x_i with x_i = (J_i N_i)⁺ (w_i* − J_i x_{<i}) (the summary's recursion).

    ``levels``: highest priority first; each level is :class:`TaskRows`, an
    (A, b[, weight]) tuple, or a list of those (equal priority within the level).
    ``damping`` λ > 0 uses damped inverses for the x_i (the projectors N_i stay exact),
    which keeps a singular lower task from blowing up. Singular values of J_i N_i below
    ``rcond`` · max(1, max |J_i|) are treated as zero (an absolute cut-off, so that a
    level whose null space is used up contributes nothing).

    >>> import numpy as np
    >>> strict_priority([(np.array([[1.0, 0, 0]]), [1.0]), (np.eye(3), np.zeros(3))])
    array([1., 0., 0.])
    """
    if not levels:
        raise InputError("no tasks given")
    stacked = []
    for lev in levels:
        lev = [lev] if isinstance(lev, TaskRows) or (
            isinstance(lev, tuple) and len(lev) in (2, 3) and not isinstance(lev[0], TaskRows)
            and np.ndim(lev[0]) == 2) else list(lev)
        stacked.append(_stack(lev))
    n = stacked[0][0].shape[1]
    x = np.zeros(n)
    N = np.eye(n)
    for A, b in stacked:
        if A.shape[1] != n:
            raise ShapeError(f"every task needs {n} columns, got {A.shape[1]}")
        if A.shape[0] == 0:
            continue
        AN = A @ N
        APinv = _pinv_abs(AN, rcond * max(1.0, float(np.abs(A).max())))
        xi = (APinv if damping == 0 else damped_pinv(AN, damping)) @ (b - A @ x)
        x = x + N @ xi
        N = N - APinv @ AN
    return x


def _pinv_abs(M: np.ndarray, tol: float) -> np.ndarray:
    """Pseudo-inverse with an absolute cut-off: singular values ≤ tol count as zero (a
    relative one would invert the round-off left in J_i N_i when N_i is numerically 0)."""
    U, s, Vt = np.linalg.svd(M, full_matrices=False)
    inv = np.divide(1.0, s, out=np.zeros_like(s), where=s > tol)
    return (Vt.T * inv) @ U.T


def _levels(tasks, priority: str):
    if priority not in ("equal", "strict"):
        raise InputError(f"priority must be 'equal' or 'strict', got {priority!r}")
    if isinstance(tasks, Task):
        tasks = [tasks]
    tasks = list(tasks)
    if not tasks:
        raise InputError("no tasks given")
    if priority == "equal":
        flat = []
        for t in tasks:
            flat.extend(t if isinstance(t, list | tuple) else [t])
        return [flat]
    return [list(t) if isinstance(t, list | tuple) else [t] for t in tasks]


def solve_velocity(model: Model, q: ArrayLike, tasks: Sequence[Task | Sequence[Task]], *,
                   priority: str = "equal", damping: float = 0.0) -> FloatArray:
    """q̇ (nv,) for a list of :class:`Task` objects at velocity level (J q̇ = w_ref + K e).

    ``priority="equal"``: one weighted stack; ``"strict"``: the list is in priority order,
    an inner list is an equal-priority level.

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.irb120()
    >>> q = np.array([0.1, 0.3, -0.4, 0.2, 0.6, 0.0])
    >>> task = rd.PositionTask("ee", [0.45, 0.05, 0.55])
    >>> qd = rd.solve_velocity(m, q, [task, rd.PostureTask(q, weight=1e-4)], priority="strict")
    >>> bool(np.allclose(rd.frame_jacobian(m, q, "ee")[:3] @ qd, task.error(m, q)))
    True
    """
    levels = _levels(tasks, priority)
    rows = [[t.velocity(model, q) for t in lev] for lev in levels]
    if priority == "equal":
        return equal_priority(rows[0], damping)
    return strict_priority(rows, damping)


def solve_acceleration(model: Model, q: ArrayLike, v: ArrayLike,
                       tasks: Sequence[Task | Sequence[Task]], *, priority: str = "equal",
                       damping: float = 0.0) -> FloatArray:
    """q̈ (nv,) for tasks at acceleration level (J q̈ = ẇ* − J̇ q̇, ẇ* = ẇ_ref + K_p e +
    K_d (w_ref − J q̇)), with equal or strict priority as in :func:`solve_velocity`.

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.irb120()
    >>> q, v = np.array([0.1, 0.3, -0.4, 0.2, 0.6, 0.0]), np.full(6, 0.2)
    >>> task = rd.FramePoseTask("ee", rd.frame_pose(m, q, "ee"))
    >>> qdd = rd.solve_acceleration(m, q, v, [task])
    >>> rows = task.acceleration(m, q, v)
    >>> bool(np.allclose(rows.A @ qdd, rows.b))
    True
    """
    levels = _levels(tasks, priority)
    rows = [[t.acceleration(model, q, v) for t in lev] for lev in levels]
    if priority == "equal":
        return equal_priority(rows[0], damping)
    return strict_priority(rows, damping)
