"""A statically stable crawl gait as a reference for the whole-body controller.

One leg swings at a time, in the order RH, RF, LH, LF. Each step has two phases:

1. shift (``t_shift``): the base moves (quintic blend) so that its horizontal position
   lies well inside the support triangle of the three other feet:
   r_B,xy = mean(feet) + k (centroid(support) − mean(feet)) + offset, and forward by
   a quarter of the stride;
2. swing (``t_swing``): the foot leaves the contact set and follows
   p(s) = p0 + s Δ + h sin(π s) e_z (s a quintic blend of time), Δ = (stride, 0, −depth):
   it aims ``depth`` below the ground so that it touches down; the contact is
   re-activated as soon as the foot is within 1 mm of the ground.

:meth:`CrawlGait.__call__` is the controller's ``reference(t, controller)``; it sets
the base pose task, the swing-foot position task and the controller's contacts.
"""

from __future__ import annotations

import math

import numpy as np

from robodyn.kinematics.forward import frame_pose

__all__ = ["CrawlGait"]


def _blend(s: float) -> tuple[float, float, float]:
    s = min(max(s, 0.0), 1.0)
    return (10 * s**3 - 15 * s**4 + 6 * s**5, 30 * s**2 - 60 * s**3 + 30 * s**4,
            60 * s - 180 * s**2 + 120 * s**3)


class CrawlGait:
    """Crawl-gait reference (see the module doc) for ``feet`` starting at (q0)."""

    def __init__(self, model, q0, feet, base_task, swing_task, *, stride: float = 0.08,
                 height: float = 0.08, t_shift: float = 0.8, t_swing: float = 0.7,
                 k_support: float = 0.45, depth: float = 0.01,
                 order=("RH_FOOT", "RF_FOOT", "LH_FOOT", "LF_FOOT")):
        self.model, self.feet, self.order = model, tuple(feet), tuple(order)
        self.base, self.swing = base_task, swing_task
        self.stride, self.height, self.depth = stride, height, depth
        self.t_shift, self.t_swing, self.k = t_shift, t_swing, k_support
        self.T0 = frame_pose(model, q0, "base")
        self.foot = {f: frame_pose(model, q0, f)[:3, 3].copy() for f in self.feet}
        self.offset = self.T0[:2, 3] - np.mean([self.foot[f] for f in self.feet], axis=0)[:2]
        self.period = t_shift + t_swing
        self.segments: list[tuple[float, np.ndarray, np.ndarray]] = []
        self.step = -1
        self.landed = True
        self.history: list[tuple[float, str, str]] = []

    def _base_goal(self, k: int) -> np.ndarray:
        leg = self.order[k % len(self.order)]
        pts = np.array([self.foot[f] for f in self.feet])
        sup = np.array([self.foot[f] for f in self.feet if f != leg])
        xy = pts.mean(axis=0)[:2] + self.k * (sup.mean(axis=0)[:2] - pts.mean(axis=0)[:2])
        xy = xy + self.offset + [self.stride / len(self.order), 0.0]
        return np.array([xy[0], xy[1], self.T0[2, 3]])

    def base_reference(self, t: float):
        """(r, v, a) of the base at t: the shift of the step running at t (after the run: any
        t, from the recorded segments)."""
        seg = self.segments[0]
        for sg in self.segments:
            if sg[0] <= t + 1e-12:
                seg = sg
        t0, start, goal = seg
        p, dp, ddp = _blend((t - t0) / self.t_shift)
        d = goal - start
        return start + p * d, dp / self.t_shift * d, ddp / self.t_shift**2 * d

    def __call__(self, t: float, ctrl) -> None:
        k, tau = divmod(t, self.period)
        k = int(k)
        if k != self.step:                       # a new step: its shift starts where we are
            if not self.landed:                  # the last foot never touched: land it now
                ctrl.set_contacts(self.feet)
                self.landed = True
            start = self.segments[-1][2] if self.segments else self.T0[:3, 3].copy()
            self.segments.append((k * self.period, start, self._base_goal(k)))
            self.step = k
        r, v, a = self.base_reference(t)
        T = self.T0.copy()
        T[:3, 3] = r
        self.base.set_target(T, np.concatenate([v, np.zeros(3)]),
                             np.concatenate([a, np.zeros(3)]))
        leg = self.order[k % len(self.order)]
        if tau < self.t_shift:
            self.swing.weight = np.zeros(1)
            return
        if self.landed and len(ctrl.active) == len(self.feet) and tau < self.t_shift + 0.05:
            ctrl.set_contacts([f for f in self.feet if f != leg])
            self.swing.frame = leg
            self.landed = False
            self.history.append((t, "lift", leg))
        if self.landed:
            self.swing.weight = np.zeros(1)
            return
        s = (tau - self.t_shift) / self.t_swing
        p, dp, ddp = _blend(s)
        p0 = self.foot[leg]
        d = np.array([self.stride, 0.0, -self.depth])
        z = self.height * math.sin(math.pi * min(s, 1.0))
        dz = self.height * math.pi * math.cos(math.pi * min(s, 1.0)) / self.t_swing
        ddz = -self.height * math.pi**2 * math.sin(math.pi * min(s, 1.0)) / self.t_swing**2
        k1 = 1.0 / self.t_swing
        self.swing.weight = np.ones(1)
        self.swing.set_target(p0 + p * d + [0.0, 0.0, z],
                              dp * k1 * d + [0.0, 0.0, dz], ddp * k1 * k1 * d + [0.0, 0.0, ddz])
        if s > 0.5 and ctrl.q is not None:
            r_foot = frame_pose(self.model, ctrl.q, leg)[:3, 3]
            if r_foot[2] <= p0[2] + 1e-3:        # touchdown: back on four feet
                ctrl.set_contacts(self.feet)
                self.foot[leg] = np.array([r_foot[0], r_foot[1], p0[2]])
                self.landed = True
                self.swing.weight = np.zeros(1)
                self.history.append((t, "touchdown", leg))
