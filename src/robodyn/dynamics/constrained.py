"""Contact-constrained dynamics: the KKT forward dynamics, the impact map, the projector.

Contacts i at frames C_i hold still (sticking point contacts): J_c u = 0 and
J_c u̇ + J̇_c u = 0, with J_c the stacked translational Jacobians (rows picked
by ``axes``, world coordinates). The equations of motion with contact forces
F_c (world frame, on the robot) form the KKT system

    [ M   −J_cᵀ ] [ u̇  ]   [ τ − D u − b − g + Σ J_iᵀ F_ext,i ]
    [ J_c   0   ] [ F_c ] = [ −J̇_c u − k_d J_c u − k_p φ       ]

where φ = r_C − r_C* is the contact points' drift from their anchors and
(k_p, k_d) = (ω², 2ζω) the Baumgarte gains. It is solved through the Schur
complement: u̇₀ = ABA(τ) (the unconstrained accelerations),
Λ⁻¹ = J_c M⁻¹ J_cᵀ, F_c = Λ (γ − J_c u̇₀), u̇ = u̇₀ + M⁻¹ J_cᵀ F_c.

At an impact (perfectly inelastic, sticking) the velocity jumps by the
projection u⁺ = P_c u⁻, P_c = I − M⁻¹ J_cᵀ (J_c M⁻¹ J_cᵀ)⁻¹ J_c, with the
impulse Λ J_c u⁻ · (−1). Rows of J_c that are identically zero (a planar
robot's out-of-plane rows) are dropped; a rank-deficient Λ⁻¹ is solved in
the least-squares sense (minimum-norm forces).

>>> import numpy as np
>>> import robodyn as rd
>>> m = rd.models.planar_legged()
>>> q = np.array(rd.models.PLANAR_LEGGED_START)
>>> a, F = constrained_forward_dynamics(m, q, np.zeros(10), np.zeros(10),
...                                     ["foot_hind", "foot_front"], axes="xz")
>>> J = rd.contact_jacobian(m, q, ["foot_hind", "foot_front"])[[0, 2, 3, 5]]
>>> bool(np.allclose(J @ a, 0.0, atol=1e-9)), F.shape
(True, (2, 2))
"""

from __future__ import annotations

import numpy as np

from robodyn._typing import ArrayLike, FloatArray, FrameRefs
from robodyn.dynamics.articulated_body import aba
from robodyn.dynamics.composite_rigid_body import inverse_mass_matrix
from robodyn.errors import InputError, ShapeError
from robodyn.kinematics.jacobians import frame_acceleration_bias, frame_jacobian
from robodyn.model.model import Model

__all__ = [
    "constrained_forward_dynamics",
    "constraint_projector",
    "contact_kinematics",
    "impact_map",
]

_AXES = {"x": 0, "y": 1, "z": 2}


def _axes(axes: str) -> list[int]:
    try:
        idx = [_AXES[c] for c in axes.lower()]
    except (KeyError, AttributeError):
        raise InputError(f"axes must be a string of x, y, z (e.g. 'xyz', 'xz'), "
                         f"got {axes!r}") from None
    if not idx or len(set(idx)) != len(idx):
        raise InputError(f"axes must name distinct axes among x, y, z, got {axes!r}")
    return idx


def _frames(frames) -> list:
    if isinstance(frames, str | int | np.integer):
        return [frames]
    frames = list(frames)
    if not frames:
        raise InputError("contact_frames must name at least one frame")
    return frames


def _single(model: Model, q, v, name: str = "v"):
    q = np.asarray(q, dtype=float)
    v = np.asarray(v, dtype=float)
    if q.shape != (model.nq,) or v.shape != (model.nv,):
        raise ShapeError(f"q and {name} must have shapes ({model.nq},) and ({model.nv},) "
                         f"(one state), got {q.shape} and {v.shape}")
    return q, v


def contact_kinematics(model: Model, q: ArrayLike, v: ArrayLike, contact_frames: FrameRefs,
                       axes: str = "xyz") -> tuple[FloatArray, FloatArray, FloatArray]:
    """(J_c (m, nv), J̇_c u (m,), r_C (n_c, 3)): the stacked rows ``axes`` of the contact
    points' world-aligned Jacobians, their acceleration bias and their positions.

    >>> import numpy as np, robodyn as rd
    >>> m = rd.models.pendulum()
    >>> J, Jdv, r = contact_kinematics(m, [0.0], [2.0], ["tip"], axes="xz")
    >>> J.round(6).tolist(), Jdv.round(6).tolist()     # tip at (0, 0, −1), v = (−2, 0), a = ω² up
    ([[-1.0], [0.0]], [0.0, 4.0])
    """
    q, v = _single(model, q, v)
    rows = _axes(axes)
    frames = _frames(contact_frames)
    from robodyn.kinematics.forward import frame_pose

    J = np.empty((len(frames) * len(rows), model.nv))
    Jdv = np.empty(len(frames) * len(rows))
    r = np.empty((len(frames), 3))
    k = len(rows)
    for i, f in enumerate(frames):
        J[i * k : (i + 1) * k] = frame_jacobian(model, q, f)[rows]
        Jdv[i * k : (i + 1) * k] = frame_acceleration_bias(model, q, v, f)[rows]
        r[i] = frame_pose(model, q, f)[:3, 3]
    return J, Jdv, r


