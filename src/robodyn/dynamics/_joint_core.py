"""Thin Python entry to the joint-agnostic kernels (staging: not yet the public API).

:class:`JointCore` packs a :class:`~robodyn.model.joints.JointTree` (or a robodyn Model)
once, owns the per-state workspace, and calls the kernels of
:mod:`robodyn.kinematics._kernels` and :mod:`robodyn.dynamics._kernels` on one state,
turning their status into robodyn errors. It validates nothing else: it is the layer the
public functions will call after their own input checks.
"""

from __future__ import annotations

import numpy as np
from numba import types

from robodyn.dynamics import _kernels as D
from robodyn.kinematics import _kernels as K
from robodyn.model.joints import JointTree, check_status, from_model, layout

__all__ = ["JointCore", "entry_points"]

_F2 = types.float64[:, ::1]  # the model array d
_F1, _A1, _A2 = types.float64[::1], types.Array(types.float64, 1, "A"), \
    types.Array(types.float64, 2, "A")
_I = types.int64  # a frame's row in d
SIGNATURES = {
    "frame_pose": (K.frame_pose, (_F2, _I, _A1, _A2)),
    "frame_jacobian": (K.frame_jacobian, (_F2, _I, _A1, _A2)),
    "forward_kinematics": (K.forward_kinematics, (_F2, _A1)),
    "rnea": (D.rnea, (_F2, _A1, _A1, _A1, _A1)),
    "crba": (D.crba, (_F2, _A1, _A2)),
    "aba": (D.aba, (_F2, _A1, _A1, _A1, _A1)),
}
_ENTRY: dict = {}


def entry_points() -> dict:
    """The compiled entry points of the single-state kernels (compiled or loaded from the
    cache on first use for one signature each: C-contiguous model arrays, any-layout
    state arrays). Calling an entry point skips numba's per-call type dispatch."""
    if not _ENTRY:
        for name, (disp, sig) in SIGNATURES.items():
            disp.compile(sig)
            _ENTRY[name] = disp.overloads[sig].entry_point
    return _ENTRY


class JointCore:
    """Packed model (mi, mf) and the model array d = [mf | ws | mi] + frame specs: the one
    array every kernel takes (``layout.model_array``)."""

    def __init__(self, tree):
        if not isinstance(tree, JointTree):
            tree = from_model(tree)
        self.tree = tree
        self._specs = [tree.frame_spec(k) for k in range(len(tree.frames))]
        self._mi, self.mf = tree.pack()
        self._repack()
        self.nq, self.nv = tree.nq, tree.nv
        self._fs: dict = {}
        e = entry_points()
        self._pose, self._jac, self._fk = e["frame_pose"], e["frame_jacobian"], \
            e["forward_kinematics"]
        self._rnea, self._crba, self._aba = e["rnea"], e["crba"], e["aba"]

    def _repack(self) -> None:
        self.d, self._fo = layout.model_array(self._mi, self.mf, self._specs)

    @property
    def mi(self) -> np.ndarray:
        """The int records (nb + 1, NI); setting them re-packs d."""
        return self._mi

    @mi.setter
    def mi(self, mi: np.ndarray) -> None:
        self._mi = mi
        self._repack()

    def spec(self, frame) -> int:
        """The frame's row in d (what the frame kernels take)."""
        s = self._fs.get(frame)
        if s is None:
            s = self._fs[frame] = self._fo[self.tree.frame_index(frame)]
        return s

    def frame_pose(self, q, frame, out=None) -> np.ndarray:
        """world_T_frame (4, 4)."""
        out = np.empty((4, 4)) if out is None else out
        check_status(self._pose(self.d, self.spec(frame), q, out), self._mi)
        return out

    def frame_jacobian(self, q, frame, out=None) -> np.ndarray:
        """[J_P; J_R] (6, nv), world-aligned, at the frame origin."""
        out = np.empty((6, self.nv)) if out is None else out
        check_status(self._jac(self.d, self.spec(frame), q, out), self._mi)
        return out

    def body_poses(self, q) -> np.ndarray:
        """world_T_body (nb, 4, 4) of every body."""
        check_status(self._fk(self.d, q), self._mi)
        nb = self._mi.shape[0] - 1
        T = np.zeros((nb, 4, 4))
        T[:, :3, :3] = self.d[1:nb + 1, layout.W_RW:layout.W_RW + 9].reshape(nb, 3, 3)
        T[:, :3, 3] = self.d[1:nb + 1, layout.W_PW:layout.W_PW + 3]
        T[:, 3, 3] = 1.0
        return T

    def rnea(self, q, v, a, out=None) -> np.ndarray:
        """τ (nv,), armature and damping included."""
        out = np.empty(self.nv) if out is None else out
        check_status(self._rnea(self.d, q, v, a, out), self._mi)
        return out

    def crba(self, q, out=None) -> np.ndarray:
        """M(q) (nv, nv), armature included."""
        out = np.empty((self.nv, self.nv)) if out is None else out
        check_status(self._crba(self.d, q, out), self._mi)
        return out

    def aba(self, q, v, tau, out=None) -> np.ndarray:
        """q̈ (nv,) = M⁻¹ (τ − b − g), armature and damping included."""
        out = np.empty(self.nv) if out is None else out
        check_status(self._aba(self.d, q, v, tau, out), self._mi)
        return out
