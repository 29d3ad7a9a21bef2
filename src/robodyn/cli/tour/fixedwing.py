"""Tour chapter: the Techpod of exercise 5 — trim, modes, phugoid, autopilot, TECS, L1 loiter."""

from __future__ import annotations

import math

import numpy as np

import robodyn.fixedwing as fw
from robodyn.cli.tour._animate import animate


def _plot(ctx, name, panels):
    """panels: list of (title, t, [(y, label)], "quantity [unit]") over a shared time axis;
    one PNG in ctx.out, or None."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from robodyn.viz import plots
    except ImportError:
        return None
    fig, axes = plt.subplots(len(panels), 1, figsize=(7, 2.6 * len(panels)), squeeze=False,
                             sharex=True)
    for ax, (title, x, ys, ylabel) in zip(axes[:, 0], panels):
        for y, label in ys:
            ax.plot(x, y, label=label)
        ax.set_title(title)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        if len(ys) > 1:
            ax.legend(fontsize=8)
    axes[-1, 0].set_xlabel("t [s]")
    fig.tight_layout()
    path = plots.save(fig, ctx.out / name, dpi=90)
    plt.close(fig)
    return path


def _period(t, y):
    z = np.nonzero(np.diff(np.sign(y)) != 0)[0]
    if len(z) < 3:
        return math.nan
    tz = t[z] - y[z] * (t[z + 1] - t[z]) / (y[z + 1] - y[z])
    return float(2 * np.mean(np.diff(tz)))


def run(ctx) -> list[tuple[str, str]]:
    echo = ctx.echo
    ac = fw.techpod()
    echo(f"{ac}: Ixx = {ac.Ixx:.4f}, Iyy = {ac.Iyy:.4f}, Izz = {ac.Izz:.4f} kg m², "
         f"thrust 14.721734 N × throttle, surfaces ±20°")

    # 1. trim at 13 m/s
    r = fw.trim(ac, 13.0)
    echo("\ntrim, level flight at V = 13 m/s:")
    echo(f"  α = {math.degrees(r.alpha):.4f}°, θ = {math.degrees(r.theta):.4f}°, "
         f"residual {r.residual:.1e}")
    echo("  inputs: " + ", ".join(f"{k} {v:+.5f}" for k, v in r.named_inputs.items()))
    rt = fw.trim(ac, 13.0, turn_radius=80.0)
    echo(f"  80 m turn: bank μ = {math.degrees(rt.bank_angle):.3f}° "
         f"(atan V²/gR = {math.degrees(math.atan(169 / (9.81 * 80))):.3f}°), "
         f"rudder {rt.rudder:+.4f}, throttle {rt.throttle:.4f}")

    # 2. linearization and the five modes
    lin = fw.linearize(ac, r)
    m = fw.modes(lin)
    echo("\nlinearization (central differences, h = 1e-6) and the five modes:")
    for line in m.table().splitlines():
        echo("  " + line)
    st = fw.static_stability(ac, r)
    echo(f"  static: C_Lα = {st.C_L_alpha:.3f}, C_mα = {st.C_m_alpha:.3f}, static margin "
         f"{100 * st.static_margin:.1f} % c, C_nβ = {st.C_n_beta:.4f}, C_lβ = {st.C_l_beta:.4f}")
    perf = fw.performance(ac)
    echo(f"  performance: V_stall {perf.stall_speed:.2f}, V_min-power {perf.min_power_speed:.2f},"
         f" V_min-drag {perf.min_drag_speed:.2f}, V_max {perf.max_level_speed:.2f} m/s, "
         f"(L/D)max {perf.best_glide_ratio:.2f}, max climb {perf.max_climb_rate:.2f} m/s")

    # 3. open-loop phugoid through robodyn.sim
    T = 30.0 if ctx.quick else 60.0
    x0 = r.state.copy()
    x0[11] = -100.0
    xp = x0.copy()
    xp[0] += 1.0
    tr = fw.simulate(ac, xp, T, 0.01, u=r.inputs)
    t, x = np.asarray(tr.t), np.asarray(tr.x)
    du = x[:, 0] - r.state[0]
    per = _period(t[t > 0.5], du[t > 0.5])
    echo(f"\nopen-loop phugoid (u + 1 m/s, {tr.info.get('engine')}, RK4 10 ms): period "
         f"{per:.2f} s vs linear {m.phugoid.period:.2f} s")
    _plot(ctx, "fixedwing_phugoid.png", [
        ("open-loop phugoid: airspeed", t, [(np.linalg.norm(x[:, 0:3], axis=1), "V")],
         "airspeed V [m/s]"),
        ("altitude", t, [(-x[:, 11], "h")], "altitude h [m]")])

    # 4. attitude step with rate dampers and turn coordination
    ap = fw.Autopilot(ac, r).hold_attitude(roll=math.radians(20), pitch=r.theta + 0.05)
    ta = fw.rollout(ac, x0, 12.0, dt=0.005, autopilot=ap)
    html = animate(ctx, ac, ta, "fixedwing_attitude.html")
    if html:
        echo(f"3D replay (opens offline): {html}")
    beta = np.array([fw.air_data(ac, xi)[2] for xi in ta.x[::10]])
    echo(f"\nattitude step φ 0 → 20°, θ + 2.9° (compiled loop, 200 Hz): after 12 s "
         f"φ = {math.degrees(ta.x[-1, 6]):.3f}°, θ = {math.degrees(ta.x[-1, 7]):.3f}°, "
         f"max overshoot {math.degrees(ta.x[:, 6].max()) - 20:.2f}°, "
         f"final |β| = {abs(math.degrees(beta[-1])):.3f}°")
    _plot(ctx, "fixedwing_attitude.png", [
        ("roll step 0 → 20°", ta.t, [(np.degrees(ta.x[:, 6]), "φ")], "roll φ [deg]"),
        ("pitch", ta.t, [(np.degrees(ta.x[:, 7]), "θ")], "pitch θ [deg]"),
        ("control surfaces", ta.t, [(ta.u[:, 1], "aileron"), (ta.u[:, 2], "elevator"),
                                    (ta.u[:, 3], "rudder")],
         "deflection, normalized [-]")])

    # 5. TECS: climb 20 m and accelerate to 15 m/s
    ap = fw.Autopilot(ac, r).hold_altitude_airspeed(altitude=120.0, airspeed=15.0)
    tt = fw.rollout(ac, x0, 40.0 if ctx.quick else 60.0, dt=0.01, autopilot=ap)
    h = -tt.x[:, 11]
    V = np.linalg.norm(tt.x[:, 0:3], axis=1)
    echo(f"\nTECS 100 → 120 m, 13 → 15 m/s: final h = {h[-1]:.3f} m, V = {V[-1]:.4f} m/s, "
         f"overshoot {h.max() - 120:.2f} m, throttle {tt.u[-1, 0]:.3f}")
    _plot(ctx, "fixedwing_tecs.png", [
        ("TECS: altitude 100 → 120 m", tt.t, [(h, "h")], "altitude h [m]"),
        ("airspeed 13 → 15 m/s", tt.t, [(V, "V")], "airspeed V [m/s]"),
        ("throttle", tt.t, [(tt.u[:, 0], "δt")], "throttle δt [-]")])

    # 6. 80 m loiter with L1 guidance
    ap = fw.Autopilot(ac, r).loiter((0.0, 150.0), 80.0, clockwise=True, altitude=100.0)
    Tl = 120.0 if ctx.quick else 240.0
    tl = fw.rollout(ac, x0, Tl, dt=0.01, autopilot=ap)
    d = np.hypot(tl.x[:, 9], tl.x[:, 10] - 150.0)
    err = float(np.abs(d[tl.t > Tl / 2] - 80.0).max())
    echo(f"\nL1 loiter, R = 80 m (period 20 s, ζ = 0.707): max |distance − 80 m| over the "
         f"second half {err:.3f} m, steady bank {math.degrees(tl.x[-1, 6]):.2f}° "
         f"(trim {math.degrees(rt.phi):.2f}°)")
    _plot(ctx, "fixedwing_loiter.png", [
        ("L1 loiter: distance to the centre (R = 80 m)", tl.t, [(d, "|r − c|")],
         "distance |r − c| [m]"),
        ("bank", tl.t, [(np.degrees(tl.x[:, 6]), "φ")], "bank φ [deg]")])
    try:
        import matplotlib.pyplot as plt

        from robodyn.viz import plots

        fig, ax = plt.subplots(figsize=(5, 5))
        ax.plot(tl.x[:, 10], tl.x[:, 9])
        ax.set_aspect("equal")
        ax.set(title="L1 loiter: ground track", xlabel="east [m]", ylabel="north [m]")
        fig.tight_layout()
        plots.save(fig, ctx.out / "fixedwing_loiter_track.png", dpi=90)  # tight: no clipping
        plt.close(fig)

        plots.save(plots.plot_performance(ac), ctx.out / "fixedwing_power.png")
        plots.save(plots.plot_poles(m), ctx.out / "fixedwing_poles.png")
    except ImportError:
        pass
    return [
        ("Techpod trim α at 13 m/s [deg]", f"{math.degrees(r.alpha):.4f}"),
        ("Techpod trim throttle", f"{r.throttle:.5f}"),
        ("Techpod trim elevator", f"{r.elevator:.5f}"),
        ("trim residual", f"{r.residual:.1e}"),
        ("short period ωn [rad/s]", f"{m.short_period.natural_frequency:.4f}"),
        ("short period ζ", f"{m.short_period.damping:.4f}"),
        ("phugoid ωn [rad/s]", f"{m.phugoid.natural_frequency:.4f}"),
        ("phugoid ζ", f"{m.phugoid.damping:.4f}"),
        ("phugoid period simulated [s]", f"{per:.3f}"),
        ("phugoid period linear [s]", f"{m.phugoid.period:.3f}"),
        ("roll subsidence λ [1/s]", f"{m.roll.eigenvalue.real:.4f}"),
        ("spiral λ [1/s]", f"{m.spiral.eigenvalue.real:.5f}"),
        ("Dutch roll ωn [rad/s]", f"{m.dutch_roll.natural_frequency:.4f}"),
        ("Dutch roll ζ", f"{m.dutch_roll.damping:.4f}"),
        ("stall speed [m/s]", f"{perf.stall_speed:.3f}"),
        ("roll after step [deg]", f"{math.degrees(ta.x[-1, 6]):.3f}"),
        ("TECS final altitude [m]", f"{h[-1]:.3f}"),
        ("TECS final airspeed [m/s]", f"{V[-1]:.4f}"),
        ("loiter radius error [m]", f"{err:.4f}"),
    ]
