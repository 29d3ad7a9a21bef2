"""Geometric and analytic Jacobians of frames, and their time derivatives.

The geometric Jacobian J = [J_P; J_R] (6 × nv) maps u to the frame's twist,
w = (v, ω) = J u. Columns follow u: for a floating base u = (I_v_B, B_ω_IB,
q̇_j), so the base linear columns are C_IJ (the identity for a base placed at
the world origin) and the base angular ones are C_IB e_k (B_ω is a body-frame
velocity). ``reference`` says which velocity and in which coordinates:

- "world_aligned" (default, the course's J_e0): velocity of the frame origin
  and angular velocity, both in world coordinates;
- "local": the same two vectors in the frame's own coordinates;
- "world": spatial velocity, the linear velocity of the body point currently
  at the world origin, v_O = v_E − ω × r_IE, and ω, in world coordinates.

>>> import numpy as np
>>> import robodyn as rd
>>> b = rd.ModelBuilder("2r")
>>> b.add_body("l1", joint="revolute", axis="z")
>>> b.add_body("l2", parent="l1", joint="revolute", axis="z", xyz=(1.0, 0, 0))
>>> b.add_frame("ee", body="l2", xyz=(1.0, 0, 0))
>>> m = b.build()
>>> rd.frame_jacobian(m, np.zeros(2), "ee")
array([[0., 0.],
       [2., 1.],
       [0., 0.],
       [0., 0.],
       [0., 0.],
       [1., 1.]])
"""

from __future__ import annotations

import numpy as np

from robodyn import spatial
from robodyn._typing import ArrayLike, FloatArray
from robodyn.errors import InputError
from robodyn.kinematics._base import (
    _KEY,
    F64,
    ND,
    D,
    K,
    ModelCache,
    batch_q,
    batch_qv,
    cache,
    check_out,
    copy_out,
    entry,
    is_q,
    raise_status,
    ref_code,
    run_batch,
)
from robodyn.kinematics.forward import frame_pose
from robodyn.model.model import Model

__all__ = [
    "analytic_jacobian",
    "frame_acceleration_bias",
    "frame_jacobian",
    "frame_jacobian_dot",
    "frame_jacobian_rotational",
    "frame_jacobian_translational",
]

_WA = 0
_empty = np.empty
_jac = entry(globals(), "_jac", "jac_plan")


def _spec(c: ModelCache, frame, point):
    return c.spec(frame) if point is None else c.point_spec(frame, point)


def frame_jacobian(model: Model, q: ArrayLike, frame: str | int, reference: str = "world_aligned",
                   point: ArrayLike | None = None, out: np.ndarray | None = None) -> FloatArray:
    """Geometric Jacobian J = [J_P; J_R] (..., 6, nv) of ``frame`` at q (..., nq).

    World-aligned (J_e0): J_P[:, k] = n_k × (r_IE − r_Ik), J_R[:, k] = n_k for a
    revolute joint k with world axis n_k through r_Ik; J_P[:, k] = n_k, J_R[:, k] = 0
    for a prismatic one; zero columns for joints not between the frame and the
    world. ``reference``: "world_aligned", "local" or "world" (see the module
    docstring). ``point``: a point given in the frame's coordinates; the
    Jacobian is then that body point's (the orientation stays the frame's).
    ``out``: a (..., 6, nv) array to write the result into.

    >>> import numpy as np
    >>> import robodyn as rd
    >>> b = rd.ModelBuilder("1r")
    >>> b.add_body("link", joint="revolute", axis="z")
    >>> b.add_frame("tip", body="link", xyz=(1.0, 0.0, 0.0))
    >>> m = b.build()
    >>> q = np.array([np.pi / 2])
    >>> np.round(rd.frame_jacobian(m, q, "tip")[:, 0], 12)    # v = (-1, 0, 0), ω = e_z
    array([-1.,  0.,  0.,  0.,  0.,  1.])
    >>> np.round(rd.frame_jacobian(m, q, "tip", "local")[:, 0], 12)
    array([0., 1., 0., 0., 0., 1.])
    >>> rd.frame_jacobian(m, np.zeros((5, 1)), "tip", point=(1.0, 0, 0)).shape
    (5, 6, 1)
    """
    try:
        c = model.__dict__[_KEY]
    except (KeyError, AttributeError):
        c = cache(model)
    if point is None:
        try:
            p = c.plans[frame]
        except (KeyError, TypeError):
            p = c.plan(frame)
    else:
        p = c.point_plan(frame, point)
    r = 0 if reference == "world_aligned" else ref_code(reference)
    if type(q) is ND and q.shape == c.qshape and q.dtype is F64:
        res = _empty(c.jshape) if out is None else check_out(out, c.jshape)
        st = _jac(p, q, r, res)
        if st:
            raise_status(st)
        return res
    q2, batch = batch_q(c, q)
    res = np.empty((q2.shape[0], *c.jshape))
    if batch:
        st = run_batch("jac_plan", p, q2, r, res)
    else:
        st = K.jac_plan(p, q2[0], r, res[0])
    if st:
        raise_status(st)
    return copy_out(res.reshape(*batch, *c.jshape), out)


