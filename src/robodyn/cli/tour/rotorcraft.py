"""Tour chapter: the course hexacopter (exercise 4) and multicopter control.

Hover speeds and momentum theory, the allocation matrix and its inverse, the exercise-4
cascade's step response (through ``robodyn.sim.simulate``), a circle flown by Lee's
geometric controller, and a hover with one failed rotor. Plots go to ctx.out as PNG when
matplotlib is importable.
"""

from __future__ import annotations

import math

import numpy as np

from robodyn import rotorcraft as rc
from robodyn.cli.tour._animate import animate
from robodyn.spatial import quat_to_rotmat, rotmat_to_euler, rotvec_to_quat


def _v(x, p: int = 4) -> str:
    return np.array2string(np.asarray(x), precision=p, suppress_small=True, floatmode="fixed",
                           max_line_width=120)


def _plt():
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    return plt


def _flight_plot(ctx, name: str, t, x, u, title: str, ref=None) -> str | None:
    """Position, attitude (ZYX) and rotor speeds over time; one PNG."""
    plt = _plt()
    if plt is None:
        return None
    eul = np.degrees(rotmat_to_euler(quat_to_rotmat(x[:, 3:7]), "zyx"))
    fig, ax = plt.subplots(3, 1, figsize=(7, 7.5), sharex=True)
    for k, lbl in enumerate("xyz"):
        ax[0].plot(t, x[:, k], label=lbl)
        if ref is not None:
            ax[0].plot(t, ref[:, k], "k:", lw=0.8)
    ax[0].set_ylabel("position [m]")
    ax[0].legend(loc="best", fontsize=8)
    for k, lbl in enumerate(("yaw", "pitch", "roll")):
        ax[1].plot(t, eul[:, k], label=lbl)
    ax[1].set_ylabel("attitude [deg]")
    ax[1].legend(loc="best", fontsize=8)
    for i in range(u.shape[1]):
        ax[2].step(t[:-1], u[:, i], where="post", lw=0.9, label=f"ω{i + 1}")
    ax[2].set_ylabel("rotor speed [rad/s]")
    ax[2].set_xlabel("t [s]")
    ax[2].legend(loc="best", fontsize=7, ncol=3)
    fig.suptitle(title)
    fig.tight_layout()
    from robodyn.viz import plots

    path = plots.save(fig, ctx.out / name, dpi=90)
    plt.close(fig)
    return str(path)


def _track_plot(ctx, name: str, x, ref) -> str | None:
    plt = _plt()
    if plt is None:
        return None
    fig = plt.figure(figsize=(6, 5))
    ax = fig.add_subplot(projection="3d")
    ax.plot(ref[:, 0], ref[:, 1], ref[:, 2], "k:", lw=1, label="reference")
    ax.plot(x[:, 0], x[:, 1], x[:, 2], lw=1.5, label="flown")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title("circle: flown against the reference")
    # one scale on all three axes: a 1 cm height transient must not fill the z axis
    from robodyn.viz import plots

    pts = np.concatenate([x[:, :3], ref[:, :3]])
    span = float(np.ptp(pts, axis=0).max())
    for axis in "xyz":
        plots.min_span(ax, span, axis)
    ax.set_box_aspect((1.0, 1.0, 1.0))
    ax.legend()
    path = plots.save(fig, ctx.out / name, dpi=90)
    plt.close(fig)
    return str(path)