def _solve_psd(L: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """L x = rhs for a symmetric positive semi-definite L (least squares when singular)."""
    try:
        c = np.linalg.cholesky(L)
        d = np.diag(c)
        if d.min() > 1e-9 * d.max():
            y = np.linalg.solve(c, rhs)
            return np.linalg.solve(c.T, y)
    except np.linalg.LinAlgError:
        pass
    return np.linalg.lstsq(L, rhs, rcond=1e-10)[0]


def _nonzero_rows(J: np.ndarray) -> np.ndarray:
    n = np.abs(J).max(axis=1)
    return n > 1e-12 * max(1.0, float(n.max(initial=0.0)))


def constrained_forward_dynamics(model: Model, q: ArrayLike, v: ArrayLike, tau: ArrayLike,
                                 contact_frames: FrameRefs,
                                 baumgarte: tuple[float, float] = (0.0, 0.0), *,
                                 anchors: ArrayLike | None = None, axes: str = "xyz",
                                 f_ext: ArrayLike | None = None,
                                 passive: bool = False, damping: bool | None = None,
                                 ) -> tuple[np.ndarray, np.ndarray]:
    """(u̇ (nv,), F_c (n_c, len(axes))): forward dynamics with the contact points held.

    Solves the KKT system of the module docstring for one state. ``baumgarte``
    = (k_p, k_d) drift correction (the course: k_p = 10, k_d = 2√k_p);
    ``anchors`` (n_c, 3) are the positions the contact points must keep
    (default: where they are, so only the velocity drift is corrected);
    ``axes`` picks the constrained world axes ("xyz": point contacts, "xz": a
    planar robot's); F_c are the forces the environment exerts on the robot, in
    world coordinates; ``f_ext`` and ``passive`` (joint damping, off by default) as in
    :func:`aba`.

    >>> import numpy as np, robodyn as rd
    >>> m = rd.models.pendulum(length=1.0, mass=2.0)   # held horizontal by its tip: F = m g up
    >>> a, F = constrained_forward_dynamics(m, [np.pi / 2], [0.0], [0.0], ["tip"], axes="xz")
    >>> a.round(9).tolist(), F.round(6).tolist()
    ([0.0], [[0.0, 19.62]])
    """
    q, v = _single(model, q, v)
    tau = np.asarray(tau, dtype=float)
    if tau.shape != (model.nv,):
        raise ShapeError(f"tau must have shape ({model.nv},), got {tau.shape}")
    kp, kd = (float(g) for g in baumgarte)
    frames = _frames(contact_frames)
    J, Jdv, r = contact_kinematics(model, q, v, frames, axes)
    rows = _axes(axes)
    a0 = aba(model, q, v, tau, f_ext, passive=passive if damping is None else damping)
    gamma = -Jdv
    if kd:
        gamma -= kd * (J @ v)
    if kp and anchors is not None:
        anc = np.asarray(anchors, dtype=float)
        if anc.shape != (len(frames), 3):
            raise ShapeError(f"anchors must have shape ({len(frames)}, 3), got {anc.shape}")
        gamma -= kp * (r - anc)[:, rows].reshape(-1)
    keep = _nonzero_rows(J)
    F = np.zeros(J.shape[0])
    if keep.any():
        Jk = J[keep]
        Minv = inverse_mass_matrix(model, q)
        JMi = Jk @ Minv
        Fk = _solve_psd(JMi @ Jk.T, gamma[keep] - Jk @ a0)
        F[keep] = Fk
        a0 = a0 + JMi.T @ Fk
    return a0, F.reshape(len(frames), len(rows))


def _projector_parts(model: Model, q, contact_frames, axes: str):
    from robodyn.kinematics.contacts import contact_jacobian

    q = np.asarray(q, dtype=float)
    if q.shape != (model.nq,):
        raise ShapeError(f"q must have shape ({model.nq},) (one state), got {q.shape}")
    rows = _axes(axes)
    frames = _frames(contact_frames)
    J = contact_jacobian(model, q, frames).reshape(len(frames), 3, model.nv)[:, rows]
    J = J.reshape(-1, model.nv)
    J = J[_nonzero_rows(J)]
    return J, inverse_mass_matrix(model, q)


def constraint_projector(model: Model, q: ArrayLike, contact_frames: FrameRefs,
                         axes: str = "xyz") -> FloatArray:
    """P_c = I − M⁻¹ J_cᵀ (J_c M⁻¹ J_cᵀ)⁻¹ J_c (nv, nv), the dynamically consistent projector
    onto the velocities the contacts allow (J_c P_c = 0, P_c² = P_c).

    >>> import numpy as np, robodyn as rd
    >>> m = rd.models.planar_legged()
    >>> q = np.array(rd.models.PLANAR_LEGGED_START)
    >>> P = constraint_projector(m, q, ["foot_hind", "foot_front"], axes="xz")
    >>> bool(np.allclose(P @ P, P))
    True
    """
    J, Minv = _projector_parts(model, q, contact_frames, axes)
    if J.shape[0] == 0:
        return np.eye(model.nv)
    JMi = J @ Minv
    return np.eye(model.nv) - JMi.T @ _solve_psd(JMi @ J.T, J)


def impact_map(model: Model, q: ArrayLike, v: ArrayLike, contact_frames: FrameRefs,
               axes: str = "xyz") -> FloatArray:
    """u⁺ = P_c u⁻: the velocity after a perfectly inelastic impact of the contact points.

    The contacts stop (J_c u⁺ = 0) and the generalized momentum changes only
    along J_cᵀ: M (u⁺ − u⁻) = J_cᵀ Π with the impulse Π = −Λ J_c u⁻.

    >>> import numpy as np, robodyn as rd
    >>> m = rd.models.pendulum()
    >>> impact_map(m, [0.3], [1.5], ["tip"], axes="xz")       # the tip caught: it stops
    array([0.])
    """
    q, v = _single(model, q, v)
    J, Minv = _projector_parts(model, q, contact_frames, axes)
    if J.shape[0] == 0:
        return v.copy()
    JMi = J @ Minv
    return v - JMi.T @ _solve_psd(JMi @ J.T, J @ v)
