"""Energy and momentum of a multi-body system.

    T = ½ q̇ᵀ M(q) q̇ = Σ_i ½ m_i ṙ_Siᵀ ṙ_Si + ½ Ω_iᵀ Θ_Si Ω_i      (+ ½ armature q̇²)
    U = U_g + Σ_j U_Ej,  U_g = −Σ_i m_i g_Iᵀ r_Si = −m g_Iᵀ r_IS,  U_Ej = ½ k_j (d_j − d0_j)²
    H = T + U                                   (the Hamiltonian of a natural system)
    p = Σ_i m_i ṙ_Si = m ṙ_IS                   (linear momentum)
    L_O = Σ_i m_i (r_Si − r_O) × ṙ_Si + C_IBi Θ_Si Ω_i   (angular momentum about O)
    h_G = (p, L_G) = A_G(q) u                   (centroidal momentum, about the CoM G)

Everything is in world coordinates and batched over leading dimensions of q
(..., nq) and v (..., nv). Unforced and frictionless, dH/dt = τᵀ q̇ (= 0 with
τ = 0); without gravity and external forces, p and L_G of a floating-base
robot are conserved. The momenta count the links' rigid-body motion only
(joint armature, a rotor model, is in T but not in p and L).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from robodyn._checks import as_array
from robodyn._typing import ArrayLike, FloatArray
from robodyn.dynamics.composite_rigid_body import mass_matrix
from robodyn.dynamics.lagrange import Spring, spring_potential
from robodyn.dynamics.projected_newton_euler import body_com_jacobians
from robodyn.errors import InputError, ModelError
from robodyn.kinematics import center_of_mass, com_jacobian
from robodyn.model.model import Model

__all__ = [
    "angular_momentum",
    "centroidal_momentum",
    "centroidal_momentum_matrix",
    "generalized_momentum",
    "hamiltonian",
    "kinetic_energy",
    "linear_momentum",
    "potential_energy",
    "total_energy",
]


def _qv(model: Model, q, v):
    q = as_array(q, "q", (model.nq,))
    v = as_array(v, "v", (model.nv,))
    shape = np.broadcast_shapes(q.shape[:-1], v.shape[:-1])
    return (np.ascontiguousarray(np.broadcast_to(q, (*shape, model.nq))),
            np.ascontiguousarray(np.broadcast_to(v, (*shape, model.nv))))


def _mass(model: Model) -> float:
    if not model.total_mass > 0.0:
        raise ModelError(f"model {model.name!r} has no mass")
    return model.total_mass


def generalized_momentum(model: Model, q: ArrayLike, v: ArrayLike) -> FloatArray:
    """p = ∂T/∂q̇ = M(q) q̇ (..., nv).

    >>> import numpy as np
    >>> import robodyn as rd
    >>> rd.generalized_momentum(rd.models.pendulum(), np.zeros(1), np.array([2.0]))
    array([2.])
    """
    q, v = _qv(model, q, v)
    return (mass_matrix(model, q) @ v[..., None])[..., 0]


def kinetic_energy(model: Model, q: ArrayLike, v: ArrayLike) -> np.ndarray | float:
    """T = ½ q̇ᵀ M(q) q̇ [J], shape (...) (a float for one state).

    >>> import numpy as np
    >>> import robodyn as rd
    >>> rd.kinetic_energy(rd.models.pendulum(), np.zeros(1), np.array([2.0]))   # ½ m l² ω²
    2.0
    """
    q, v = _qv(model, q, v)
    T = 0.5 * np.einsum("...i,...i->...", v, generalized_momentum(model, q, v))
    return float(T) if T.ndim == 0 else T


def potential_energy(model: Model, q: ArrayLike,
                     springs: Sequence[Spring] = ()) -> np.ndarray | float:
    """U = −m g_Iᵀ r_IS (+ Σ ½ k (d − d0)² of ``springs``) [J], shape (...).

    Zero when the CoM is at the world origin's height.

    >>> import numpy as np
    >>> import robodyn as rd
    >>> round(rd.potential_energy(rd.models.pendulum(), np.zeros(1)), 6)   # hanging 1 m down
    -9.81
    """
    q = as_array(q, "q", (model.nq,))
    U = -_mass(model) * (center_of_mass(model, np.ascontiguousarray(q)) @ model.gravity)
    springs = tuple(springs)
    if springs:
        flat = q.reshape(-1, model.nq)
        Us = np.array([spring_potential(model, qi, springs) for qi in flat])
        U = U + Us.reshape(q.shape[:-1])
    return float(U) if np.ndim(U) == 0 else U


def total_energy(model: Model, q: ArrayLike, v: ArrayLike,
                 springs: Sequence[Spring] = ()) -> np.ndarray | float:
    """E = T + U [J], shape (...).

    >>> import numpy as np
    >>> import robodyn as rd
    >>> round(rd.total_energy(rd.models.pendulum(), np.zeros(1), np.array([2.0])), 6)
    -7.81
    """
    E = kinetic_energy(model, q, v) + np.asarray(potential_energy(model, q, springs))
    return float(E) if np.ndim(E) == 0 else E


def hamiltonian(model: Model, q: ArrayLike, v: ArrayLike,
                springs: Sequence[Spring] = ()) -> np.ndarray | float:
    """H = pᵀ q̇ − L = T + U with p = M q̇ (a natural system: T quadratic in q̇) [J].

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m, q, v = rd.models.irb120(), np.full(6, 0.2), np.ones(6)
    >>> bool(np.isclose(rd.hamiltonian(m, q, v), rd.total_energy(m, q, v)))
    True
    """
    q, v = _qv(model, q, v)
    p = generalized_momentum(model, q, v)
    L = 0.5 * np.einsum("...i,...i->...", v, p) - np.asarray(potential_energy(model, q, springs))
    H = np.einsum("...i,...i->...", p, v) - L
    return float(H) if H.ndim == 0 else H


def linear_momentum(model: Model, q: ArrayLike, v: ArrayLike) -> FloatArray:
    """p = Σ m_i ṙ_Si = m J_S u (..., 3), world coordinates [kg m/s].

    >>> import numpy as np
    >>> import robodyn as rd
    >>> rd.linear_momentum(rd.models.pendulum(), np.zeros(1), np.array([2.0]))  # bob at −z
    array([-2.,  0.,  0.])
    """
    q, v = _qv(model, q, v)
    return _mass(model) * (com_jacobian(model, q) @ v[..., None])[..., 0]


def _about(model: Model, q: np.ndarray, about) -> np.ndarray:
    if isinstance(about, str):
        if about == "com":
            return center_of_mass(model, q)
        if about == "world":
            return np.zeros((*q.shape[:-1], 3))
        raise InputError(f"about must be 'com', 'world' or a point (3,), got {about!r}")
    return as_array(about, "about", (3,))


def angular_momentum(model: Model, q: ArrayLike, v: ArrayLike,
                     about: str | Sequence[float] = "com") -> FloatArray:
    """L_O = Σ m_i (r_Si − r_O) × ṙ_Si + C_IBi Θ_Si Ω_i (..., 3), world coordinates [kg m²/s].

    ``about``: "com" (centroidal, L_G; default), "world" (the world origin) or a
    world point r_O (3,).

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.pendulum()
    >>> rd.angular_momentum(m, np.zeros(1), np.array([2.0]), about="world")   # m l² ω e_y
    array([0., 2., 0.])
    >>> rd.angular_momentum(m, np.zeros(1), np.array([2.0]))                   # a point mass
    array([0., 0., 0.])
    """
    q, v = _qv(model, q, v)
    rO = _about(model, q, about)
    bj = body_com_jacobians(model, q)
    L = np.zeros((*q.shape[:-1], 3))
    for i, body in enumerate(model.bodies):
        m, Theta = body.inertia.mass, body.inertia.inertia
        vS = (bj.J_S[..., i, :, :] @ v[..., None])[..., 0]
        Om = (bj.J_R[..., i, :, :] @ v[..., None])[..., 0]
        L += m * np.cross(bj.r_S[..., i, :] - rO, vS)
        L += (bj.C[..., i, :, :] @ (Om @ Theta.T)[..., None])[..., 0]
    return L


def centroidal_momentum_matrix(model: Model, q: ArrayLike) -> FloatArray:
    """A_G (..., 6, nv) with h_G = (p, L_G) = A_G u (linear rows first, like [J_P; J_R]).

        A_G = Σ_i [ m_i J_Si ;  m_i [r_Si − r_G]× J_Si + C_IBi Θ_Si J_Ri ]

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.anymal_c()
    >>> q, u = m.random_configuration(0), np.linspace(-1, 1, m.nv)
    >>> A = rd.centroidal_momentum_matrix(m, q)
    >>> A.shape
    (6, 18)
    >>> bool(np.allclose(A @ u, np.r_[rd.linear_momentum(m, q, u), rd.angular_momentum(m, q, u)]))
    True
    """
    q = np.ascontiguousarray(as_array(q, "q", (model.nq,)))
    rG = center_of_mass(model, q)
    _mass(model)
    bj = body_com_jacobians(model, q)
    A = np.zeros((*q.shape[:-1], 6, model.nv))
    for i, body in enumerate(model.bodies):
        m, Theta = body.inertia.mass, body.inertia.inertia
        J_S = bj.J_S[..., i, :, :]
        d = bj.r_S[..., i, :] - rG
        A[..., :3, :] += m * J_S
        A[..., 3:, :] += m * np.cross(d[..., :, None], J_S, axis=-2)
        A[..., 3:, :] += bj.C[..., i, :, :] @ Theta @ bj.J_R[..., i, :, :]
    return A


def centroidal_momentum(model: Model, q: ArrayLike, v: ArrayLike) -> FloatArray:
    """h_G = (p, L_G) = A_G(q) u (..., 6): linear and angular momentum about the CoM.

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.planar_2r()
    >>> rd.centroidal_momentum(m, np.zeros(2), np.zeros(2))
    array([0., 0., 0., 0., 0., 0.])
    """
    q, v = _qv(model, q, v)
    return (centroidal_momentum_matrix(model, q) @ v[..., None])[..., 0]
