"""Tour chapter: legged robots under whole-body control as a hierarchical QP (ex. 3, ANYmal)."""

from __future__ import annotations

import time

import numpy as np

from robodyn.cli.tour._animate import animate
from robodyn.errors import ModelFileError
from robodyn.sim import legged


def _line(ctx, name: str, run, secs: float) -> None:
    m = run.metrics
    ctx.echo(f"    {name}: base error max {m['base_error_max'] * 1e3:.2f} mm "
             f"(rms {m['base_error_rms'] * 1e3:.2f}); foot slip max {m['slip']:.1e} m/s; "
             f"friction-cone margin min {m['cone_margin']:.2f} N; |τ|/τ_max max "
             f"{m['torque_ratio']:.2f}; HQP tick median {m['solve_ms_median']:.2f} ms "
             f"({secs:.1f} s)")


def run(ctx) -> list[tuple[str, str]]:
    numbers: list[tuple[str, str]] = []
    ctx.echo("  x = (u̇, F_c, τ); levels: [M −J_cᵀ −Sᵀ] x = −b − g, friction cones, |τ| ≤ τ_max "
             "> feet static > base motion > hand > posture > min τ > min F_c")
    # -- exercise 3: the planar quadruped with an arm -----------------------------------
    ctx.echo("\n  exercise 3: planar quadruped with an arm, hard contacts, controller at 400 Hz")
    dur = 1.5 if ctx.quick else 3.0
    ts = time.perf_counter()
    circ = legged.exercise3("circle", duration=dur)
    _line(ctx, f"base circle Ø 0.15 m at 1 Hz ({dur} s)", circ, time.perf_counter() - ts)
    ctx.echo(f"      hand pose held to {circ.metrics['hand_error_max'] * 1e3:.2f} mm")
    dur_w = 2.0 if ctx.quick else 3.0
    ts = time.perf_counter()
    wall = legged.exercise3("wall", duration=dur_w)
    _line(ctx, f"push the wall at x = 0.8 m with 0.7 N ({dur_w} s)", wall,
          time.perf_counter() - ts)
    ctx.echo(f"      wall force at the end {wall.metrics['wall_force']:.4f} N (desired 0.7 N); "
             f"hand height held to {wall.metrics['hand_height_error_max'] * 1e3:.3f} mm")
    numbers += [("ex3 circle base error max [mm]", f"{circ.metrics['base_error_max'] * 1e3:.3f}"),
                ("ex3 circle hand error max [mm]", f"{circ.metrics['hand_error_max'] * 1e3:.3f}"),
                ("ex3 cone margin min [N]", f"{circ.metrics['cone_margin']:.3f}"),
                ("ex3 wall force [N]", f"{wall.metrics['wall_force']:.4f}")]
    # -- ANYmal C ----------------------------------------------------------------------
    ctx.echo("\n  ANYmal C (example-robot-data), μ = 0.6, torque limits from the URDF")
    try:
        from robodyn.model.robots import anymal_c

        anymal_c()
    except ModelFileError as exc:
        ctx.echo(f"    skipped: {exc} (pip install 'robodyn[robots]')")
        for p in _plots(ctx, circ, wall, {}):
            ctx.echo(f"    plot: {p}")
        return numbers
    runs = {}
    for motion, d in (("height", 2.0), ("circle", 2.0), ("three-legs", 3.0), ("walk", 6.4)):
        if ctx.quick and motion != "circle":
            continue
        d = 1.0 if ctx.quick else d
        ts = time.perf_counter()
        runs[motion] = legged.anymal(motion, duration=d)
        _line(ctx, f"{motion} ({d} s)", runs[motion], time.perf_counter() - ts)
    if "three-legs" in runs:
        r = runs["three-legs"]
        ev = ", ".join(f"{e[1]} {e[2]} at {e[0]:.3f} s" for e in r.system.hard.events[-2:])
        ctx.echo(f"      lifted RH_FOOT by {r.metrics['lift'] * 100:.1f} cm on three legs; {ev}")
        numbers.append(("ANYmal three-legs lift [cm]", f"{r.metrics['lift'] * 100:.2f}"))
    if "walk" in runs:
        w = runs["walk"]
        ctx.echo(f"      crawled {w.metrics['distance'] * 100:.1f} cm forward in "
                 f"{w.metrics['steps']:.0f} steps (one leg at a time, 8 cm strides)")
        numbers.append(("ANYmal walk distance [cm]", f"{w.metrics['distance'] * 100:.2f}"))
    c = runs["circle"]
    numbers += [("ANYmal circle base error max [mm]", f"{c.metrics['base_error_max'] * 1e3:.3f}"),
                ("ANYmal cone margin min [N]", f"{c.metrics['cone_margin']:.3f}"),
                ("ANYmal torque ratio max", f"{c.metrics['torque_ratio']:.3f}"),
                ("ANYmal foot slip max [m/s]", f"{c.metrics['slip']:.2e}"),
                ("ANYmal HQP tick median [ms]", f"{c.metrics['solve_ms_median']:.3f}")]
    for p in _plots(ctx, circ, wall, runs):
        ctx.echo(f"    plot: {p}")
    shown = runs.get("walk") or runs["circle"]
    for thing, tr, name in ((circ.system.model, circ.trajectory, "legged_exercise3.html"),
                            (shown.system.model, shown.trajectory, "legged_anymal.html")):
        html = animate(ctx, thing, tr, name)
        if html:
            ctx.echo(f"    3D replay (opens offline): {html}")
    return numbers


