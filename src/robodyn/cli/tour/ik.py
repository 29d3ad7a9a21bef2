"""Tour chapter: inverse kinematics and kinematic motion control of the IRB 120 (exercise 1c)."""

from __future__ import annotations

import numpy as np

# the exercise's numbers
IK_DAMPING, IK_STEP, IK_MAX_IT = 0.001, 0.5, 100
SPEED, KP, DAMPING, DT = 0.4, 5.0, 0.1, 0.05
Q_START = np.array([0.0, 0.5, 0.3, 0.0, 0.6, 0.0])
TARGET_POSE = ((0.45, 0.15, 0.40), np.pi / 2)  # r* [m], C* = C_y(π/2): tool pointing down
LINE_GOAL = np.array([0.30, 0.25, 0.45])
UNREACHABLE = np.array([1.0, 0.3, 0.5])


def _fmt(v) -> str:
    return np.array2string(np.asarray(v), precision=4, suppress_small=True, floatmode="fixed")


def run(ctx) -> list[tuple[str, str]]:
    import robodyn as rd

    model = rd.models.irb120()
    r_star, angle = TARGET_POSE
    T_star = rd.spatial.homogeneous(rd.spatial.roty(angle), r_star)

    ctx.echo("1c  inverse kinematics to r* = " + _fmt(r_star) + ", C* = C_y(π/2), from q = 0")
    ctx.echo("    (q = 0 is a wrist singularity: axes 4 and 6 are aligned)")
    course = rd.inverse_kinematics(model, "ee", T_star, np.zeros(6), method="pinv",
                                   damping=IK_DAMPING, step=IK_STEP, max_iterations=IK_MAX_IT)
    ctx.echo(f"    the summary's algorithm (damped J⁺, λ = {IK_DAMPING}, α = {IK_STEP}, "
             f"≤ {IK_MAX_IT} iterations): success {course.success}, "
             f"{course.iterations} iterations, |Δr| = {course.position_error:.2e} m, "
             f"|Δφ| = {course.rotation_error:.2e} rad")
    ctx.echo("    q = " + _fmt(course.q))
    lm = rd.inverse_kinematics(model, "ee", T_star, np.zeros(6))
    ctx.echo(f"    robodyn's default (LM, limits, restarts): success {lm.success}, "
             f"{lm.iterations} iterations, |Δr| = {lm.position_error:.2e} m, "
             f"|Δφ| = {lm.rotation_error:.2e} rad")
    check = rd.frame_pose(model, lm.q, "ee")
    fk_err = float(np.abs(check - T_star).max())
    ctx.echo(f"    forward kinematics of the solution: max |T(q) − T*| = {fk_err:.1e}")

    # straight line at 0.4 m/s with q̇ = J_P⁺(v* + K_p (r* − r))
    r0 = rd.frame_pose(model, Q_START, "ee")[:3, 3]
    line = rd.LineTrajectory(r0, LINE_GOAL, speed=SPEED)
    extra = 0.5 if ctx.quick else 1.5
    run_line = rd.track_trajectory(model, "ee", line, Q_START, dt=DT,
                                   duration=line.duration + extra, gain_position=KP,
                                   damping=DAMPING)
    moving = run_line.t <= line.duration
    ctx.echo(f"\n    straight line {_fmt(r0)} → {_fmt(LINE_GOAL)} at {SPEED} m/s "
             f"({line.duration:.3f} s), K_p = {KP}, λ = {DAMPING}, Euler dt = {DT} s")
    ctx.echo(f"    max tracking error while moving {run_line.position_error[moving].max():.2e} m, "
             f"final error {run_line.position_error[-1]:.2e} m")

    # unreachable target: damped least squares stretches the arm and stays bounded
    dur = 3.0 if ctx.quick else 6.0
    far = rd.track_trajectory(model, "ee", UNREACHABLE, Q_START, dt=DT, duration=dur,
                              gain_position=KP, damping=DAMPING)
    raw = rd.track_trajectory(model, "ee", UNREACHABLE, Q_START, dt=DT, duration=dur,
                              gain_position=KP, damping=0.0)
    closest = rd.inverse_kinematics(model, "ee", UNREACHABLE, mode="position")
    qd_d, qd_r = np.abs(far.qd).max(), np.abs(raw.qd).max()
    ctx.echo(f"\n    unreachable target {_fmt(UNREACHABLE)}: final error "
             f"{far.position_error[-1]:.4f} m (closest reachable: "
             f"{closest.position_error:.4f} m, IK success {closest.success})")
    ctx.echo(f"    max |q̇| with λ = {DAMPING}: {qd_d:.3g} rad/s; with the plain pseudo-inverse "
             f"(λ = 0): {qd_r:.3g} rad/s")

    plot = _plot(ctx, run_line, far, raw)
    if plot:
        ctx.echo(f"    tracking-error plot: {plot}")
    return [
        ("IK (course algorithm) iterations", str(course.iterations)),
        ("IK (course algorithm) position error [m]", f"{course.position_error:.2e}"),
        ("IK (course algorithm) rotation error [rad]", f"{course.rotation_error:.2e}"),
        ("IK (LM) iterations", str(lm.iterations)),
        ("IK (LM) position error [m]", f"{lm.position_error:.2e}"),
        ("line max tracking error [m]", f"{run_line.position_error[moving].max():.2e}"),
        ("line final error [m]", f"{run_line.position_error[-1]:.2e}"),
        ("unreachable final error [m]", f"{far.position_error[-1]:.4f}"),
        ("unreachable closest distance [m]", f"{closest.position_error:.4f}"),
        ("unreachable max |qd| damped [rad/s]", f"{qd_d:.3g}"),
        ("unreachable max |qd| undamped [rad/s]", f"{qd_r:.3g}"),
    ]


def _plot(ctx, line_run, far, raw) -> str | None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.6))
    ax[0].semilogy(line_run.t, np.maximum(line_run.position_error, 1e-12))
    ax[0].set(title="straight line at 0.4 m/s", xlabel="t [s]",
              ylabel="position error |r* − r| [m]")
    ax[1].plot(far.t, far.position_error, label="damped (λ = 0.1)")
    ax[1].plot(raw.t, raw.position_error, "--", label="pseudo-inverse (λ = 0)")
    ax[1].set(title="unreachable target", xlabel="t [s]", ylabel="position error |r* − r| [m]")
    ax[1].legend()
    fig.tight_layout()
    from robodyn.viz import plots

    path = plots.save(fig, ctx.out / "ik_tracking_error.png", dpi=110)
    plt.close(fig)
    return str(path)