def frame_jacobian_translational(model: Model, q: ArrayLike, frame: str | int,
                                 reference: str = "world_aligned",
                                 point: ArrayLike | None = None) -> FloatArray:
    """J_P (..., 3, nv): the translational rows of :func:`frame_jacobian`.

    >>> import numpy as np
    >>> import robodyn as rd
    >>> b = rd.ModelBuilder("1r")
    >>> b.add_body("link", joint="revolute", axis="z")
    >>> b.add_frame("tip", body="link", xyz=(1.0, 0.0, 0.0))
    >>> rd.frame_jacobian_translational(b.build(), np.zeros(1), "tip")
    array([[0.],
           [1.],
           [0.]])
    """
    return frame_jacobian(model, q, frame, reference, point)[..., :3, :]


def frame_jacobian_rotational(model: Model, q: ArrayLike, frame: str | int,
                              reference: str = "world_aligned") -> FloatArray:
    """J_R (..., 3, nv): the rotational rows of :func:`frame_jacobian` (ω = J_R u).

    >>> import numpy as np
    >>> import robodyn as rd
    >>> b = rd.ModelBuilder("1r")
    >>> b.add_body("link", joint="revolute", axis="y")
    >>> rd.frame_jacobian_rotational(b.build(), np.zeros(1), "link")
    array([[0.],
           [1.],
           [0.]])
    """
    return frame_jacobian(model, q, frame, reference)[..., 3:, :]


# -- analytic Jacobian -----------------------------------------------------------------
def _chi_rotation(C: np.ndarray, p: str) -> np.ndarray:
    """χ_R of rotation matrices C (..., 3, 3) in parameterization p (robodyn.spatial's)."""
    if p == "quat":
        return spatial.rotmat_to_quat(C, check=False)
    if p == "rotvec":
        return spatial.rotmat_to_rotvec(C, check=False)
    if p == "angle_axis":
        theta, n = spatial.rotmat_to_angle_axis(C, check=False)
        return np.concatenate([np.asarray(theta)[..., None], n], axis=-1)
    return spatial.rotmat_to_euler(C, p, check=False)


def analytic_jacobian(model: Model, q: ArrayLike, frame: str | int, parameterization: str = "zyx",
                      point: ArrayLike | None = None) -> FloatArray:
    """Analytic Jacobian J_eA = blockdiag(I, E_R⁻¹(χ_R)) J_e0 (..., 3 + m, nv).

    χ̇_e = J_eA u for χ_e = (r_IE, χ_R), with E_R the world-frame angular
    velocity map of ``robodyn.spatial`` (ω = E_R χ̇_R). ``parameterization``:
    any of ``robodyn.spatial.ROTATION_PARAMETERIZATIONS``: an Euler sequence
    ("zyx", "zyz", ...; m = 3, raises :class:`SingularityError` at gimbal lock),
    "quat" (ξ = (w, x, y, z), m = 4, E_R⁻¹ = ½ H(ξ)ᵀ), "rotvec" (m = 3) or
    "angle_axis" (m = 4). Only the rotation is parameterized; the position rows
    are J_P (Cartesian r_IE).

    >>> import numpy as np
    >>> import robodyn as rd
    >>> b = rd.ModelBuilder("1r")
    >>> b.add_body("link", joint="revolute", axis="z")
    >>> b.add_frame("tip", body="link", xyz=(1.0, 0.0, 0.0))
    >>> m = b.build()
    >>> rd.analytic_jacobian(m, np.zeros(1), "tip")[:, 0]       # ż = q̇ for a z-axis joint
    array([0., 1., 0., 1., 0., 0.])
    >>> rd.analytic_jacobian(m, np.zeros(1), "tip", "quat").shape
    (7, 1)
    """
    if parameterization not in spatial.ROTATION_PARAMETERIZATIONS:
        raise InputError(f"parameterization must be one of "
                         f"{', '.join(spatial.ROTATION_PARAMETERIZATIONS)}; "
                         f"got {parameterization!r}")
    T = frame_pose(model, q, frame)
    J = frame_jacobian(model, q, frame, "world_aligned", point)
    chi = _chi_rotation(T[..., :3, :3], parameterization)
    Einv = spatial.angular_velocity_map_inverse(chi, parameterization, "world")
    return np.concatenate([J[..., :3, :], Einv @ J[..., 3:, :]], axis=-2)


