"""Forward kinematics: poses of every body and of any frame.

World_T_body i = world_T_parent · placement_i · T_joint,i(q): the course's chain
C_IB = C_I1 C_12 ⋯, r_IB = r_I1 + C_I1 r_12 + ⋯ evaluated by the compiled core.

>>> import numpy as np
>>> import robodyn as rd
>>> b = rd.ModelBuilder("1r")
>>> b.add_body("link", joint="revolute", axis="z")
>>> b.add_frame("tip", body="link", xyz=(1.0, 0.0, 0.0))
>>> m = b.build()
>>> np.round(rd.frame_pose(m, np.array([np.pi / 2]), "tip")[:3, 3], 12)
array([0., 1., 0.])
"""

from __future__ import annotations

import numpy as np

from robodyn._typing import ArrayLike, FloatArray
from robodyn.kinematics._base import (
    _KEY,
    F64,
    ND,
    D,
    K,
    ModelCache,
    batch_q,
    cache,
    check_out,
    copy_out,
    entry,
    raise_status,
    ref_code,
    run_batch,
)
from robodyn.model.model import Model

__all__ = ["Kinematics", "forward_kinematics", "frame_pose"]


class Kinematics:
    """The result of :func:`forward_kinematics`: body poses at one (or a batch of) q.

    ``body_poses`` (..., nb, 4, 4) holds world_T_body of every body (body i
    hangs from joint i). Having one proves the poses were computed; its
    methods derive frame poses and Jacobians from them without recomputing
    the forward kinematics.

    >>> import numpy as np
    >>> import robodyn as rd
    >>> b = rd.ModelBuilder("1r")
    >>> b.add_body("link", joint="revolute", axis="z")
    >>> b.add_frame("tip", body="link", xyz=(1.0, 0.0, 0.0))
    >>> m = b.build()
    >>> kin = rd.forward_kinematics(m, np.array([0.0]))
    >>> kin.body_poses.shape, kin.frame_pose("tip")[:3, 3]
    ((1, 4, 4), array([1., 0., 0.]))
    >>> kin.frame_jacobian("tip")[:, 0]
    array([0., 1., 0., 0., 0., 1.])
    """

    __slots__ = ("_c", "body_poses")

    def __init__(self, model: Model, body_poses: np.ndarray) -> None:
        self._c = cache(model)
        self.body_poses = body_poses

    @property
    def model(self) -> Model:
        return self._c.model

    @property
    def batch_shape(self) -> tuple[int, ...]:
        return self.body_poses.shape[:-3]

    def body_pose(self, body: str | int) -> FloatArray:
        """world_T_body (..., 4, 4) of a body (name or index)."""
        return self.body_poses[..., self._c.model.body_index(body), :, :]

    def frame_pose(self, frame: str | int) -> FloatArray:
        """world_T_frame (..., 4, 4) = world_T_body · body_T_frame."""
        c = self._c
        f = c.model.frame(frame)
        if f.body < 0:
            return np.broadcast_to(f.placement, (*self.batch_shape, 4, 4)).copy()
        return self.body_poses[..., f.body, :, :] @ f.placement

    def frame_poses(self) -> FloatArray:
        """world_T_frame (..., nf, 4, 4) of every frame, in ``model.frames`` order."""
        core = self._c.model.core
        ext = np.concatenate([self.body_poses,
                              np.broadcast_to(np.eye(4), (*self.batch_shape, 1, 4, 4))], axis=-3)
        return ext[..., core.frame_body, :, :] @ core.frame_placement

    def frame_jacobian(self, frame: str | int, reference: str = "world_aligned",
                       point: ArrayLike | None = None) -> FloatArray:
        """Like :func:`robodyn.kinematics.frame_jacobian`, from these poses: (..., 6, nv)."""
        c = self._c
        fs = c.spec(frame) if point is None else c.point_spec(frame, point)
        r = ref_code(reference)
        T = self.body_poses
        if T.ndim == 3:
            out = np.empty(c.jshape)
            D.jacobian_from_poses(c.ints, c.floats, fs, T, r, out)
            return out
        T2 = np.ascontiguousarray(T.reshape(-1, *c.fkshape))
        out = np.empty((T2.shape[0], *c.jshape))
        D.jacobian_from_poses_batch(c.ints, c.floats, fs, T2, r, out)
        return out.reshape(*self.batch_shape, *c.jshape)

    def __repr__(self) -> str:
        return (f"<Kinematics of {self._c.model.name!r}: body_poses "
                f"{self.body_poses.shape}>")