def run(ctx) -> list[tuple[str, str]]:
    import robodyn.sim as sim

    echo = ctx.echo
    hexa = rc.hexacopter()
    p = hexa.params

    # 1. hover: rotor speeds and momentum theory
    w0 = hexa.hover_rotor_speeds()
    w_formula = math.sqrt(p.mass * p.gravity / (6 * p.thrust_constant))
    mt = rc.momentum_theory.hover(p.mass * p.gravity / 6, p.rotor_radius)
    echo("Course hexacopter: m = 1.5 kg, b = 8.5e-6 N s², d = 8.04e-5 N m s², arm 0.215 m,")
    echo("  Θ = diag(0.034, 0.034, 0.09) kg m², rotor i at 30° + 60°(i−1), alternating spins.")
    echo(f"hover rotor speeds ω = {_v(w0, 3)} rad/s;  √(m g / (6 b)) = {w_formula:.3f} rad/s")
    echo(f"momentum theory per rotor (R = {p.rotor_radius} m, an assumed prop size): "
         f"v_h = {mt.induced_velocity:.3f} m/s, P_ideal = {mt.power:.2f} W "
         f"({6 * mt.power:.1f} W for six)")

    # 2. allocation
    A = hexa.allocation_matrix()
    echo("")
    echo("allocation matrix A (rows T, M_x, M_y, M_z; U = A ω²):")
    echo(np.array2string(A, formatter={"float_kind": lambda v: f"{v: .3e}"}, max_line_width=120))
    alloc = rc.Allocator(hexa, "clip")
    U = np.array([p.mass * p.gravity * 1.1, 0.05, -0.08, 0.02])
    w = alloc(U)
    back = rc.delivered_wrench(hexa, w)
    alloc_err = float(np.abs(back - U).max())
    echo(f"U = {_v(U)} → ω = A⁺U (ω² ≥ 0) = {_v(w, 2)} → A ω² = {_v(back)} "
         f"(error {alloc_err:.1e})")

    # 3. exercise-4 cascade: set-point step, simulated by robodyn.sim
    T = 6.0 if ctx.quick else 10.0
    step = rc.Step((0, 0, 1), (1, 0, 1.5), t_step=1.0)
    casc = rc.CourseCascade(hexa, step)
    tr = sim.simulate(hexa, hexa.hover_state((0, 0, 1)), T, 0.005, controller=casc,
                      progress=False)
    xs, ts = tr.x, tr.t
    e = np.linalg.norm(xs[:, :3] - [1, 0, 1.5], axis=1)
    overshoot = float(xs[:, 0].max() - 1.0)
    settle = next((float(ts[k]) for k in range(len(ts)) if np.all(e[k:] < 0.02)), math.nan)
    echo("")
    echo("Exercise-4 cascade (position P → body-velocity P k = (0.25, 0.25, 3) with gravity")
    echo("  feed-forward → attitude PD K_p = (42, 42, 4), K_d = (2, 2, 3.5) → A⁺, ω² ≥ 0),")
    echo("  step (0, 0, 1) → (1, 0, 1.5) m at t = 1 s, robodyn.sim.simulate (RK4, 5 ms):")
    echo(f"  x overshoot {overshoot * 100:.2f} %, within 2 cm from t = {settle:.2f} s, "
         f"final error {e[-1]:.2e} m; {tr.info['steps_per_second']:,.0f} steps/s")
    us = np.array([casc(t_, x_) for t_, x_ in zip(ts[:-1], xs[:-1])])
    f1 = _flight_plot(ctx, "rotorcraft_cascade_step.png", ts, xs, us,
                      "Exercise 4: cascade step response")
    html = animate(ctx, hexa, tr, "rotorcraft_cascade_step.html")
    if html:
        echo(f"  3D replay (opens offline): {html}")

    # 4. circle with the geometric controller (compiled rollout)
    Tc = 8.0 if ctx.quick else 12.0
    circ = rc.Circle(radius=1.0, period=4.0, center=(0, 0, 1), yaw=0.0)
    geo = rc.GeometricController(hexa, circ)
    res = rc.rollout(hexa, geo, hexa.hover_state((1, 0, 1)), Tc)
    refp = circ.sample(res.t)[:, :3]
    ce = np.linalg.norm(res.x[:, :3] - refp, axis=1)
    circ_err = float(ce[res.t >= 4.0].max())
    echo("")
    echo("Lee's geometric SE(3) controller, circle r = 1 m in 4 s (1.57 m/s), 100 Hz, RKMK4:")
    echo(f"  max position error {ce.max():.3f} m (start-up), after 4 s {circ_err * 1e3:.2f} mm")
    f2 = _track_plot(ctx, "rotorcraft_circle_3d.png", res.x, refp)
    f3 = _flight_plot(ctx, "rotorcraft_circle.png", res.t, res.x, res.u,
                      "Geometric controller on a circle", ref=refp)

    # 5. one failed rotor
    hf = hexa.with_failed_rotors(0)
    wf = hf.hover_rotor_speeds()
    x0 = hf.state(position=(0.3, -0.2, 1.2), attitude=rotvec_to_quat([0.15, -0.1, 0.3]),
                  velocity=(0.2, 0, 0))
    Tf = 8.0 if ctx.quick else 12.0
    rf = rc.rollout(hf, rc.CourseCascade(hf, rc.Hover((0, 0, 1))), x0, Tf)
    fe = np.linalg.norm(rf.x[:, :3] - [0, 0, 1], axis=1)
    echo("")
    echo("Rotor 1 failed: min-norm hover ω = " + _v(wf, 2) + " rad/s")
    echo("  (the opposite rotor 4 idles: with alternating spins, zero yaw torque and zero")
    echo("  roll/pitch moment force ω4 = 0, so there is no margin left below it)")
    echo(f"  cascade + A⁺ from a 0.36 m / 0.35 rad disturbance: max error {fe.max():.3f} m, "
         f"after {Tf:.0f} s {fe[-1]:.2e} m")
    f4 = _flight_plot(ctx, "rotorcraft_failure.png", rf.t, rf.x, rf.u,
                      "Hexacopter with rotor 1 failed")
    files = [f for f in (f1, f2, f3, f4) if f]
    if files:
        echo("")
        echo("plots: " + ", ".join(files))

    return [
        ("hexacopter hover ω [rad/s]", f"{w0[0]:.4f}"),
        ("√(mg/(6b)) [rad/s]", f"{w_formula:.4f}"),
        ("induced velocity v_h [m/s]", f"{mt.induced_velocity:.4f}"),
        ("allocation round-trip error", f"{alloc_err:.1e}"),
        ("cascade step overshoot [%]", f"{overshoot * 100:.3f}"),
        ("cascade step 2 cm settling [s]", f"{settle:.3f}"),
        ("cascade step final error [m]", f"{e[-1]:.2e}"),
        ("geometric circle error after 4 s [m]", f"{circ_err:.2e}"),
        ("failed-rotor hover final error [m]", f"{fe[-1]:.2e}"),
    ]
