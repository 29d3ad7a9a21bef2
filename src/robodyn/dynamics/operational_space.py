"""Operational-space (end-effector) dynamics and support-consistent inverse dynamics.

End-effector dynamics of the summary, for a task Jacobian J_e (m × nv):

    Λ ẇ_e + μ + p = F_e,        τ = J_eᵀ F_e
    Λ = (J_e M⁻¹ J_eᵀ)⁻¹,   μ = Λ J_e M⁻¹ b − Λ J̇_e q̇,   p = Λ J_e M⁻¹ g
    J̄ = M⁻¹ J_eᵀ Λ   (the dynamically consistent generalized inverse: J_e J̄ = I)

Computed with the Cholesky factor M = L Lᵀ and triangular solves, Y = L⁻¹ J_eᵀ,
so that J_e M⁻¹ J_eᵀ = Yᵀ Y is symmetric positive semi-definite by
construction; M⁻¹ is never formed. Where J_e loses rank Λ does not exist: it
raises :class:`~robodyn.errors.SingularityError` unless a ``damping`` λ is
given, Λ_λ = (J_e M⁻¹ J_eᵀ + λ² I)⁻¹ (finite everywhere, → Λ as λ → 0).

Support-consistent inverse dynamics (floating base, contacts J_c, N_c = I − J_c⁺ J_c,
S = [0 I] selecting the actuated joints): projecting
M u̇ + b + g + J_cᵀ F_c = Sᵀ τ onto the contact-consistent motions removes F_c,

    N_cᵀ (M u̇* + b + g) = N_cᵀ Sᵀ τ,
    τ* = (N_cᵀ Sᵀ)⁺ N_cᵀ (M u̇* + b + g) + 𝒩(N_cᵀ Sᵀ) τ0*

(τ0* chooses among the solutions: internal forces between the contacts).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from robodyn._checks import as_array
from robodyn._typing import ArrayLike, FloatArray
from robodyn.dynamics.composite_rigid_body import mass_matrix
from robodyn.dynamics.newton_euler import coriolis_centrifugal, gravity_forces
from robodyn.errors import InputError, ShapeError, SingularityError
from robodyn.kinematics import (
    contact_analysis,
    contact_jacobian,
    frame_acceleration_bias,
    frame_jacobian,
)
from robodyn.model.model import Model

__all__ = [
    "OperationalSpace",
    "SupportConsistentID",
    "dynamically_consistent_inverse",
    "operational_space_dynamics",
    "operational_space_inertia",
    "support_consistent_inverse_dynamics",
]

_ROWS = {"pose": slice(0, 6), "position": slice(0, 3), "rotation": slice(3, 6)}


@dataclass(frozen=True)
class OperationalSpace:
    """Λ (m, m), μ (m,), p (m,), J (m, nv), J̄ = M⁻¹ Jᵀ Λ (nv, m), J̇ q̇ (m,) of one state."""

    Lambda: np.ndarray
    mu: np.ndarray
    p: np.ndarray
    J: np.ndarray
    J_bar: np.ndarray
    Jdot_v: np.ndarray


def _chol(M: np.ndarray) -> np.ndarray:
    try:
        return np.linalg.cholesky(M)
    except np.linalg.LinAlgError:
        raise InputError("the mass matrix is not positive definite") from None


def _lambda_from(L: np.ndarray, J: np.ndarray, damping: float, rcond: float):
    """(Λ, X = M⁻¹ Jᵀ) from M's Cholesky factor L and J, via Y = L⁻¹ Jᵀ, A = Yᵀ Y."""
    from scipy.linalg import cho_factor, cho_solve, solve_triangular  # ≈ 0.2 s to import

    Y = solve_triangular(L, J.T, lower=True)
    A = Y.T @ Y                                                    # J M⁻¹ Jᵀ
    X = solve_triangular(L.T, Y, lower=False)                      # M⁻¹ Jᵀ
    m = A.shape[0]
    if damping > 0.0:
        A = A + damping**2 * np.eye(m)
    else:
        w = np.linalg.eigvalsh(A)
        if w[0] <= rcond * max(w[-1], np.finfo(float).tiny):
            raise SingularityError(
                f"J M⁻¹ Jᵀ is singular (eigenvalues {w[0]:.3g} … {w[-1]:.3g}): the task "
                f"Jacobian has lost rank; pass damping=λ > 0 for the damped Λ")
    c = cho_factor(A, lower=True)
    Lam = cho_solve(c, np.eye(m))
    return 0.5 * (Lam + Lam.T), X


