"""Lagrange II: the equations of motion from the kinetic and potential energy.

    d/dt (∂T/∂q̇) − ∂T/∂q + ∂U/∂q = τ

    T(q, q̇) = Σ_i ½ m_i ṙ_Siᵀ ṙ_Si + ½ Ω_iᵀ Θ_Si Ω_i      U = U_g + Σ_j U_Ej
    U_g(q)  = −Σ_i r_Siᵀ F_g,i,   F_g,i = m_i g_I          U_Ej = ½ k_j (d_j(q) − d0_j)²

How it is computed (numerically, independently of the recursive kernels and
of the compiled kinematics): a small forward kinematics of its own in numpy
gives the CoM positions r_Si, the rotations C_IBi and the Jacobian columns of
the lecture's exercise 1b (n_k × (r − r_k), n_k); it is written so that it
also runs on complex numbers. Then

- M = ∂²T/∂q̇², the Hessian of T in q̇, exactly by polarization of the
  quadratic form: M_ii = 2 T(e_i), M_ij = T(e_i + e_j) − T(e_i) − T(e_j);
- ∂M/∂q_k by the **complex step**: ∂M/∂q_k = Im M(q + i h e_k) / h with
  h = 1e-30, exact to rounding (no truncation error, no cancellation);
- b from the Christoffel symbols of the first kind,
  b_i = Σ_jk Γ_ijk q̇_j q̇_k,  Γ_ijk = ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i),
  which is d/dt(∂T/∂q̇) − M q̈ − ∂T/∂q written out;
- g = ∂U/∂q, again by the complex step (gravity and springs).

So the Lagrange route agrees with CRBA/RNEA to rounding (≈1e-13 relative), not
just to a finite-difference tolerance.

Floating base: u = (I_v_B, B_ω_IB, q̇_j) are not derivatives of coordinates
(B_ω is a quasi-velocity), so "∂/∂q_k" is the derivative along q ⊕ ε e_k
(robodyn's ``integrate``: r + ε e_k, C_IB exp(ε [e_k]×), q_j + ε e_k) and
Lagrange II becomes the Boltzmann–Hamel equations: the base's angular rows get
the extra term B_ω × (∂T/∂B_ω) (Euler's ω × Θω for a single body).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from robodyn._checks import as_array
from robodyn._typing import ArrayLike, FloatArray
from robodyn.errors import InputError
from robodyn.model.joint import JointType
from robodyn.model.model import Model

__all__ = [
    "Spring",
    "christoffel_symbols",
    "coriolis_matrix",
    "lagrange_dynamics",
    "lagrange_mass_matrix",
    "spring_forces",
    "spring_potential",
]

_H = 1e-30  # complex-step size: any tiny h works, the derivative has no truncation error


@dataclass(frozen=True)
class Spring:
    """A linear spring between a point on ``body_a`` and one on ``body_b``: U = ½ k (d − d0)².

    ``point_a`` / ``point_b`` are given in their body's frame; a body of
    ``None`` means the world (the point is then in world coordinates). d is the
    distance between the two points, ``rest_length`` d0 ≥ 0, ``stiffness`` k ≥ 0 [N/m].

    >>> import robodyn as rd
    >>> s = rd.Spring("link2", (1.0, 0, 0), None, (2.0, 0, 0), stiffness=100.0, rest_length=0.0)
    >>> s.stiffness
    100.0
    """

    body_a: str | int | None
    point_a: Sequence[float]
    body_b: str | int | None
    point_b: Sequence[float]
    stiffness: float
    rest_length: float = 0.0

    def __post_init__(self):
        for name in ("point_a", "point_b"):
            p = as_array(getattr(self, name), name, (3,)).reshape(3).copy()
            p.flags.writeable = False
            object.__setattr__(self, name, p)
        k, d0 = float(self.stiffness), float(self.rest_length)
        if not (np.isfinite(k) and k >= 0.0):
            raise InputError(f"stiffness must be finite and non-negative, got {self.stiffness!r}")
        if not (np.isfinite(d0) and d0 >= 0.0):
            raise InputError(f"rest_length must be finite and non-negative, "
                             f"got {self.rest_length!r}")
        object.__setattr__(self, "stiffness", k)
        object.__setattr__(self, "rest_length", d0)


# -- a complex-capable forward kinematics -------------------------------------------------

def _rot(axis: np.ndarray, theta) -> np.ndarray:
    """Rodrigues: exp(θ [n]×) for a unit axis n; θ may be complex."""
    K = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + np.sin(theta) * K + (1.0 - np.cos(theta)) * (K @ K)


def _quat_to_C(xi: np.ndarray) -> np.ndarray:
    w, x, y, z = xi / np.sqrt(xi @ xi)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


class _Kin:
    """World rotations C (nb, 3, 3), body origins r, CoMs r_S and the Jacobian columns.

    ``delta`` (nv,) is a tangent perturbation (possibly imaginary): the kinematics
    is evaluated at q ⊕ delta.
    """

    def __init__(self, model: Model, q: np.ndarray, delta: np.ndarray | None = None):
        nb, nv = model.nbodies, model.nv
        dt = complex if delta is not None and np.iscomplexobj(delta) else float
        d = np.zeros(nv, dtype=dt) if delta is None else delta
        self.C = C = np.zeros((nb, 3, 3), dtype=dt)
        self.r = r = np.zeros((nb, 3), dtype=dt)
        self.rS = np.zeros((nb, 3), dtype=dt)
        self.n = np.zeros((nb, 3), dtype=dt)   # world joint axis
        self.o = np.zeros((nb, 3), dtype=dt)   # world joint origin
        for i, b in enumerate(model.bodies):
            j = b.joint
            iq, iv = model.idx_q[i], model.idx_v[i]
            if b.parent < 0:
                Cp, rp = np.eye(3), np.zeros(3)
            else:
                Cp, rp = C[b.parent], r[b.parent]
            Cj = Cp @ j.placement[:3, :3]
            oj = rp + Cp @ j.placement[:3, 3]
            self.o[i] = oj
            if j.type == JointType.REVOLUTE:
                self.n[i] = Cj @ j.axis
                C[i] = Cj @ _rot(j.axis, q[iq] + d[iv])
                r[i] = oj
            elif j.type == JointType.PRISMATIC:
                self.n[i] = Cj @ j.axis
                C[i] = Cj
                r[i] = oj + self.n[i] * (q[iq] + d[iv])
            elif j.type == JointType.FREE:
                # u = (I_v_B, B_ω): r_IB moves with the world-frame velocity, C_IB ← C_IB exp([ω]×)
                Cb = _quat_to_C(q[iq + 3 : iq + 7])
                w = d[iv + 3 : iv + 6]
                if np.any(w != 0):  # exp of a (complex) rotation vector, via its angle² (analytic)
                    th = np.sqrt(w @ w)
                    Cb = Cb @ _rot(w / th, th)
                C[i] = Cj @ Cb
                r[i] = oj + Cj @ q[iq : iq + 3] + d[iv : iv + 3]
            else:
                C[i], r[i] = Cj, oj
            self.rS[i] = r[i] + C[i] @ b.inertia.com
        self.model = model
        self.support = _supports(model)

    def point_jacobian(self, i: int, p) -> tuple[np.ndarray, np.ndarray]:
        """(J_P, J_R) (3, nv) each, world-aligned, of the world point p on body i (exercise 1b)."""
        model = self.model
        J_P = np.zeros((3, model.nv), dtype=self.C.dtype)
        J_R = np.zeros((3, model.nv), dtype=self.C.dtype)
        for k in self.support[i]:
            j = model.bodies[k].joint
            iv = model.idx_v[k]
            if j.type == JointType.REVOLUTE:
                J_R[:, iv] = self.n[k]
                J_P[:, iv] = np.cross(self.n[k], p - self.o[k])
            elif j.type == JointType.PRISMATIC:
                J_P[:, iv] = self.n[k]
            elif j.type == JointType.FREE:
                J_P[:, iv : iv + 3] = np.eye(3)
                for a in range(3):            # body-frame ω_a turns about the world axis C_IB e_a
                    w = self.C[k][:, a]
                    J_R[:, iv + 3 + a] = w
                    J_P[:, iv + 3 + a] = np.cross(w, p - self.r[k])
        return J_P, J_R

    def body_point(self, body, point) -> np.ndarray:
        if body is None:
            return np.asarray(point, dtype=float)
        i = self.model.body_index(body)
        return self.r[i] + self.C[i] @ point


def _supports(model: Model) -> list[list[int]]:
    out = []
    for i, b in enumerate(model.bodies):
        chain = [i] if b.joint.nv else []
        p = b.parent
        chain += out[p] if p >= 0 else []
        out.append(chain)
    return out


# -- energies and their derivatives ---------------------------------------------------------

def _mass_matrix(model: Model, q: np.ndarray, delta=None) -> np.ndarray:
    """M = ∂²T/∂q̇² by polarization of T(q, ·) (exact for a quadratic form)."""
    kin = _Kin(model, q, delta)
    nv = model.nv
    # velocities of each CoM and body-frame angular velocities per unit velocity e_k
    VS = np.zeros((model.nbodies, 3, nv), dtype=kin.C.dtype)
    WB = np.zeros((model.nbodies, 3, nv), dtype=kin.C.dtype)
    for i in range(model.nbodies):
        J_P, J_R = kin.point_jacobian(i, kin.rS[i])
        VS[i], WB[i] = J_P, kin.C[i].T @ J_R

    arm = model.armature

    def T(U):  # U (K, nv) velocities -> (K,) kinetic energies
        out = 0.5 * (U * U) @ arm
        for i, b in enumerate(model.bodies):
            vs = U @ VS[i].T
            w = U @ WB[i].T
            out = out + 0.5 * b.inertia.mass * np.sum(vs * vs, axis=1) \
                + 0.5 * np.sum(w * (w @ b.inertia.inertia), axis=1)
        return out

    eye = np.eye(nv)
    Ti = T(eye)
    iu, ju = np.triu_indices(nv, 1)
    Tij = T(eye[iu] + eye[ju])
    M = np.diag(2.0 * Ti).astype(Ti.dtype)
    M[iu, ju] = M[ju, iu] = Tij - Ti[iu] - Ti[ju]
    return M


def _potential(model: Model, q: np.ndarray, springs, delta=None, gravity: bool = True):
    kin = _Kin(model, q, delta)
    U = 0.0
    if gravity:
        for i, b in enumerate(model.bodies):
            U = U - b.inertia.mass * (kin.rS[i] @ model.gravity)       # −r_Sᵀ F_g
    for s in springs:
        dvec = kin.body_point(s.body_a, s.point_a) - kin.body_point(s.body_b, s.point_b)
        d = np.sqrt(dvec @ dvec)              # analytic in the complex step (no abs)
        U = U + 0.5 * s.stiffness * (d - s.rest_length) ** 2
    return U


def _grad(f, model: Model, q: np.ndarray):
    """[∂f/∂q_k]_k by the complex step along q ⊕ i h e_k."""
    out = []
    for k in range(model.nv):
        e = np.zeros(model.nv, dtype=complex)
        e[k] = 1j * _H
        out.append(np.imag(f(e)) / _H)
    return np.array(out)


def _check(model: Model, q, v=None):
    q = as_array(q, "q", (model.nq,))
    if q.ndim != 1:
        raise InputError(f"the Lagrange route takes one state, q of shape ({model.nq},); "
                         f"got {q.shape} (loop over a batch)")
    if v is not None:
        v = as_array(v, "v", (model.nv,))
        if v.shape != (model.nv,):
            raise InputError(f"v must have shape ({model.nv},), got {v.shape}")
    return q, v


def _check_springs(model: Model, springs) -> tuple[Spring, ...]:
    springs = tuple(springs)
    for s in springs:
        if not isinstance(s, Spring):
            raise InputError(f"springs must be Spring objects, got {type(s).__name__}")
        for b in (s.body_a, s.body_b):
            if b is not None:
                model.body_index(b)
    return springs


def lagrange_mass_matrix(model: Model, q: ArrayLike) -> FloatArray:
    """M(q) = ∂²T/∂q̇² (nv, nv), the Hessian of the kinetic energy in q̇ (armature included).

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.planar_2r()          # rods: m = 1, l = 1, Θ = 1/12 about the CoM
    >>> np.round(rd.lagrange_mass_matrix(m, np.array([0.0, 0.0])), 6)   # 8/3, 5/6, 1/3
    array([[2.666667, 0.833333],
           [0.833333, 0.333333]])
    """
    q, _ = _check(model, q)
    return _mass_matrix(model, q)


def christoffel_symbols(model: Model, q: ArrayLike) -> FloatArray:
    """Γ (nv, nv, nv): Γ_ijk = ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i), so b_i = Σ Γ_ijk q̇_j q̇_k.

    ∂M/∂q by the complex step (exact to rounding). For a floating base the
    derivatives are along q ⊕ ε e_k (see the module docstring) and b also gets
    the Boltzmann–Hamel term, which :func:`coriolis_matrix` adds.

    >>> import numpy as np
    >>> import robodyn as rd
    >>> G = rd.christoffel_symbols(rd.models.planar_2r(), np.array([0.0, np.pi / 2]))
    >>> round(float(G[0, 1, 1]), 12)     # −m2 l1 l_c2 sin q2 = −0.5
    -0.5
    """
    q, _ = _check(model, q)
    dM = _grad(lambda e: _mass_matrix(model, q, e), model, q)   # dM[k] = ∂M/∂q_k
    # Γ_ijk = ½ (∂_k M_ij + ∂_j M_ik − ∂_i M_jk)
    return 0.5 * (np.einsum("kij->ijk", dM) + np.einsum("jik->ijk", dM)
                  - np.einsum("ijk->ijk", dM))


def coriolis_matrix(model: Model, q: ArrayLike, v: ArrayLike) -> FloatArray:
    """C(q, q̇) (nv, nv) with C q̇ = b: C_ij = Σ_k Γ_ijk q̇_k (+ the Hamel term for a floating base).

    With this choice (the Christoffel one) Ṁ − 2C is skew-symmetric for a
    fixed base.

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.planar_2r()
    >>> q, v = np.array([0.1, 0.7]), np.array([0.5, -1.0])
    >>> bool(np.allclose(rd.coriolis_matrix(m, q, v) @ v, rd.coriolis_centrifugal(m, q, v)))
    True
    """
    q, v = _check(model, q, v)
    C = np.einsum("ijk,k->ij", christoffel_symbols(model, q), v)
    if model.floating_base:
        # Boltzmann–Hamel: + B_ω × (∂T/∂B_ω) = [ω]× (M u)_ω on the base's angular rows
        M = _mass_matrix(model, q)
        w = v[3:6]
        W = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
        C[3:6] += W @ M[3:6]
    return C


def spring_potential(model: Model, q: ArrayLike, springs: Sequence[Spring]) -> float:
    """Σ_j U_Ej = Σ_j ½ k_j (d_j(q) − d0_j)² [J].

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.planar_2r()
    >>> s = rd.Spring("link2", (1.0, 0, 0), None, (2.0, 0, 0), stiffness=100.0, rest_length=0.5)
    >>> round(rd.spring_potential(m, np.array([0.0, np.pi / 2]), [s]), 6)    # d = √2
    41.789322
    """
    q, _ = _check(model, q)
    return float(_potential(model, q, _check_springs(model, springs), gravity=False))


def spring_forces(model: Model, q: ArrayLike, springs: Sequence[Spring]) -> FloatArray:
    """∂U_E/∂q (nv,): the springs' part of the potential forces (τ_spring = −∂U_E/∂q).

    >>> import numpy as np
    >>> import robodyn as rd
    >>> m = rd.models.pendulum()
    >>> s = rd.Spring("rod", (0, 0, -1.0), None, (0, 0, -1.0), stiffness=10.0)
    >>> np.round(rd.spring_forces(m, np.array([0.1]), [s]), 6)   # k d ∂d/∂q, d = 2 sin(q/2)
    array([0.998334])
    """
    q, _ = _check(model, q)
    springs = _check_springs(model, springs)
    return _grad(lambda e: _potential(model, q, springs, e, gravity=False), model, q)


def lagrange_dynamics(model: Model, q: ArrayLike, v: ArrayLike | None = None,
                      springs: Sequence[Spring] = ()) -> tuple[
        np.ndarray, np.ndarray, np.ndarray]:
    """(M, b, g) by Lagrange II: M = ∂²T/∂q̇², b from the Christoffel symbols, g = ∂U/∂q.

        M q̈ + b + g = τ,   b_i = Σ_jk Γ_ijk q̇_j q̇_k,   g = ∂(U_g + Σ_j ½ k_j (d_j − d0_j)²)/∂q

    ``g`` collects every potential force: gravity and the ``springs``
    (:class:`Spring`); without springs it is the gravity vector g(q). One state:
    q (nq,), v (nv,) (``None``: q̇ = 0).

    >>> import numpy as np
    >>> import robodyn as rd
    >>> model = rd.models.irb120()
    >>> q, v = np.full(6, 0.3), np.linspace(-1, 1, 6)
    >>> M, b, g = rd.lagrange_dynamics(model, q, v)
    >>> bool(np.allclose(M, rd.mass_matrix(model, q), rtol=0, atol=1e-12))
    True
    >>> bool(np.allclose(b, rd.coriolis_centrifugal(model, q, v), rtol=0, atol=1e-12))
    True
    >>> bool(np.allclose(g, rd.gravity_forces(model, q), rtol=0, atol=1e-12))
    True
    """
    q, v = _check(model, q, v)
    springs = _check_springs(model, springs)
    M = _mass_matrix(model, q)
    b = np.zeros(model.nv) if v is None else coriolis_matrix(model, q, v) @ v
    g = _grad(lambda e: _potential(model, q, springs, e), model, q)
    return M, b, g
