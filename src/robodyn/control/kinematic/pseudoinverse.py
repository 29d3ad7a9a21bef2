"""Inverse differential kinematics: pseudo-inverses, null spaces, redundancy resolution.

The lecture's q̇ = J⁺ w* + N q̇₀ with N = I − J⁺ J. Every function takes leading batch
dimensions: J of shape (..., m, n) gives J⁺ of shape (..., n, m).

>>> import numpy as np
>>> J = np.array([[1.0, 0.0, 1.0], [0.0, 1.0, 0.0]])
>>> N = null_space_projector(J)
>>> bool(np.allclose(J @ N, 0.0))
True
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from robodyn._checks import as_array
from robodyn._typing import FloatArray
from robodyn.errors import InputError, ShapeError
from robodyn.model.model import Model

__all__ = [
    "adaptive_damped_pinv",
    "damped_pinv",
    "joint_limit_gradient",
    "manipulability",
    "manipulability_gradient",
    "null_space_projector",
    "pinv",
    "redundancy_resolution",
    "weighted_pinv",
]


def _mat(J: ArrayLike, name: str = "J") -> np.ndarray:
    return as_array(J, name, (None, None))


def _nonneg(x: float, name: str) -> float:
    x = float(x)
    if not (x >= 0.0 and np.isfinite(x)):
        raise InputError(f"{name} must be a finite number >= 0, got {x!r}")
    return x


def pinv(J: ArrayLike, rcond: float = 1e-10) -> FloatArray:
    """Moore–Penrose pseudo-inverse J⁺ (..., n, m) by SVD: J⁺ = V Σ⁺ Uᵀ.

    Singular values below ``rcond`` · σ_max count as zero; J⁺ w* minimizes ‖w* − J q̇‖
    and, among the minimizers, ‖q̇‖.

    >>> import numpy as np
    >>> pinv(np.array([[2.0, 0.0]]))
    array([[0.5],
           [0. ]])
    """
    return np.linalg.pinv(_mat(J), rcond=rcond)


def damped_pinv(J: ArrayLike, damping: float = 0.01) -> FloatArray:
    """Damped least-squares inverse J⁺_λ = Jᵀ (J Jᵀ + λ² I)⁻¹ = (Jᵀ J + λ² I)⁻¹ Jᵀ.

    The exercises' damped right (m ≤ n) / left (m > n) pseudo-inverse: both forms are the
    same matrix; the smaller of the two systems is solved. It minimizes
    ‖w* − J q̇‖² + λ² ‖q̇‖², stays bounded at singularities (‖J⁺_λ‖ ≤ 1 / (2λ)), and
    is the exact pseudo-inverse for λ = 0 when J has full rank.

    >>> import numpy as np
    >>> J = np.array([[1.0, 0.0], [0.0, 0.0]])          # singular
    >>> damped_pinv(J, 0.1)
    array([[0.99009901, 0.        ],
           [0.        , 0.        ]])
    """
    J = _mat(J)
    lam2 = _nonneg(damping, "damping") ** 2
    m, n = J.shape[-2:]
    Jt = np.swapaxes(J, -1, -2)
    if m <= n:  # right: Jᵀ (J Jᵀ + λ² I)⁻¹ = solve(J Jᵀ + λ² I, J)ᵀ
        return np.swapaxes(np.linalg.solve(J @ Jt + lam2 * np.eye(m), J), -1, -2)
    return np.linalg.solve(Jt @ J + lam2 * np.eye(n), Jt)


def adaptive_damped_pinv(J: ArrayLike, threshold: float = 0.05,
                         max_damping: float = 0.1) -> FloatArray:
    """Damped inverse with singular-value-adaptive damping: J⁺ = Σ σ_i / (σ_i² + λ_i²) v_i u_iᵀ.

    λ_i² = λ_max² (1 − (σ_i / ε)²) for σ_i < ε (``threshold``), else 0: directions far
    from singular are inverted exactly, damping grows smoothly to ``max_damping`` as a
    singular value goes to zero (the "selective damping" of Maciejewski and Klein,
    Chiaverini).

    >>> import numpy as np
    >>> J = np.diag([1.0, 1e-9])
    >>> adaptive_damped_pinv(J).round(6)           # exact in the regular direction
    array([[1., 0.],
           [0., 0.]])
    """
    J = _mat(J)
    eps = _nonneg(threshold, "threshold")
    lmax = _nonneg(max_damping, "max_damping")
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    lam2 = np.where(s < eps, lmax**2 * (1.0 - (s / eps) ** 2) if eps > 0 else 0.0, 0.0)
    den = s * s + lam2
    inv = np.divide(s, den, out=np.zeros_like(s), where=den > 0)
    return np.swapaxes(Vt, -1, -2) @ (inv[..., :, None] * np.swapaxes(U, -1, -2))


def weighted_pinv(J: ArrayLike, W: ArrayLike | None = None, task_weight: ArrayLike | None = None,
                  damping: float = 0.0) -> FloatArray:
    """Weighted pseudo-inverse J⁺_W = W⁻¹ Jᵀ (J W⁻¹ Jᵀ)⁻¹ (full row rank), in general
    W^-½ (T^½ J W^-½)⁺ T^½.

    q̇ = J⁺_W w* minimizes q̇ᵀ W q̇ among the (T-weighted least-squares) solutions of
    J q̇ = w*. ``W`` (n, n) is a symmetric positive definite joint-space weight
    (e.g. the mass matrix: the dynamically consistent inverse), ``task_weight`` T (m, m)
    weighs the task rows when J q̇ = w* has no exact solution; both default to I.
    ``damping`` λ: damped least squares in the weighted coordinates.

    >>> import numpy as np
    >>> J = np.array([[1.0, 1.0]])
    >>> weighted_pinv(J, np.diag([1.0, 3.0]))       # the cheaper joint moves more
    array([[0.75],
           [0.25]])
    """
    J = _mat(J)
    m, n = J.shape[-2:]
    if W is None:
        Wih = np.eye(n)
    else:
        W = as_array(W, "W", (n, n))
        w, V = np.linalg.eigh(W)
        if not (w > 0).all():
            raise InputError("W must be symmetric positive definite")
        Wih = (V * (1.0 / np.sqrt(w))[..., None, :]) @ np.swapaxes(V, -1, -2)
    if task_weight is None:
        Th = np.eye(m)
    else:
        T = as_array(task_weight, "task_weight", (m, m))
        t, V = np.linalg.eigh(T)
        if not (t >= 0).all():
            raise InputError("task_weight must be symmetric positive semi-definite")
        Th = (V * np.sqrt(t)[..., None, :]) @ np.swapaxes(V, -1, -2)
    Jt = Th @ J @ Wih
    inv = pinv(Jt) if damping == 0 else damped_pinv(Jt, damping)
    return Wih @ inv @ Th


def null_space_projector(J: ArrayLike, J_pinv: ArrayLike | None = None) -> FloatArray:
    """N = I − J⁺ J (..., n, n): projects q̇₀ onto motions that leave J q̇ unchanged.

    ``J_pinv``: a precomputed pseudo-inverse (default: the Moore–Penrose one). Only the
    exact pseudo-inverse gives an exact projector (J N = 0, N² = N); a damped one gives
    an approximate null space.

    >>> import numpy as np
    >>> null_space_projector(np.array([[1.0, 0.0]]))
    array([[0., 0.],
           [0., 1.]])
    """
    J = _mat(J)
    Jp = pinv(J) if J_pinv is None else as_array(J_pinv, "J_pinv", (J.shape[-1], J.shape[-2]))
    return np.eye(J.shape[-1]) - Jp @ J


def redundancy_resolution(J: ArrayLike, w: ArrayLike, dq0: ArrayLike,
                          damping: float = 0.0) -> FloatArray:
    """q̇ = J⁺ w* + N q̇₀, N = I − J⁺ J: the primary task J q̇ = w* and, in its null space,
    the secondary motion q̇₀ (e.g. :func:`joint_limit_gradient`,
    :func:`manipulability_gradient`). ``damping`` λ > 0 uses the damped inverse for
    J⁺ w* (N stays the exact projector, so q̇₀ never disturbs the primary task).

    >>> import numpy as np
    >>> J = np.array([[1.0, 1.0]])
    >>> redundancy_resolution(J, [1.0], [1.0, -1.0])      # J q̇ = 1 still holds
    array([ 1.5, -0.5])
    """
    J = _mat(J)
    m, n = J.shape[-2:]
    w = as_array(w, "w", (m,))
    dq0 = as_array(dq0, "dq0", (n,))
    Jp = pinv(J)
    Jd = Jp if damping == 0 else damped_pinv(J, damping)
    N = np.eye(n) - Jp @ J
    return (Jd @ w[..., None])[..., 0] + (N @ dq0[..., None])[..., 0]


def joint_limit_gradient(model: Model, q: ArrayLike, gain: float = 1.0) -> FloatArray:
    """q̇₀ = −k ∂H/∂q for H(q) = 1/(2n) Σ_i ((q_i − q̄_i) / (q_max,i − q_min,i))², the
    distance from the middle of the joint ranges (Liégeois). Joints without finite limits
    get 0. Shape (..., nv) for q (..., nq) (one-coordinate joints; floating bases give 0).

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.irb120()
    >>> g = joint_limit_gradient(m, m.upper * 0.9)
    >>> bool((g < 0).all())                    # pushes every joint back toward its middle
    True
    """
    q = as_array(q, "q", (model.nq,))
    out = np.zeros((*q.shape[:-1], model.nv))
    lo, hi = model.lower, model.upper
    idx = [(model.idx_q[i], model.idx_v[i]) for i, b in enumerate(model.bodies)
           if b.joint.nq == 1 and np.isfinite(lo[model.idx_q[i]])
           and np.isfinite(hi[model.idx_q[i]]) and hi[model.idx_q[i]] > lo[model.idx_q[i]]]
    if not idx:
        return out
    iq = np.array([a for a, _ in idx])
    iv = np.array([b for _, b in idx])
    rng = hi[iq] - lo[iq]
    out[..., iv] = -gain * (q[..., iq] - 0.5 * (hi[iq] + lo[iq])) / (len(idx) * rng**2)
    return out


def manipulability(J: ArrayLike) -> FloatArray:
    """Yoshikawa's manipulability w = √det(J Jᵀ) (...,): zero at singularities.

    >>> import numpy as np
    >>> float(manipulability(np.diag([2.0, 3.0])))
    6.0
    """
    J = _mat(J)
    d = np.linalg.det(J @ np.swapaxes(J, -1, -2))
    return np.sqrt(np.maximum(d, 0.0))


def manipulability_gradient(model: Model, q: ArrayLike, frame: str | int, rows: str = "pose",
                            gain: float = 1.0) -> FloatArray:
    """q̇₀ = k ∂w/∂q (nv,) for the manipulability w(q) = √det(J Jᵀ) of ``frame``.

    ∂w/∂q_k = w · tr((J Jᵀ)⁻¹ (∂J/∂q_k) Jᵀ), with the exact ∂J/∂q_k = J̇ along the unit
    velocity e_k (``rd.frame_jacobian_dot``; for a floating base the derivative is taken
    along the tangent direction e_k). ``rows``: "pose" (6 rows), "position" (J_P) or
    "orientation" (J_R). Zero where w = 0. Single q only.

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.irb120()
    >>> q = np.array([0.1, 0.3, -0.4, 0.2, 0.6, 0.0])
    >>> J = lambda q: rd.frame_jacobian(m, q, "ee")
    >>> g = manipulability_gradient(m, q, "ee")
    >>> bool(manipulability(J(q + 1e-3 * g)) > manipulability(J(q)))
    True
    """
    from robodyn.kinematics import frame_jacobian, frame_jacobian_dot

    q = as_array(q, "q", (model.nq,))
    if q.ndim != 1:
        raise ShapeError(f"q must have shape ({model.nq},), got {q.shape}")
    sel = {"pose": slice(0, 6), "position": slice(0, 3), "orientation": slice(3, 6)}
    if rows not in sel:
        raise InputError(f"rows must be one of {sorted(sel)}, got {rows!r}")
    r = sel[rows]
    J = frame_jacobian(model, q, frame)[r]
    dJ = frame_jacobian_dot(model, np.broadcast_to(q, (model.nv, model.nq)), np.eye(model.nv),
                            frame)[:, r]  # dJ[k] = ∂J/∂q_k
    A = J @ J.T
    w = float(np.sqrt(max(np.linalg.det(A), 0.0)))
    if w < 1e-14:
        return np.zeros(model.nv)
    X = np.linalg.solve(A, J)  # (J Jᵀ)⁻¹ J
    return gain * w * np.einsum("ij,kij->k", X, dJ)