def _check_damping(damping: float, rcond: float) -> tuple[float, float]:
    d, r = float(damping), float(rcond)
    if not (np.isfinite(d) and d >= 0.0):
        raise InputError(f"damping must be finite and non-negative, got {damping!r}")
    if not (np.isfinite(r) and 0.0 <= r < 1.0):
        raise InputError(f"rcond must be in [0, 1), got {rcond!r}")
    return d, r


def _task_jacobian(model: Model, q, frame, rows: str, reference: str):
    if rows not in _ROWS:
        raise InputError(f"rows must be one of {', '.join(_ROWS)}, got {rows!r}")
    return frame_jacobian(model, q, frame, reference)[..., _ROWS[rows], :]


def _single(q, model: Model) -> np.ndarray:
    q = as_array(q, "q", (model.nq,))
    if q.shape != (model.nq,):
        raise ShapeError(f"q must have shape ({model.nq},) (one state), got {q.shape}")
    return np.ascontiguousarray(q)


def operational_space_inertia(model: Model, q: ArrayLike, frame: str | int | None = None, *,
                              J: ArrayLike | None = None,
                              rows: str = "pose", reference: str = "world_aligned",
                              damping: float = 0.0, rcond: float = 1e-12) -> FloatArray:
    """Λ = (J M⁻¹ Jᵀ)⁻¹ (m, m): the end-effector inertia seen at ``frame``.

    J is ``frame``'s Jacobian (``rows``: "pose" 6 rows, "position" or "rotation"
    3 rows, in ``reference``), or an explicit task Jacobian ``J`` (m, nv).
    ``damping`` λ > 0 gives (J M⁻¹ Jᵀ + λ² I)⁻¹; without it a rank-deficient J
    (smallest eigenvalue of J M⁻¹ Jᵀ ≤ ``rcond`` × largest) raises
    :class:`SingularityError`. One state q (nq,).

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.irb120()
    >>> q = np.array([0.1, 0.3, -0.2, 0.4, 0.6, 0.1])
    >>> Lam = rd.operational_space_inertia(m, q, "ee")
    >>> J, M = rd.frame_jacobian(m, q, "ee"), rd.mass_matrix(m, q)
    >>> bool(np.allclose(Lam, np.linalg.inv(J @ np.linalg.inv(M) @ J.T)))
    True
    >>> rd.operational_space_inertia(m, np.zeros(6), "ee")     # q = 0: wrist singularity
    Traceback (most recent call last):
    ...
    robodyn.errors.SingularityError: J M⁻¹ Jᵀ is singular ...
    >>> bool(np.isfinite(rd.operational_space_inertia(m, np.zeros(6), "ee", damping=0.01)).all())
    True
    """
    q = _single(q, model)
    d, r = _check_damping(damping, rcond)
    J = _jacobian_arg(model, q, frame, J, rows, reference)
    Lam, _ = _lambda_from(_chol(mass_matrix(model, q)), J, d, r)
    return Lam


def _jacobian_arg(model, q, frame, J, rows, reference):
    if (frame is None) == (J is None):
        raise InputError("give either a frame or an explicit task Jacobian J, not both")
    if J is None:
        return _task_jacobian(model, q, frame, rows, reference)
    J = as_array(J, "J", (None, model.nv))
    if J.ndim != 2:
        raise ShapeError(f"J must have shape (m, {model.nv}), got {J.shape}")
    return J


