"""Centre of mass of the whole robot and its Jacobian.

r_IS = Σ_i m_i r_IS_i / M and J_S = Σ_i m_i J_P,S_i / M (3 × nv), so that
ṙ_IS = J_S u. The compiled core sums each joint's subtree once:
J_S[:, k] = n_k × (Σ_{i ⪰ k} m_i (r_IS_i − r_Ik)) / M for a revolute joint k.

>>> import numpy as np
>>> import robodyn as rd
>>> b = rd.ModelBuilder("1r")
>>> b.add_body("link", joint="revolute", axis="z",
...            inertia=rd.Inertia.from_diag(2.0, (0.5, 0, 0), (0, 0.1, 0.1)))
>>> m = b.build()
>>> rd.center_of_mass(m, np.zeros(1)), rd.com_jacobian(m, np.zeros(1))[:, 0]
(array([0.5, 0. , 0. ]), array([0. , 0.5, 0. ]))
"""

from __future__ import annotations

import numpy as np

from robodyn._typing import ArrayLike, FloatArray
from robodyn.errors import ModelError
from robodyn.kinematics._base import D, K, ModelCache, batch_q, cache, is_q, raise_status
from robodyn.model.model import Model

__all__ = ["center_of_mass", "com_jacobian"]


def _com(model: Model, q, want_j: bool):
    c: ModelCache = cache(model)
    if not model.total_mass > 0.0:
        raise ModelError(f"model {model.name!r} has no mass: its centre of mass is undefined")
    nj = c.nv if want_j else 0
    if is_q(q, c.qshape):
        com = np.empty(3)
        J = np.empty((3, nj))
        st = K.com(c.ints, c.floats, q, com, J, want_j)
        if st:
            raise_status(st)
        return com, J
    q2, batch = batch_q(c, q)
    com = np.empty((q2.shape[0], 3))
    J = np.empty((q2.shape[0], 3, nj))
    if batch:
        st = D.com_batch(c.ints, c.floats, q2, com, J, want_j)
    else:
        st = K.com(c.ints, c.floats, q2[0], com[0], J[0], want_j)
    if st:
        raise_status(st)
    return com.reshape(*batch, 3), J.reshape(*batch, 3, nj)


def center_of_mass(model: Model, q: ArrayLike) -> FloatArray:
    """I_r_IS (..., 3): the world position of the robot's centre of mass at q (..., nq).

    >>> import numpy as np
    >>> import robodyn as rd
    >>> b = rd.ModelBuilder("slide")
    >>> b.add_body("cart", joint="prismatic", axis="x", inertia=rd.Inertia.from_diag(1.0))
    >>> rd.center_of_mass(b.build(), np.array([[1.0], [2.0]]))
    array([[1., 0., 0.],
           [2., 0., 0.]])
    """
    return _com(model, q, False)[0]


def com_jacobian(model: Model, q: ArrayLike) -> FloatArray:
    """J_S (..., 3, nv) with ṙ_IS = J_S u (world coordinates).

    >>> import numpy as np
    >>> import robodyn as rd
    >>> b = rd.ModelBuilder("slide")
    >>> b.add_body("cart", joint="prismatic", axis="x", inertia=rd.Inertia.from_diag(1.0))
    >>> rd.com_jacobian(b.build(), np.zeros(1))
    array([[1.],
           [0.],
           [0.]])
    """
    return _com(model, q, True)[1]
