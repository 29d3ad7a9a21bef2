"""The lecture's projected Newton-Euler route to M(q), b(q, q̇) and g(q).

Newton and Euler for every body i, projected onto the directions the system can
move (the CoM Jacobian J_Si and the rotational Jacobian J_Ri), give

    M = Σ_i ( A_J_Siᵀ m_i A_J_Si + B_J_Riᵀ B_Θ_Si B_J_Ri )
    b = Σ_i ( A_J_Siᵀ m_i A_J̇_Si q̇ + B_J_Riᵀ ( B_Θ_Si B_J̇_Ri q̇ + B_Ω_i × B_Θ_Si B_Ω_i ) )
    g = Σ_i ( −A_J_Siᵀ A_F_g,i ),    F_g,i = m_i g_I

with A the world (inertial) frame, B body i's frame, Θ_Si the inertia about
the CoM S_i and Ω_i = J_Ri q̇. This module computes exactly these sums, body by
body, in numpy: J_Si and J̇_Si q̇ come from the kinematics layer (the Jacobian
and the classical acceleration bias of the CoM point), J_Ri and J̇_Ri q̇ from the
same call rotated into the body frame. It shares nothing with the recursive
RNEA/CRBA kernels, so it is an independent check of them (and slower: it is
written to be read next to the lecture). Joint armature (reflected rotor
inertia) is added to M's diagonal, as in :func:`robodyn.mass_matrix`.

For a floating base u = (I_v_B, B_ω_IB, q̇_j) replaces q̇ and u̇ replaces q̈:
the Jacobians map u to the CoM velocity and to ω, so the formulas hold as
written (the lecture's generalized velocities).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from robodyn._checks import as_array
from robodyn._typing import ArrayLike
from robodyn.errors import ModelError
from robodyn.kinematics import forward_kinematics, frame_acceleration_bias, frame_jacobian
from robodyn.model.model import Model

__all__ = ["BodyJacobians", "body_com_jacobians", "projected_newton_euler"]


class BodyJacobians(NamedTuple):
    """Per-body CoM quantities, stacked over bodies (axis -3 or -2 after the batch).

    ``J_S`` (..., nb, 3, nv): A_J_Si, world velocity of CoM S_i = J_S u.
    ``J_R`` (..., nb, 3, nv): B_J_Ri, body-frame angular velocity B_Ω_i = J_R u.
    ``C`` (..., nb, 3, 3): C_IB of each body. ``r_S`` (..., nb, 3): world CoM positions.
    ``dJ_S_v``, ``dJ_R_v`` (..., nb, 3): A_J̇_Si u and B_J̇_Ri u (None without v).
    """

    J_S: np.ndarray
    J_R: np.ndarray
    C: np.ndarray
    r_S: np.ndarray
    dJ_S_v: np.ndarray | None
    dJ_R_v: np.ndarray | None


def _body_frame(model: Model, i: int) -> tuple[int, np.ndarray]:
    """A frame rigidly on body i and its placement body_T_frame (the body's own frame if any)."""
    name = model.bodies[i].name
    best = None
    for k, f in enumerate(model.frames):
        if f.body == i:
            if f.name == name and f.kind == "body":
                return k, f.placement
            if best is None:
                best = (k, f.placement)
    if best is None:
        raise ModelError(f"body {name!r} has no frame; cannot evaluate its Jacobian")
    return best


def body_com_jacobians(model: Model, q: ArrayLike, v: ArrayLike | None = None) -> BodyJacobians:
    """J_Si (world) and J_Ri (body frame) of every body's CoM, and J̇ u if ``v`` is given.

    Batched over the leading dimensions of q (..., nq) and v (..., nv).

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.planar_2r()
    >>> bj = rd.body_com_jacobians(m, np.zeros(2))
    >>> bj.J_S.shape, bj.J_R.shape
    ((2, 3, 2), (2, 3, 2))
    >>> bj.J_S[1, 2]             # ż of link 2's CoM: 1.5 q̇1 + 0.5 q̇2 (axes −y lift the arm)
    array([1.5, 0.5])
    """
    q = as_array(q, "q", (model.nq,))
    if v is not None:
        v = as_array(v, "v", (model.nv,))
        shape = np.broadcast_shapes(q.shape[:-1], v.shape[:-1])
        q = np.broadcast_to(q, (*shape, model.nq))
        v = np.broadcast_to(v, (*shape, model.nv))
    batch = q.shape[:-1]
    nb, nv = model.nbodies, model.nv
    poses = forward_kinematics(model, np.ascontiguousarray(q)).body_poses  # (..., nb, 4, 4)
    C = poses[..., :3, :3]
    J_S = np.zeros((*batch, nb, 3, nv))
    J_R = np.zeros((*batch, nb, 3, nv))
    r_S = np.zeros((*batch, nb, 3))
    dS = dR = None
    if v is not None:
        dS = np.zeros((*batch, nb, 3))
        dR = np.zeros((*batch, nb, 3))
    qc = np.ascontiguousarray(q)
    vc = None if v is None else np.ascontiguousarray(v)
    for i, body in enumerate(model.bodies):
        k, P = _body_frame(model, i)
        # the CoM in the frame's coordinates: F_r_FS = C_BFᵀ (B_r_BS − B_r_BF)
        point = P[:3, :3].T @ (body.inertia.com - P[:3, 3])
        J = frame_jacobian(model, qc, k, "world_aligned", point=point)
        Ci = C[..., i, :, :]
        J_S[..., i, :, :] = J[..., :3, :]
        J_R[..., i, :, :] = np.swapaxes(Ci, -1, -2) @ J[..., 3:, :]  # B_J_R = C_IBᵀ I_J_R
        r_S[..., i, :] = (Ci @ body.inertia.com) + poses[..., i, :3, 3]
        if v is not None:
            a = frame_acceleration_bias(model, qc, vc, k, "world_aligned", point=point)
            dS[..., i, :] = a[..., :3]
            # B_Ψ = C_IBᵀ I_Ψ: the body-frame image of ω̇ (d/dt C_IBᵀ adds Ω × Ω = 0)
            dR[..., i, :] = np.einsum("...ji,...j->...i", Ci, a[..., 3:])
    return BodyJacobians(J_S, J_R, C, r_S, dS, dR)


def projected_newton_euler(model: Model, q: ArrayLike,
                           v: ArrayLike | None = None) -> tuple[np.ndarray, np.ndarray,
                                                               np.ndarray]:
    """(M, b, g) from the lecture's projected Newton-Euler sums, per body.

        M = Σ J_Siᵀ m_i J_Si + J_Riᵀ Θ_Si J_Ri                      (+ armature on the diagonal)
        b = Σ J_Siᵀ m_i J̇_Si q̇ + J_Riᵀ (Θ_Si J̇_Ri q̇ + Ω_i × Θ_Si Ω_i)
        g = −Σ J_Siᵀ m_i g_I

    J_Si in world coordinates, J_Ri, Θ_Si and Ω_i in body i's frame. q (..., nq),
    v (..., nv) (``None``: q̇ = 0, so b = 0); returns M (..., nv, nv), b and g
    (..., nv), so that M q̈ + b + g = τ.

    >>> import numpy as np
    >>> import robodyn as rd
    >>> model = rd.models.irb120()
    >>> q, v = np.full(6, 0.3), np.linspace(-1, 1, 6)
    >>> M, b, g = rd.projected_newton_euler(model, q, v)
    >>> bool(np.allclose(M, rd.mass_matrix(model, q)))
    True
    >>> bool(np.allclose(b, rd.coriolis_centrifugal(model, q, v)))
    True
    >>> bool(np.allclose(g, rd.gravity_forces(model, q)))
    True
    """
    q = as_array(q, "q", (model.nq,))
    if v is not None:
        v = as_array(v, "v", (model.nv,))
        shape = np.broadcast_shapes(q.shape[:-1], v.shape[:-1])
        q, v = np.broadcast_to(q, (*shape, model.nq)), np.broadcast_to(v, (*shape, model.nv))
    bj = body_com_jacobians(model, q, v)
    nv = model.nv
    batch = bj.J_S.shape[:-3]
    M = np.zeros((*batch, nv, nv))
    b = np.zeros((*batch, nv))
    g = np.zeros((*batch, nv))
    g_I = model.gravity
    for i, body in enumerate(model.bodies):
        m, Theta = body.inertia.mass, body.inertia.inertia
        J_S, J_R = bj.J_S[..., i, :, :], bj.J_R[..., i, :, :]
        J_St, J_Rt = np.swapaxes(J_S, -1, -2), np.swapaxes(J_R, -1, -2)
        M += m * (J_St @ J_S) + J_Rt @ Theta @ J_R
        g -= J_St @ (m * g_I)
        if v is not None:
            Omega = (J_R @ v[..., None])[..., 0]                       # B_Ω_i = J_R u
            ThetaOmega = Omega @ Theta.T                              # Θ_S Ω (Θ symmetric)
            b += (J_St @ (m * bj.dJ_S_v[..., i, :])[..., None])[..., 0]
            b += (J_Rt @ (bj.dJ_R_v[..., i, :] @ Theta.T
                          + np.cross(Omega, ThetaOmega))[..., None])[..., 0]
    M += np.diag(model.armature)
    return M, b, g