def dynamically_consistent_inverse(M: ArrayLike, J: ArrayLike, damping: float = 0.0,
                                   rcond: float = 1e-12) -> FloatArray:
    """J̄ = M⁻¹ Jᵀ Λ (nv, m), Λ = (J M⁻¹ Jᵀ)⁻¹: J J̄ = I, and J̄ᵀ maps τ to the task force.

    From matrices M (nv, nv) and J (m, nv) directly.

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.irb120()
    >>> q = np.array([0.1, 0.3, -0.2, 0.4, 0.6, 0.1])
    >>> M, J = rd.mass_matrix(m, q), rd.frame_jacobian(m, q, "ee")[:3]
    >>> Jbar = rd.dynamically_consistent_inverse(M, J)
    >>> bool(np.allclose(J @ Jbar, np.eye(3)))
    True
    """
    M = as_array(M, "M", (None, None))
    J = as_array(J, "J", (None, None))
    if M.ndim != 2 or M.shape[0] != M.shape[1] or J.ndim != 2 or J.shape[1] != M.shape[0]:
        raise ShapeError(f"need M (nv, nv) and J (m, nv), got {M.shape} and {J.shape}")
    d, r = _check_damping(damping, rcond)
    Lam, X = _lambda_from(_chol(M), J, d, r)
    return X @ Lam


def operational_space_dynamics(model: Model, q: ArrayLike, v: ArrayLike, frame: str | int, *,
                               rows: str = "pose",
                               reference: str = "world_aligned", damping: float = 0.0,
                               rcond: float = 1e-12) -> OperationalSpace:
    """Λ, μ, p (and J, J̄, J̇ q̇) of ``frame`` at one state: Λ ẇ_e + μ + p = F_e.

        Λ = (J M⁻¹ Jᵀ)⁻¹,   μ = Λ J M⁻¹ b − Λ J̇ q̇,   p = Λ J M⁻¹ g,   J̄ = M⁻¹ Jᵀ Λ

    With ``damping`` λ, Λ is the damped (J M⁻¹ Jᵀ + λ² I)⁻¹. ``rows`` and
    ``reference`` as in :func:`operational_space_inertia`.

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.irb120()
    >>> q, v = np.array([0.1, 0.3, -0.2, 0.4, 0.6, 0.1]), np.linspace(-1, 1, 6)
    >>> osd = rd.operational_space_dynamics(m, q, v, "ee")
    >>> # the joint-space dynamics mapped to the task: J̄ᵀ(M q̈ + b + g) = Λ(J q̈ + J̇ q̇) + μ + p
    >>> qdd = np.ones(6)
    >>> tau = rd.rnea(m, q, v, qdd)
    >>> wdot = osd.J @ qdd + osd.Jdot_v
    >>> bool(np.allclose(osd.J_bar.T @ tau, osd.Lambda @ wdot + osd.mu + osd.p))
    True
    """
    q = _single(q, model)
    v = as_array(v, "v", (model.nv,))
    if v.shape != (model.nv,):
        raise ShapeError(f"v must have shape ({model.nv},) (one state), got {v.shape}")
    v = np.ascontiguousarray(v)
    d, r = _check_damping(damping, rcond)
    J = _task_jacobian(model, q, frame, rows, reference)
    Jdv = frame_acceleration_bias(model, q, v, frame, reference)[_ROWS[rows]]
    L = _chol(mass_matrix(model, q))
    Lam, X = _lambda_from(L, J, d, r)
    b = coriolis_centrifugal(model, q, v)
    g = gravity_forces(model, q)
    # J M⁻¹ b = Xᵀ b (X = M⁻¹ Jᵀ, M symmetric)
    mu = Lam @ (X.T @ b) - Lam @ Jdv
    p = Lam @ (X.T @ g)
    return OperationalSpace(Lam, mu, p, J, X @ Lam, Jdv)


# -- support-consistent inverse dynamics ---------------------------------------------------

@dataclass(frozen=True)
class SupportConsistentID:
    """Result of :func:`support_consistent_inverse_dynamics` (one state).

    ``tau`` (na,) the actuator torques τ*; ``contact_forces`` (rows,) the
    contact forces on the robot (world frame, as in ``constrained``), F_c with
    M u̇* + b + g = Sᵀ τ* + J_cᵀ F_c in the least-squares sense (exact when u̇* is
    contact-consistent; the summary's F_c on the left-hand side is −F_c);
    ``nullspace`` (na, na) the projector 𝒩(N_cᵀ Sᵀ) that τ0* went through;
    ``N_c`` (nv, nv); ``S`` (na, nv); ``residual``
    max |N_cᵀ (M u̇* + b + g − Sᵀ τ*)| (0 unless the actuators cannot reach
    every contact-consistent motion).
    """

    tau: np.ndarray
    contact_forces: np.ndarray
    nullspace: np.ndarray
    N_c: np.ndarray
    S: np.ndarray
    residual: float


