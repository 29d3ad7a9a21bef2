"""``robodyn simulate SCENARIO``: run one of the course's simulations, save, plot, view.

Each scenario builds its system from the library, simulates it, and returns the
:class:`~robodyn.sim.Trajectory`, the thing to show in the viewer, the key numbers
and the signals to plot. ``--out DIR`` writes ``SCENARIO.npz`` (Trajectory.save) and
``SCENARIO.png``; ``--view`` writes ``SCENARIO.html``, the offline 3D replay.

>>> sorted(SCENARIOS)[:3]
['hexacopter-step', 'irb120-pd', 'irb120-wall']
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from robodyn.cli._clock import compile_clock
from robodyn.errors import InputError

__all__ = ["SCENARIOS", "Result", "Scenario", "add_parser", "run_scenario"]


@dataclass
class Result:
    trajectory: object          # robodyn.sim.Trajectory
    show: object                # what the viewer draws (Model, RobotSystem, vehicle)
    numbers: list[tuple[str, str]]
    # (quantity, label or one label per column, values (N, k), unit)
    plot: list[tuple[str, str | tuple[str, ...], np.ndarray, str]]


@dataclass(frozen=True)
class Scenario:
    name: str
    title: str
    duration: float
    dt: float
    run: Callable[[float, float], Result]


def _pendulum(duration: float, dt: float) -> Result:
    import robodyn as rd

    m = rd.models.pendulum()
    sys_ = rd.sim.RobotSystem(m)
    q0 = 1.0
    tr = rd.sim.simulate(sys_, [q0, 0.0], duration, dt, progress=False)
    q, v = tr.x[:, 0], tr.x[:, 1]
    # E = ½ m L² q̇² − m g L cos q (L = m = 1)
    E = 0.5 * v**2 - 9.81 * np.cos(q)
    up = np.flatnonzero((q[:-1] < 0) & (q[1:] >= 0))
    period = float(np.mean(np.diff(tr.t[up]))) if len(up) > 1 else math.nan
    k = math.sin(q0 / 2)
    from scipy.special import ellipk
    exact = 4 * math.sqrt(1 / 9.81) * float(ellipk(k**2))
    return Result(tr, m, [("period [s]", f"{period:.4f}"),
                          ("exact period 4√(L/g) K(sin²(q0/2)) [s]", f"{exact:.4f}"),
                          ("energy drift |ΔE|/|E0|", f"{abs(E[-1] - E[0]) / abs(E[0]):.2e}")],
                  [("pendulum angle", "q", q[:, None], "rad"),
                   ("energy", "E", E[:, None], "J")])


def _irb120_pd(duration: float, dt: float) -> Result:
    import robodyn as rd
    from robodyn.cli.tour.control import KD_PD, KP_PD, Q_START, Q_TARGET
    from robodyn.control.dynamic import JointImpedance

    m = rd.models.irb120()
    ctrl = JointImpedance(m, KP_PD, KD_PD, Q_TARGET)
    tr = rd.sim.simulate(rd.sim.RobotSystem(m), np.r_[Q_START, np.zeros(6)], duration, dt,
                         controller=ctrl, progress=False, log_every=max(1, round(2e-3 / dt)))
    e = Q_TARGET - tr.x[:, :6]
    return Result(tr, m, [("initial max joint error [rad]", f"{np.abs(e[0]).max():.4f}"),
                          ("final max joint error [rad]", f"{np.abs(e[-1]).max():.2e}")],
                  [("joint error q* − q", "e", e, "rad")])


def _irb120_wall(duration: float, dt: float) -> Result:
    import robodyn as rd
    from robodyn.cli.tour.control import (
        D_WALL,
        F_N,
        K_WALL,
        KD_H,
        KP_H,
        Q_WALL,
        S_M,
        _circle,
    )
    from robodyn.control.dynamic import HybridForceMotionControl
    from robodyn.sim.contacts import Plane, SoftContact

    m = rd.models.irb120()
    T0 = rd.frame_pose(m, Q_WALL, "ee")
    wall = SoftContact("ee", Plane.wall(T0[0, 3] - F_N / K_WALL), stiffness=K_WALL,
                       damping=D_WALL)
    ctrl = HybridForceMotionControl(m, "ee", _circle(T0), np.r_[F_N, np.zeros(5)], S_M, KP_H,
                                    KD_H)
    system = rd.sim.RobotSystem(m, contacts=[wall])
    tr = rd.sim.simulate(system, np.r_[Q_WALL, np.zeros(6)], duration, dt, controller=ctrl,
                         progress=False, log_every=max(1, round(2e-3 / dt)))
    Fn = np.array([-wall.forces(m, x[:6], x[6:])[0][0, 0] for x in tr.x])
    return Result(tr, system, [("desired normal force [N]", f"{F_N:.1f}"),
                               ("final normal force [N]", f"{Fn[-1]:.4f}")],
                  [("wall normal force", "F_n", Fn[:, None], "N")])


def _hexacopter_step(duration: float, dt: float) -> Result:
    import robodyn.sim as sim
    from robodyn import rotorcraft as rc

    hexa = rc.hexacopter()
    casc = rc.CourseCascade(hexa, rc.Step((0, 0, 1), (1, 0, 1.5), t_step=1.0))
    tr = sim.simulate(hexa, hexa.hover_state((0, 0, 1)), duration, dt, controller=casc,
                      progress=False)
    e = np.linalg.norm(tr.x[:, :3] - [1, 0, 1.5], axis=1)
    return Result(tr, hexa, [("x overshoot [m]", f"{tr.x[:, 0].max() - 1.0:.4f}"),
                             ("final position error [m]", f"{e[-1]:.2e}")],
                  [("position", ("x", "y", "z"), tr.x[:, :3], "m"),
                   ("rotor speed", "ω", tr.u, "rad/s")])


def _techpod_loiter(duration: float, dt: float) -> Result:
    from robodyn import fixedwing as fw
    from robodyn.sim import Trajectory

    ac = fw.techpod()
    r = fw.trim(ac, 13.0)
    x0 = r.state.copy()
    x0[11] = -100.0
    ap = fw.Autopilot(ac, r).loiter((0.0, 150.0), 80.0, clockwise=True, altitude=100.0)
    ft = fw.rollout(ac, x0, duration, dt=dt, autopilot=ap)
    tr = Trajectory(ft.t, ft.x, ft.u, info={**ft.info, "engine": "fixedwing.rollout"})
    d = np.hypot(tr.x[:, 9], tr.x[:, 10] - 150.0)
    late = tr.t >= tr.t[-1] / 2
    return Result(tr, ac, [("loiter radius [m]", "80"),
                           ("max |distance − 80 m|, second half [m]",
                            f"{np.abs(d[late] - 80.0).max():.3f}"),
                           ("final altitude [m]", f"{-tr.x[-1, 11]:.2f}")],
                  [("distance to the loiter centre", "|r − c|", d[:, None], "m"),
                   ("altitude", "h", -tr.x[:, 11:12], "m")])


SCENARIOS: dict[str, Scenario] = {s.name: s for s in (
    Scenario("pendulum", "a 1 m, 1 kg pendulum swinging from 1 rad (RK4)", 5.0, 1e-3,
             _pendulum),
    Scenario("irb120-pd", "IRB 120 joint PD with gravity compensation (exercise 2b)", 1.0,
             1e-4, _irb120_pd),
    Scenario("irb120-wall", "IRB 120 hybrid force control against a wall (window cleaning)",
             1.0, 2e-4, _irb120_wall),
    Scenario("hexacopter-step", "course hexacopter: cascade step (0,0,1) → (1,0,1.5) m",
             6.0, 5e-3, _hexacopter_step),
    Scenario("techpod-loiter", "Techpod: trim at 13 m/s, L1 loiter on an 80 m circle",
             60.0, 1e-2, _techpod_loiter),
)}


def _find(name: str) -> Scenario:
    try:
        return SCENARIOS[name]
    except KeyError:
        raise InputError(f"unknown scenario {name!r}; choose one of: "
                         f"{', '.join(SCENARIOS)}") from None


def _plot(res: Result, path: Path, title: str) -> Path | None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from robodyn.viz import plots
    except ImportError:
        return None
    t = res.trajectory.t
    fig, axes = plt.subplots(len(res.plot), 1, figsize=(7, 2.6 * len(res.plot)), sharex=True,
                             squeeze=False)
    for ax, (name, label, y, unit) in zip(axes[:, 0], res.plot):
        y = np.asarray(y).reshape(len(t) if len(y) == len(t) else len(y), -1)
        tt = t[:len(y)]
        names = (label if not isinstance(label, str) else
                 [f"{label}{k + 1}" for k in range(y.shape[1])] if y.shape[1] > 1 else [label])
        for k in range(y.shape[1]):
            ax.plot(tt, y[:, k], lw=1.2, label=names[k])
        ax.set(title=name, ylabel=f"{name} [{unit}]")
        if y.shape[1] > 1:
            ax.legend(fontsize=7, ncol=min(y.shape[1], 6), loc="best")
    axes[-1, 0].set_xlabel("t [s]")
    fig.suptitle(title)
    fig.tight_layout()
    path = plots.save(fig, path, dpi=90)
    plt.close(fig)
    return path


def run_scenario(name: str, duration: float | None = None, dt: float | None = None,
                 out: Path | None = None, view: bool = False, echo=print) -> Result:
    """Run scenario ``name``; with ``out`` write SCENARIO.npz / .png (and .html if ``view``)."""
    sc = _find(name)
    duration = sc.duration if duration is None else float(duration)
    dt = sc.dt if dt is None else float(dt)
    if not (math.isfinite(duration) and duration > 0):
        raise InputError(f"--duration must be a positive number of seconds, got {duration}")
    if not (math.isfinite(dt) and 0 < dt <= duration):
        raise InputError(f"--dt must be positive and at most the duration ({duration} s), "
                         f"got {dt}")
    if duration / dt > 5e6:
        raise InputError(f"{duration / dt:.3g} steps is too many (at most 5e6); "
                         "raise --dt or shorten --duration")
    if view and out is not None:
        _require_viser("view=True")  # before the simulation, not after it
    echo(f"{sc.name}: {sc.title}")
    echo(f"  duration {duration:g} s, dt {dt:g} s")
    with compile_clock() as compiling:
        t0 = time.perf_counter()
        res = sc.run(duration, dt)
        wall = time.perf_counter() - t0
    tr = res.trajectory
    spent = min(compiling.seconds, wall)
    run = max(wall - spent, 1e-9)
    note = (f"; plus {spent:.1f} s compiling kernels once, cached for later runs"
            if spent >= 0.5 else "")
    echo(f"  {len(tr)} samples, {run:.2f} s wall ({duration / run:.3g}× real time{note})")
    width = max(len(lbl) for lbl, _ in res.numbers)
    for label, value in res.numbers:
        echo(f"  {label:<{width}}  {value}")
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        echo(f"  trajectory: {tr.save(out / f'{sc.name}.npz')}")
        png = _plot(res, out / f"{sc.name}.png", f"{sc.name}: {sc.title}")
        echo(f"  plot:       {png}" if png else "  plot:       skipped (no matplotlib; "
             "pip install 'robodyn[plot]')")
        if view:
            from robodyn.viz import export_html

            echo(f"  viewer:     {export_html(res.show, tr, out / f'{sc.name}.html')}")
    return res


def _serve(res: Result, port: int, speed: float) -> None:  # pragma: no cover - interactive
    from robodyn.viz import Viewer

    v = Viewer(res.show, port=port)
    print(f"  live viewer at {v.url} (Ctrl-C to stop); replaying at {speed:g}× real time")
    try:
        while True:
            v.play(res.trajectory, speed=speed)
            time.sleep(1.0)
    finally:
        v.close()


DEFAULT_VIEW_OUT = "sim"
"""Where ``--view`` writes its files when ``--out`` is not given (git-ignored here)."""


def _require_viser(option: str) -> None:
    if importlib.util.find_spec("viser") is None:
        raise InputError(f"{option} needs the 3D viewer (viser): pip install 'robodyn[viz]' "
                         "(nothing was simulated)")


def _cmd(args: argparse.Namespace) -> int:
    if args.list or args.scenario is None:
        if args.scenario is None and not args.list:
            raise InputError("name a scenario (robodyn simulate --list shows them)")
        for sc in SCENARIOS.values():
            print(f"{sc.name:<16} {sc.title} ({sc.duration:g} s, dt {sc.dt:g} s)")
        return 0
    if args.view or args.serve is not None:
        _require_viser("--view" if args.view else "--serve")  # before the simulation runs
    out = Path(args.out) if args.out else None
    if args.view and out is None:
        out = Path(DEFAULT_VIEW_OUT)
    res = run_scenario(args.scenario, args.duration, args.dt, out, view=args.view)
    if args.serve is not None:
        _serve(res, args.serve, args.speed)
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser(
        "simulate",
        help="run a simulation scenario (robot arm, pendulum, hexacopter, Techpod)",
        description="Run one of the course's simulations; print its key numbers, and with "
                    "--out write the Trajectory (.npz), a plot (.png) and, with --view, "
                    "an offline 3D replay (.html).",
    )
    p.add_argument("scenario", nargs="?", metavar="SCENARIO",
                   help=f"one of: {', '.join(SCENARIOS)}")
    p.add_argument("--list", action="store_true", help="list the scenarios and exit")
    p.add_argument("--duration", type=float, metavar="S", help="simulated seconds")
    p.add_argument("--dt", type=float, metavar="S", help="integration step [s]")
    p.add_argument("--out", metavar="DIR", help="write SCENARIO.npz and SCENARIO.png here")
    p.add_argument("--view", action="store_true",
                   help="also write SCENARIO.html, a 3D replay that opens offline, into --out "
                        f"(default {DEFAULT_VIEW_OUT}/; needs the viz extra)")
    p.add_argument("--serve", type=int, metavar="PORT", nargs="?", const=8080,
                   help="after the run, replay it in a live viewer at http://127.0.0.1:PORT")
    p.add_argument("--speed", type=float, default=1.0, help="replay speed for --serve")
    p.set_defaults(func=_cmd)