# -- time derivatives --------------------------------------------------------------------
def frame_jacobian_dot(model: Model, q: ArrayLike, v: ArrayLike, frame: str | int,
                       reference: str = "world_aligned",
                       point: ArrayLike | None = None) -> FloatArray:
    """J̇ = dJ/dt (..., 6, nv) along the motion (q, u = v), in the given ``reference``.

    World-aligned: J̇_P[:, k] = ṅ_k × (r_IE − r_Ik) + n_k × (v_E − v_k), J̇_R[:, k] = ṅ_k,
    ṅ_k = ω_k × n_k. For "local" and "world" it is the derivative of that
    reference's Jacobian (the rotation of the frame included), so that
    ``frame_jacobian_dot(...) @ v == frame_acceleration_bias(...)`` in every reference.

    >>> import numpy as np
    >>> import robodyn as rd
    >>> b = rd.ModelBuilder("1r")
    >>> b.add_body("link", joint="revolute", axis="z")
    >>> b.add_frame("tip", body="link", xyz=(1.0, 0.0, 0.0))
    >>> m = b.build()
    >>> rd.frame_jacobian_dot(m, np.zeros(1), np.array([2.0]), "tip")[:, 0]   # d/dt (−sin, cos)
    array([-2.,  0.,  0.,  0.,  0.,  0.])
    """
    c = cache(model)
    fs = _spec(c, frame, point)
    r = ref_code(reference)
    q2, v2, batch = batch_qv(c, q, v)
    out = np.empty((q2.shape[0], *c.jshape))
    if batch:
        st = D.frame_jacobian_dot_batch(c.ints, c.floats, fs, q2, v2, r, out)
    else:
        st = K.frame_jacobian_dot(c.ints, c.floats, fs, q2[0], v2[0], r, out[0], c.ws)
    if st:
        raise_status(st)
    return out.reshape(*batch, *c.jshape)


def frame_acceleration_bias(model: Model, q: ArrayLike, v: ArrayLike, frame: str | int,
                            reference: str = "world_aligned",
                            point: ArrayLike | None = None) -> FloatArray:
    """J̇ q̇ (..., 6): the frame's acceleration at q̈ = 0, so that ẇ = J q̈ + J̇ q̇.

    World-aligned (default): (a, α), the *classical* acceleration of the frame
    origin, a = r̈_IE (not the spatial acceleration), and the angular
    acceleration, both in world coordinates, accumulated along the chain from the
    parent p to body k at distance d: α_k = α_p + ω_p × n_k q̇_k (revolute),
    a_k = a_p + α_p × d + ω_p × (ω_p × d) (+ 2 ω_p × n_k q̇_k for a prismatic joint).
    "local": d/dt of the local twist, C_IEᵀ (a − ω × v, α) (Pinocchio's LOCAL
    frame acceleration); "world": d/dt of the spatial twist, (a + v × ω + r_IE × α, α).
    For a floating base "q̈ = 0" means u̇ = 0 (I_v̇_B = 0, B_ω̇ = 0).

    >>> import numpy as np
    >>> import robodyn as rd
    >>> b = rd.ModelBuilder("1r")
    >>> b.add_body("link", joint="revolute", axis="z")
    >>> b.add_frame("tip", body="link", xyz=(1.0, 0.0, 0.0))
    >>> m = b.build()
    >>> rd.frame_acceleration_bias(m, np.zeros(1), np.array([2.0]), "tip")  # centripetal −ω² r
    array([-4.,  0.,  0.,  0.,  0.,  0.])
    """
    c = cache(model)
    fs = _spec(c, frame, point)
    r = ref_code(reference)
    if is_q(q, c.qshape) and is_q(v, c.vshape):
        out = np.empty(6)
        st = K.frame_bias(c.ints, c.floats, fs, q, v, r, out, c.ws)
        if st:
            raise_status(st)
        return out
    q2, v2, batch = batch_qv(c, q, v)
    out = np.empty((q2.shape[0], 6))
    if batch:
        st = D.frame_bias_batch(c.ints, c.floats, fs, q2, v2, r, out)
    else:
        st = K.frame_bias(c.ints, c.floats, fs, q2[0], v2[0], r, out[0], c.ws)
    if st:
        raise_status(st)
    return out.reshape(*batch, 6)