def _plots(ctx, circ, wall, runs) -> list[str]:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return []
    out = []
    fig, ax = plt.subplots(1, 3, figsize=(14, 3.8))
    tr = circ.trajectory
    ax[0].plot(circ.reference[:, 0], circ.reference[:, 2], "k--", label="reference")
    ax[0].plot(tr.x[:, 0], tr.x[:, 1], label="base")
    ax[0].set(title="exercise 3: base circle", xlabel="x [m]", ylabel="z [m]", aspect="equal")
    ax[0].legend()
    F = tr.signals["contact_force"]
    for i, name in enumerate(("hind", "front")):
        ax[1].plot(tr.t, F[:, i, 1], label=f"{name} F_z")
        ax[1].plot(tr.t, F[:, i, 0], ls=":", label=f"{name} F_x")
    ax[1].set(title="simulated contact forces", xlabel="t [s]", ylabel="contact force [N]")
    ax[1].legend(fontsize=7)
    trw = wall.trajectory
    from robodyn.kinematics import frame_pose

    m = wall.system.model
    xh = np.array([frame_pose(m, x[: m.nq], "hand")[0, 3] for x in trw.x])
    fw = np.maximum(0.0, xh - 0.8) * 1000.0
    ax[2].plot(trw.t, fw, label="wall spring force")
    ax[2].axhline(0.7, color="k", ls="--", label="desired 0.7 N")
    ax[2].set(title="exercise 3: pushing the wall", xlabel="t [s]", ylabel="hand force [N]")
    ax[2].legend()
    fig.tight_layout()
    from robodyn.viz import plots

    p = plots.save(fig, ctx.out / "legged_exercise3.png", dpi=100)
    plt.close(fig)
    out.append(str(p))
    if not runs:
        return out
    walk = runs.get("walk")
    fig, ax = plt.subplots(1, 4 if walk else 3, figsize=(18 if walk else 14, 3.8))
    c = runs["circle"]
    from robodyn.kinematics import frame_pose as fp

    ma = c.system.model
    rb = np.array([fp(ma, x[: ma.nq], "base")[:3, 3] for x in c.trajectory.x])
    ax[0].plot(c.reference[:, 0], c.reference[:, 1], "k--", label="reference")
    ax[0].plot(rb[:, 0], rb[:, 1], label="base")
    ax[0].set(title="ANYmal: base circle (top view)", xlabel="x [m]", ylabel="y [m]",
              aspect="equal")
    ax[0].legend()
    F = c.trajectory.signals["contact_force"]
    ratio = np.linalg.norm(F[:, :, :2], axis=2) / np.maximum(F[:, :, 2], 1e-9)
    for i, f in enumerate(legged.ANYMAL_FEET):
        ax[1].plot(c.trajectory.t, ratio[:, i], label=f)
    ax[1].axhline(0.6, color="k", ls="--", label="μ = 0.6")
    ax[1].set(title="friction use ‖F_t‖ / F_n", xlabel="t [s]",
              ylabel="friction use ‖F_t‖ / F_n [-]")
    ax[1].legend(fontsize=7)
    if "three-legs" in runs:
        r = runs["three-legs"]
        z = np.array([fp(ma, x[: ma.nq], "RH_FOOT")[2, 3] for x in r.trajectory.x])
        ax[2].plot(r.trajectory.t, z * 100, label="RH foot height")
        ax[2].set(title="ANYmal on three legs", xlabel="t [s]", ylabel="RH foot height [cm]")
        right = ax[2].twinx()
        right.plot(r.trajectory.t, r.trajectory.signals["contact_force"][:, 3, 2], color="C1",
                   ls="--", label="RH normal force")
        right.set_ylabel("RH normal force F_n [N]")
        h1, l1 = ax[2].get_legend_handles_labels()
        h2, l2 = right.get_legend_handles_labels()
        ax[2].legend(h1 + h2, l1 + l2, fontsize=7)
    else:
        ax[2].plot(c.trajectory.t, np.abs(c.trajectory.u).max(axis=1))
        ax[2].set(title="max |τ|", xlabel="t [s]", ylabel="largest joint torque |τ| [N m]")
    if walk:
        tw = walk.trajectory
        for f in legged.ANYMAL_FEET:
            z = np.array([fp(ma, x[: ma.nq], f)[2, 3] for x in tw.x])
            ax[3].plot(tw.t, z * 100, label=f"{f} height")
        xb = np.array([fp(ma, x[: ma.nq], "base")[0, 3] for x in tw.x])
        ax[3].plot(tw.t, (xb - xb[0]) * 100, "k", lw=2, label="base x advance")
        ax[3].set(title="ANYmal crawl gait", xlabel="t [s]",
                  ylabel="foot height, base advance [cm]")
        ax[3].legend(fontsize=7)
    fig.tight_layout()
    p = plots.save(fig, ctx.out / "legged_anymal.png", dpi=100)
    plt.close(fig)
    out.append(str(p))
    return out
