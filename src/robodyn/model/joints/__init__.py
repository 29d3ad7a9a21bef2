"""Every joint type in one place, and the named model layout the compiled kernels share.

- :mod:`.layout`: joint kinds ``K_*``, the column constants of the packed model
  (``mi``/``mf``, one row per body, row 0 the world) and of the per-state workspace.
- :mod:`._joint`: the compiled joint interface — ``jcalc`` (X_λi(q) and the motion
  subspace S_i), ``jbias`` (c_J), ``s_mul``/``st_mul`` (S q̇, Sᵀ f), ``joint_neutral``,
  ``joint_integrate``, ``joint_difference`` — one dispatch on the kind each, returning
  ``BAD_KIND`` for an unknown one.
- :mod:`.tree`: :class:`JointTree`, a kinematic tree with any joint types, its packing,
  and :func:`from_model` for a robodyn ``Model``.

This module adds the Python-level configuration functions (with the errors).
"""

from __future__ import annotations

import numpy as np

from robodyn.errors import ModelError, NotOnManifoldError, SingularityError
from robodyn.model.joints import layout
from robodyn.model.joints.tree import JointSpec, JointTree, TreeBody, from_model, parse_kind

__all__ = ["JointSpec", "JointTree", "TreeBody", "check_status", "difference", "from_model",
           "integrate", "layout", "neutral", "parse_kind", "random_configuration"]


def check_status(st: int, mi: np.ndarray | None = None) -> None:
    """Raise the robodyn error of a kernel status (``OK``: nothing)."""
    if st == layout.OK:
        return
    if st == layout.BAD_KIND:
        bad = ""
        if mi is not None:
            kinds = mi[1:, layout.I_KIND]
            rows = np.flatnonzero((kinds < 0) | (kinds >= layout.N_KINDS)) + 1
            bad = f" (row {int(rows[0])}: kind {int(mi[rows[0], layout.I_KIND])})" if len(
                rows) else ""
        raise ModelError(f"unknown joint kind{bad}; the kinds are 0..{layout.N_KINDS - 1}: "
                         + ", ".join(layout.KIND_NAMES))
    if st == layout.BAD_QUAT:
        raise NotOnManifoldError("a joint quaternion has (almost) zero norm")
    if st == layout.NOT_PD:
        raise SingularityError("a joint-space inertia block is not positive definite")
    raise ModelError(f"kernel status {st}")


def _packed(tree: JointTree):
    p = getattr(tree, "_packed", None)
    if p is None:
        p = tree.pack()
        tree._packed = p
    return p


def neutral(tree: JointTree) -> np.ndarray:
    """q at every joint's neutral point (0; identity quaternions), clipped into the limits."""
    from robodyn.model.joints._joint import configuration_op

    mi, _ = _packed(tree)
    q = np.zeros(tree.nq)
    z = np.zeros(0)
    check_status(configuration_op(mi, 0, z, z, z, 0.0, q), mi)
    lo, hi = tree.lower, tree.upper
    fin = np.isfinite(lo) | np.isfinite(hi)
    q[fin] = np.clip(q[fin], lo[fin], hi[fin])
    return q


def integrate(tree: JointTree, q, v, dt: float = 1.0) -> np.ndarray:
    """q ⊕ v dt joint by joint (ξ ⊗ exp(B_ω dt) for quaternion joints), one state."""
    from robodyn.model.joints._joint import configuration_op

    mi, _ = _packed(tree)
    q = np.ascontiguousarray(q, dtype=float)
    out = q.copy()
    check_status(configuration_op(mi, 1, q, q, np.ascontiguousarray(v, dtype=float),
                                  float(dt), out), mi)
    return out


def difference(tree: JointTree, q0, q1) -> np.ndarray:
    """v with integrate(q0, v) = q1 (log(ξ0⁻¹ ⊗ ξ1) for quaternion joints), one state."""
    from robodyn.model.joints._joint import configuration_op

    mi, _ = _packed(tree)
    out = np.zeros(tree.nv)
    check_status(configuration_op(mi, 2, np.ascontiguousarray(q0, dtype=float),
                                  np.ascontiguousarray(q1, dtype=float), np.zeros(0), 0.0,
                                  out), mi)
    return out


def random_configuration(tree: JointTree, rng=None) -> np.ndarray:
    """Uniform within finite limits ([-π, π] unbounded angles, [-1, 1] m unbounded lengths);
    quaternions uniform on S³ (ξ0 ≥ 0)."""
    from robodyn.model.joints._joint import random_joint

    rng = np.random.default_rng(rng)
    q = np.zeros(tree.nq)
    for i, b in enumerate(tree.bodies):
        j, iq = b.joint, tree.idx_q[i]
        q[iq:iq + j.nq] = random_joint(j.kind, j.lower, j.upper, rng)
    return q