_S44 = (4, 4)
_new = object.__new__
_empty = np.empty
_fk = entry(globals(), "_fk", "fk_plan")
_pose = entry(globals(), "_pose", "pose_plan")


def _kin(c: ModelCache, T: np.ndarray) -> Kinematics:
    k = _new(Kinematics)
    k._c = c
    k.body_poses = T
    return k


def forward_kinematics(model: Model, q: ArrayLike, out: np.ndarray | None = None) -> Kinematics:
    """Poses of all bodies: world_T_body, as a :class:`Kinematics` with ``body_poses``
    (..., nb, 4, 4), for q of shape (..., nq). ``out``: an array of that shape to
    write the poses into (no allocation; the result's ``body_poses`` is ``out``).

    >>> import numpy as np
    >>> import robodyn as rd
    >>> b = rd.ModelBuilder("slide")
    >>> b.add_body("cart", joint="prismatic", axis="x")
    >>> m = b.build()
    >>> rd.forward_kinematics(m, np.array([[0.5], [2.0]])).body_poses[:, 0, 0, 3]
    array([0.5, 2. ])
    """
    try:
        c = model.__dict__[_KEY]
    except (KeyError, AttributeError):
        c = cache(model)
    if type(q) is ND and q.shape == c.qshape and q.dtype is F64:
        T = _empty(c.fkshape) if out is None else check_out(out, c.fkshape)
        st = _fk(c.fkplan, q, T)
        if st:
            raise_status(st)
        k = _new(Kinematics)
        k._c = c
        k.body_poses = T
        return k
    q2, batch = batch_q(c, q)
    T = np.empty((q2.shape[0], *c.fkshape))
    if batch:
        st = run_batch("fk_plan", c.fkplan, q2, T)
    else:
        st = K.fk_plan(c.fkplan, q2[0], T[0])
    if st:
        raise_status(st)
    return _kin(c, copy_out(T.reshape(*batch, *c.fkshape), out))


def frame_pose(model: Model, q: ArrayLike, frame: str | int,
               out: np.ndarray | None = None) -> FloatArray:
    """world_T_frame (..., 4, 4): [[C_IF, r_IF], [0, 1]] for q of shape (..., nq).

    ``frame`` is a frame name (bodies, joints and operational frames all have
    one; see ``model.frame_names``) or index. Only the frame's chain of
    bodies is evaluated. ``out``: a (..., 4, 4) array to write the result into.

    >>> import numpy as np
    >>> import robodyn as rd
    >>> b = rd.ModelBuilder("2r")
    >>> b.add_body("l1", joint="revolute", axis="z")
    >>> b.add_body("l2", parent="l1", joint="revolute", axis="z", xyz=(1.0, 0, 0))
    >>> b.add_frame("ee", body="l2", xyz=(1.0, 0, 0))
    >>> m = b.build()
    >>> np.round(rd.frame_pose(m, np.array([0.0, np.pi / 2]), "ee")[:3, 3], 12)
    array([1., 1., 0.])
    """
    try:
        c = model.__dict__[_KEY]
        p = c.plans[frame]
    except (KeyError, TypeError, AttributeError):
        c = cache(model)
        try:
            p = c.plans[frame]
        except (KeyError, TypeError):
            p = c.plan(frame)
    if type(q) is ND and q.shape == c.qshape and q.dtype is F64:
        res = _empty(_S44) if out is None else check_out(out, _S44)
        st = _pose(p, q, res)
        if st:
            raise_status(st)
        return res
    q2, batch = batch_q(c, q)
    res = np.empty((q2.shape[0], 4, 4))
    if batch:
        st = run_batch("pose_plan", p, q2, res)
    else:
        st = K.pose_plan(p, q2[0], res[0])
    if st:
        raise_status(st)
    return copy_out(res.reshape(*batch, 4, 4), out)
