"""Benchmark one whole-body control tick of ANYmal C against a plain Python QP cascade.

    python benchmarks/wbc.py [--quick] [--markdown]

A tick = model update (M, b + g, four contact Jacobians and J̇_c u) + task assembly +
the hierarchical QP, for ANYmal C with four contacts (friction pyramids of 4 edges,
torque limits) and four levels: [equations of motion, fixed feet, cones, torque
limits] > base pose > posture > min torque and force. Two states: standing with a
modest base acceleration (no inequality active) and a hard sideways push (friction
cones active, so every level below them needs a QP). The peer solves the *same*
levels by a straightforward cascade over ``qpsolvers`` with explicit locking of the
higher levels (benchmarks/_cascade_reference.py), DAQP underneath, in the same run.
Ratios are peer time / robodyn time (> 1: robodyn is faster). Target: a tick ≤ 1 ms.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import timeit

import numpy as np

import robodyn as rd
from _cascade_reference import cascade_solve, random_anymal_hierarchy
from _report import write_section
from robodyn.control import wbc
from robodyn.sim.legged import ANYMAL_FEET, anymal_standing


def _setup(push: bool):
    m = rd.models.anymal_c()
    q = anymal_standing(m)
    rng = np.random.default_rng(0)
    u = rng.normal(size=m.nv) * 0.05
    T = rd.frame_pose(m, q, "base")
    T[:3, 3] += [0.01, 0.02, 0.01]
    base = rd.FramePoseTask("base", T, kp=400.0, kd=40.0)
    if push:
        base.a_ref = np.array([0.0, 12.0, 0.0, 0.0, 0.0, 0.0])   # beyond μ = 0.6: cones bind
    hier = [[wbc.EquationsOfMotion(), wbc.ContactConstraint(), wbc.FrictionCones(),
             wbc.TorqueLimits()],
            [wbc.MotionTask(base)],
            [wbc.MotionTask(rd.PostureTask(q, joints=m.joint_names[1:], kp=50.0, kd=10.0))],
            [wbc.TorqueMinimization(weight=1e-4), wbc.ContactForceMinimization(weight=1e-5)]]
    ctrl = wbc.WholeBodyController(m, [wbc.Contact(f, mu=0.6) for f in ANYMAL_FEET], hier)
    return m, q, u, ctrl


def _peer_tick(m, q, u, ctrl):
    s = wbc.WholeBodyState(m, q, u, ctrl.contacts, ctrl.S)
    levels = [wbc.assemble_level(t, s) for t in ctrl.hierarchy]
    return cascade_solve(levels, s.n, solver="daqp")


def _timed(m, q, u, ctrl, levels, n):
    return [lambda: ctrl.solve(q, u), lambda: _peer_tick(m, q, u, ctrl),
            lambda: wbc.solve_hierarchy(levels, n),
            lambda: cascade_solve(levels, n, solver="daqp")]


def interleaved_us(fns, number: int, repeat: int) -> list[float]:
    for f in fns:
        f()
    times: list[list[float]] = [[] for _ in fns]
    for _ in range(repeat):
        for i, f in enumerate(fns):
            times[i].append(timeit.timeit(f, number=number) / number * 1e6)
    return [statistics.median(t) for t in times]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--markdown", action="store_true", help="write docs/benchmarks.md section")
    args = ap.parse_args()
    number, repeat = (20, 5) if args.quick else (100, 9)
    rows = []
    for label, push in (("standing, no inequality active", False),
                        ("sideways push, friction cones active", True)):
        m, q, u, ctrl = _setup(push)
        sol = ctrl.solve(q, u)
        x_peer = _peer_tick(m, q, u, ctrl)
        s = sol.state
        levels = [wbc.assemble_level(t, s) for t in ctrl.hierarchy]
        res = wbc.solve_hierarchy(levels, s.n)
        # the two answers must agree on what the priorities decide: the levels' residuals
        agree = max(abs(np.linalg.norm(lv.A @ x_peer - lv.b) - r.residual)
                    for lv, r in zip(levels, res.levels) if lv.A is not None)
        t_tick, t_peer, t_hqp, t_casc = interleaved_us(_timed(m, q, u, ctrl, levels, s.n),
                                                       number, repeat)
        rows.append((label, t_tick, t_peer, t_hqp, t_casc, res.qp_calls, agree))
    # the solvers alone on random ANYmal-sized hierarchies (n = 48, hard cones and limits)
    rng = np.random.default_rng(0)
    rand = []
    for _ in range(10 if args.quick else 20):
        hd = random_anymal_hierarchy(rng, 4)
        lv = [wbc.Level(**d) for d in hd]
        a, b = interleaved_us([lambda lv=lv: wbc.solve_hierarchy(lv, 48),
                               lambda lv=lv: cascade_solve(lv, 48, solver="daqp")],
                              max(2, number // 10), repeat)
        rand.append((a, b))
    ra, rb = (statistics.median(x) for x in zip(*rand))
    head = (f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
            f"load average {os.getloadavg()[0]:.1f}; ANYmal C, n = {s.n} variables, 4 levels, "
            f"4 contacts. Δ residual: the largest difference of a level's residual ‖A x − b‖ "
            f"between the two (the cascade's 1e-8 regularization of ‖x‖²).")
    lines = [head, "",
             "| state | robodyn tick [µs] | qpsolvers cascade tick [µs] | ratio | robodyn HQP "
             "[µs] | cascade HQP [µs] | ratio | QP calls | Δ residual |",
             "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for label, a, b, c, d, calls, agree in rows:
        lines.append(f"| {label} | {a:.0f} | {b:.0f} | {b / a:.1f}× | {c:.0f} | {d:.0f} | "
                     f"{d / c:.1f}× | {calls} | {agree:.1e} |")
    lines += ["", f"Random ANYmal-sized hierarchies (n = 48, 20 of them, the solvers alone, "
              f"`_cascade_reference.random_anymal_hierarchy`): robodyn {ra:.0f} µs, qpsolvers "
              f"cascade {rb:.0f} µs, ratio {rb / ra:.1f}×."]
    body = "\n".join(lines)
    print(body)
    if args.markdown:
        write_section("## Whole-body control (benchmarks/wbc.py)",
                      "## Whole-body control (benchmarks/wbc.py)\n\n" + __doc__.split("\n\n")[2]
                      + "\n\n" + body + "\n")


if __name__ == "__main__":
    main()
