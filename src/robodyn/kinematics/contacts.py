"""Contact constraints: stacked contact Jacobians, their rank analysis, N_c.

A contact i that does not move, I_r_IC_i = const, gives J_c,i u = 0 (and
J_c,i u̇ + J̇_c,i u = 0). Stacking n_c contacts, J_c = [J_c,1; …; J_c,nc]
(3 n_c × nv for point contacts, 6 n_c × nv for full pose contacts).

>>> import numpy as np
>>> import robodyn as rd
>>> b = rd.ModelBuilder("2r")
>>> b.add_body("l1", joint="revolute", axis="z")
>>> b.add_body("l2", parent="l1", joint="revolute", axis="z", xyz=(1.0, 0, 0))
>>> b.add_frame("ee", body="l2", xyz=(1.0, 0, 0))
>>> m = b.build()
>>> rd.contact_jacobian(m, np.zeros(2), ["ee", "l2"]).shape
(6, 2)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robodyn._typing import ArrayLike, FloatArray, FrameRefs
from robodyn.errors import InputError
from robodyn.kinematics.jacobians import frame_jacobian
from robodyn.model.model import Model

__all__ = ["ContactAnalysis", "contact_analysis", "contact_jacobian"]

_ROWS = {"position": 3, "pose": 6}


def contact_jacobian(model: Model, q: ArrayLike, frames: FrameRefs,
                     rows: str = "position") -> FloatArray:
    """J_c (..., k n_c, nv): world-aligned Jacobians of the contact ``frames`` stacked.

    ``rows="position"`` (point contacts: J_P of each frame origin, k = 3) or
    ``"pose"`` (full contacts, [J_P; J_R], k = 6).

    >>> import numpy as np
    >>> import robodyn as rd
    >>> b = rd.ModelBuilder("1r")
    >>> b.add_body("link", joint="revolute", axis="z")
    >>> b.add_frame("tip", body="link", xyz=(1.0, 0.0, 0.0))
    >>> rd.contact_jacobian(b.build(), np.zeros(1), ["tip"], rows="pose")[:, 0]
    array([0., 1., 0., 0., 0., 1.])
    """
    if rows not in _ROWS:
        raise InputError(f"rows must be one of {sorted(_ROWS)}, got {rows!r}")
    if isinstance(frames, str | int | np.integer):
        frames = [frames]
    frames = list(frames)
    if not frames:
        raise InputError("frames must name at least one contact frame")
    k = _ROWS[rows]
    return np.concatenate([frame_jacobian(model, q, f)[..., :k, :] for f in frames], axis=-2)


@dataclass(frozen=True)
class ContactAnalysis:
    """The lecture's analysis of a contact set (arrays carry the batch shape of q).

    - ``J_c`` (..., m, nv): the stacked contact Jacobian, m = ``n_rows``;
    - ``rank``: rank(J_c), the number of independent constraints (constrained DoFs);
    - ``redundant``: m − rank(J_c), the dependent constraints (internal: they
      carry contact forces that do no work, e.g. squeezing between two feet);
    - ``unconstrained``: nv − rank(J_c), the DoFs left free by the contacts
      (the dimension of N_c's range);
    - ``base_constrained``: rank of J_c's six floating-base columns, the base
      DoFs the contacts constrain (0 for a fixed base);
    - ``base_uncontrollable``: 6 − base_constrained, base DoFs no contact force
      can act on (0 for a fixed base);
    - ``N_c`` (..., nv, nv): the null-space projector I − J_c⁺ J_c (J_c N_c = 0).
    """

    J_c: np.ndarray
    n_rows: int
    rank: np.ndarray | int
    redundant: np.ndarray | int
    unconstrained: np.ndarray | int
    base_constrained: np.ndarray | int
    base_uncontrollable: np.ndarray | int
    N_c: np.ndarray


def _rank_and_projector(A: np.ndarray, tol):
    _, S, Vt = np.linalg.svd(A, full_matrices=True)
    smax = S.max(axis=-1, initial=0.0)
    eps = (max(A.shape[-2:]) * np.finfo(float).eps * smax) if tol is None else np.asarray(tol)
    keep = S > np.expand_dims(eps, -1)
    rank = keep.sum(axis=-1)
    V = np.swapaxes(Vt, -1, -2)[..., : S.shape[-1]]
    Vr = V * keep[..., None, :]
    P = Vr @ np.swapaxes(Vr, -1, -2)
    return rank, P


def _scalar(x):
    return int(x) if np.ndim(x) == 0 else x


def contact_analysis(model: Model, q: ArrayLike, frames: FrameRefs, rows: str = "position",
                     tol: float | None = None) -> ContactAnalysis:
    """Rank analysis of the contacts at ``frames`` (see :class:`ContactAnalysis`).

    Ranks count singular values above ``tol`` (default: max(m, nv) · ε · σ_max,
    numpy's ``matrix_rank`` rule).

    >>> import numpy as np
    >>> import robodyn as rd
    >>> b = rd.ModelBuilder("2r")
    >>> b.add_body("l1", joint="revolute", axis="z")
    >>> b.add_body("l2", parent="l1", joint="revolute", axis="z", xyz=(1.0, 0, 0))
    >>> b.add_frame("ee", body="l2", xyz=(1.0, 0, 0))
    >>> a = rd.contact_analysis(b.build(), np.array([0.0, 0.5]), ["ee"])
    >>> a.rank, a.redundant, a.unconstrained
    (2, 1, 0)
    """
    J = contact_jacobian(model, q, frames, rows)
    m, nv = J.shape[-2:]
    rank, P = _rank_and_projector(J, tol)
    N = np.eye(nv) - P
    if model.floating_base:
        base_rank, _ = _rank_and_projector(J[..., :6], tol)
        base_unc = 6 - base_rank
    else:
        base_rank = np.zeros_like(rank)
        base_unc = np.zeros_like(rank)
    return ContactAnalysis(J, m, _scalar(rank), _scalar(m - rank), _scalar(nv - rank),
                           _scalar(base_rank), _scalar(base_unc), N)