def _selection(model: Model, actuated) -> np.ndarray:
    nv = model.nv
    if actuated is None:
        cols = list(range(6, nv)) if model.floating_base else list(range(nv))
    else:
        cols = []
        for a in actuated:
            if isinstance(a, str):
                sl = model.v_slice(a)
                cols.extend(range(sl.start, sl.stop))
            else:
                if not 0 <= int(a) < nv:
                    raise InputError(f"actuated dof index {a} out of range [0, {nv})")
                cols.append(int(a))
    S = np.zeros((len(cols), nv))
    S[np.arange(len(cols)), cols] = 1.0
    return S


def support_consistent_inverse_dynamics(model: Model, q: ArrayLike, v: ArrayLike,
                                        qdd_des: ArrayLike,
                                        contact_frames: Sequence[str | int], *,
                                        tau0: ArrayLike | None = None,
                                        actuated: Sequence[str | int] | None = None,
                                        rows: str = "position",
                                        rcond: float = 1e-10) -> SupportConsistentID:
    """τ* = (N_cᵀ Sᵀ)⁺ N_cᵀ (M u̇* + b + g) + 𝒩(N_cᵀ Sᵀ) τ0*, for contacts at ``contact_frames``.

    N_c = I − J_c⁺ J_c is the support null space of the stacked contact Jacobian
    (``rows`` "position": point contacts, or "pose"); S selects the actuated
    dofs (default: all but the floating base's six; or ``actuated``, joint
    names or dof indices). ``tau0`` (na,) picks a solution in the null space
    (default 0: the minimum-norm τ*). One state.

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.anymal_c()
    >>> feet = ["LF_FOOT", "RF_FOOT", "LH_FOOT", "RH_FOOT"]
    >>> q, u = m.neutral(), np.zeros(m.nv)
    >>> q[2] = 0.6
    >>> res = rd.support_consistent_inverse_dynamics(m, q, u, np.zeros(m.nv), feet)
    >>> res.tau.shape, res.residual < 1e-9
    ((12,), True)
    >>> bool(np.isclose(res.contact_forces[2::3].sum(), 9.81 * m.total_mass))  # feet carry weight
    True
    """
    q = _single(q, model)
    v = as_array(v, "v", (model.nv,))
    a = as_array(qdd_des, "qdd_des", (model.nv,))
    if v.shape != (model.nv,) or a.shape != (model.nv,):
        raise ShapeError(f"v and qdd_des must have shape ({model.nv},) (one state), "
                         f"got {v.shape} and {a.shape}")
    if isinstance(contact_frames, str | int):
        contact_frames = [contact_frames]
    if not len(contact_frames):
        raise InputError("contact_frames is empty: give at least one contact frame")
    S = _selection(model, actuated)
    na = S.shape[0]
    ca = contact_analysis(model, q, list(contact_frames), rows=rows)
    Nc = ca.N_c
    M = mass_matrix(model, q)
    h = M @ a + coriolis_centrifugal(model, q, np.ascontiguousarray(v)) + gravity_forces(model, q)
    A = Nc.T @ S.T                                               # N_cᵀ Sᵀ (nv, na)
    A_pinv = np.linalg.pinv(A, rcond=rcond)
    P = np.eye(na) - A_pinv @ A                                  # 𝒩(N_cᵀ Sᵀ)
    tau = A_pinv @ (Nc.T @ h)
    if tau0 is not None:
        t0 = as_array(tau0, "tau0", (na,))
        if t0.shape != (na,):
            raise ShapeError(f"tau0 must have shape ({na},), got {t0.shape}")
        tau = tau + P @ t0
    residual = float(np.abs(Nc.T @ (h - S.T @ tau)).max())
    Jc = contact_jacobian(model, q, list(contact_frames), rows)
    Fc = np.linalg.lstsq(Jc.T, h - S.T @ tau, rcond=None)[0]
    return SupportConsistentID(tau, Fc, P, Nc, S, residual)
