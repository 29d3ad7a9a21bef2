"""Tour chapter: model-based control of the IRB 120 (exercise 2b), simulated.

Joint PD with gravity compensation to a joint target, task-space inverse
dynamics to a pose (k_p = 10, k_d = 6), and the "window cleaning" hybrid
motion/force control against a spring-damper wall (180000 N/m, 2000 N s/m):
10 N normal force while drawing a circle in the wall's y–z plane.
"""

from __future__ import annotations

import time

import numpy as np

from robodyn.cli.tour._animate import animate

# exercise 2b
KP_PD = 10.0 * np.array([5000.0, 3000.0, 5.0, 1.0, 0.5, 0.01])
KD_PD = 2.0 * np.array([5000.0, 3000.0, 5.0, 1.0, 0.5, 0.01])
Q_START = np.array([0.0, 0.3, 0.2, 0.0, 0.5, 0.0])
Q_TARGET = Q_START + np.array([0.3, -0.15, 0.2, 0.4, -0.3, 0.5])
K_WALL, D_WALL, F_N = 180000.0, 2000.0, 10.0
S_M = np.diag([0.0, 1.0, 1.0, 1.0, 1.0, 1.0])
KP_H, KD_H = 50.0, 14.0
Q_WALL = np.array([0.0, 0.5, 0.2, 0.0, -0.7, 0.0])      # the tool along +x, at the wall
CIRCLE_RADIUS, CIRCLE_PERIOD = 0.03, 2.0


def _fmt(v, precision: int = 4) -> str:
    return np.array2string(np.asarray(v), precision=precision, suppress_small=True,
                           floatmode="fixed", max_line_width=120)


def _circle(T0, radius=CIRCLE_RADIUS, period=CIRCLE_PERIOD):
    """A circle in the y–z plane through the start pose (w_ref, ẇ_ref as feedforward)."""
    om = 2 * np.pi / period

    def ref(t):
        c, s = np.cos(om * t), np.sin(om * t)
        T = T0.copy()
        T[1, 3] += radius * s
        T[2, 3] += radius * (1.0 - c)
        w = np.r_[0.0, radius * om * c, radius * om * s, np.zeros(3)]
        a = np.r_[0.0, -radius * om**2 * s, radius * om**2 * c, np.zeros(3)]
        return T, w, a
    return ref


def run(ctx) -> list[tuple[str, str]]:
    import robodyn as rd
    from robodyn.control.dynamic import (
        HybridForceMotionControl,
        JointImpedance,
        TaskSpaceInverseDynamics,
    )
    from robodyn.sim.contacts import Plane, SoftContact

    model = rd.models.irb120()
    numbers = []

    # -- 1. joint PD with gravity compensation ----------------------------------------
    dt_pd, dur_pd = 1e-4, (1.0 if ctx.quick else 2.0)
    kp, kd = KP_PD, KD_PD
    ctx.echo("2b  joint PD with gravity compensation, τ = K_p (q* − q) − K_d q̇ + g(q)")
    ctx.echo("    K_p = 10·diag(5000, 3000, 5, 1, 0.5, 0.01), K_d = 2·diag(same) (the course's)")
    ctx.echo(f"    stiff: the shoulder pole K_d/M_11 ~ 1e4 1/s needs dt ≤ 0.1 ms; "
             f"dt = {dt_pd * 1e3:.1f} ms, {dur_pd} s" + (" (quick: shorter than the full 2 s)"
                                                          if ctx.quick else ""))
    ctrl = JointImpedance(model, kp, kd, Q_TARGET)
    ts = time.perf_counter()
    tr = rd.sim.simulate(rd.sim.RobotSystem(model), np.r_[Q_START, np.zeros(6)], dur_pd, dt_pd,
                         controller=ctrl, progress=False, log_every=50)
    e_pd = Q_TARGET - tr.x[:, :6]
    ctx.echo(f"    q* − q(0)   = {_fmt(e_pd[0])} rad")
    ctx.echo(f"    q* − q(end) = {_fmt(e_pd[-1])} rad  ({time.perf_counter() - ts:.2f} s)")
    # overdamped: K_p/K_d = 5 1/s on every joint, the slow pole s ≈ −K_p/K_d (1 + M K_p/K_d²)
    # (M K_p/K_d² ≪ 1 on the stiff joints 1-3; the soft wrist deviates from it)
    ratio = float((np.abs(e_pd[-1, :3]) / np.abs(e_pd[0, :3])).max())
    pred = float(np.exp(-5.0 * tr.t[-1]))
    ctx.echo(f"    heavily overdamped (K_p/K_d = 5 1/s on every joint): the error decays as "
             f"~e^(−5t) = {pred:.2e} after {tr.t[-1]:.1f} s; joints 1-3 measured {ratio:.2e}")
    numbers += [("PD+g final max joint error [rad]", f"{np.abs(e_pd[-1]).max():.2e}"),
                ("PD+g joints 1-3 error ratio e(T)/e(0)", f"{ratio:.3e}"),
                ("PD+g predicted e^(-5T)", f"{pred:.3e}")]

    # -- 2. task-space inverse dynamics ------------------------------------------------
    dt_id, dur_id = 1e-3, (1.0 if ctx.quick else 2.0)
    T_goal = rd.frame_pose(model, Q_TARGET, "ee")
    ctrl = TaskSpaceInverseDynamics(model, "ee", T_goal, kp=10.0, kd=6.0)
    ctx.echo("\n    task-space inverse dynamics to a pose: τ = M J⁺(ẇ* − J̇ q̇) + b + g, "
             "ẇ* = k_p e − k_d w, k_p = 10, k_d = 6")
    ts = time.perf_counter()
    tr = rd.sim.simulate(rd.sim.RobotSystem(model), np.r_[Q_START, np.zeros(6)], dur_id, dt_id,
                         controller=ctrl, progress=False, log_every=10)
    err = np.array([rd.control.dynamic.pose_error(T_goal, rd.frame_pose(model, x[:6], "ee"))
                    for x in tr.x])
    # ë + 6 ė + 10 e = 0 from rest: e(t)/e(0) = e^(−3t) (cos t + 3 sin t)
    tf = tr.t[-1]
    e_pred = float(np.exp(-3.0 * tf) * (np.cos(tf) + 3.0 * np.sin(tf)))
    ratio = float(np.linalg.norm(err[-1]) / np.linalg.norm(err[0]))
    ctx.echo(f"    |Δr| {np.linalg.norm(err[0, :3]) * 1e3:.1f} mm → "
             f"{np.linalg.norm(err[-1, :3]) * 1e3:.3f} mm, |Δφ| {np.linalg.norm(err[0, 3:]):.3f} "
             f"→ {np.linalg.norm(err[-1, 3:]):.4f} rad after {dur_id} s "
             f"(dt = {dt_id * 1e3:.0f} ms, {time.perf_counter() - ts:.2f} s)")
    ctx.echo(f"    error ratio {ratio:.4f}; the error dynamics ë + 6 ė + 10 e = 0 predict "
             f"e^(−3t)(cos t + 3 sin t) = {e_pred:.4f}")
    numbers += [("task ID final position error [mm]",
                 f"{np.linalg.norm(err[-1, :3]) * 1e3:.3f}"),
                ("task ID final rotation error [rad]", f"{np.linalg.norm(err[-1, 3:]):.4f}"),
                ("task ID error ratio e(T)/e(0)", f"{ratio:.4f}"),
                ("task ID predicted ratio", f"{e_pred:.4f}")]

    # -- 3. window cleaning: hybrid motion/force control -------------------------------
    dt_h, dur_h = 2e-4, (1.0 if ctx.quick else 2.0 * CIRCLE_PERIOD)
    T0 = rd.frame_pose(model, Q_WALL, "ee")
    x_wall = T0[0, 3] - F_N / K_WALL                       # start in static contact
    wall = SoftContact("ee", Plane.wall(x_wall), stiffness=K_WALL, damping=D_WALL)
    ref = _circle(T0)
    ctrl = HybridForceMotionControl(model, "ee", ref, np.r_[F_N, np.zeros(5)], S_M, KP_H, KD_H)
    ctx.echo("\n    window cleaning: τ = Jᵀ(Λ S_M ẇ* + S_F F* + μ + p), S_M = diag(0,1,1,1,1,1), "
             f"F* = {F_N:.0f} N along x, k_p = {KP_H:.0f}, k_d = {KD_H:.0f}")
    ctx.echo(f"    wall x = {x_wall:.5f} m (spring {K_WALL:.0f} N/m, damper {D_WALL:.0f} N s/m); "
             f"circle r = {CIRCLE_RADIUS * 100:.0f} cm, period {CIRCLE_PERIOD:.0f} s in y–z; "
             f"dt = {dt_h * 1e3:.1f} ms, {dur_h} s")
    ts = time.perf_counter()
    wall_system = rd.sim.RobotSystem(model, contacts=[wall])
    tr = rd.sim.simulate(wall_system, np.r_[Q_WALL, np.zeros(6)],
                         dur_h, dt_h, controller=ctrl, progress=False, log_every=10)
    Fn = np.array([-wall.forces(model, x[:6], x[6:])[0][0, 0] for x in tr.x])
    r = rd.frame_pose(model, tr.x[:, :6], "ee")[:, :3, 3]
    r_ref = np.array([ref(t)[0][:3, 3] for t in tr.t])
    e_plane = np.linalg.norm((r - r_ref)[:, 1:], axis=1)
    late = tr.t >= 0.5 * tr.t[-1]
    ctx.echo(f"    ({time.perf_counter() - ts:.2f} s) normal force at the end {Fn[-1]:.4f} N "
             f"(second half {Fn[late].min():.3f} … {Fn[late].max():.3f} N); "
             f"penetration {(r[-1, 0] - x_wall) * 1e6:.1f} µm")
    ctx.echo(f"    in-plane tracking error: end {e_plane[-1] * 1e3:.3f} mm, second half max "
             f"{e_plane[late].max() * 1e3:.3f} mm; travelled "
             f"{np.linalg.norm(np.diff(r[:, 1:], axis=0), axis=1).sum() * 100:.1f} cm in y–z")
    html = animate(ctx, wall_system, tr, "control_window_cleaning.html")
    if html:
        ctx.echo(f"    3D replay (opens offline): {html}")
    plot = _plot(ctx, tr.t, Fn, e_plane)
    if plot:
        ctx.echo(f"    contact force plot: {plot}")
    numbers += [("window cleaning final normal force [N]", f"{Fn[-1]:.4f}"),
                ("window cleaning max force error 2nd half [N]",
                 f"{np.abs(Fn[late] - F_N).max():.4f}"),
                ("window cleaning final in-plane error [mm]", f"{e_plane[-1] * 1e3:.4f}")]
    return numbers


def _plot(ctx, t, Fn, e_plane) -> str | None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.6))
    ax[0].plot(t, Fn, label="wall normal force")
    ax[0].axhline(F_N, color="k", ls="--", label="desired 10 N")
    ax[0].set(title="window cleaning: contact force", xlabel="t [s]",
              ylabel="normal force F_n [N]")
    ax[0].ticklabel_format(axis="y", useOffset=False)
    ax[0].legend()
    ax[1].semilogy(t, np.maximum(e_plane, 1e-9) * 1e3)
    ax[1].set(title="in-plane (y–z) tracking error", xlabel="t [s]",
              ylabel="tracking error ‖e_yz‖ [mm]")
    fig.tight_layout()
    from robodyn.viz import plots

    path = plots.save(fig, ctx.out / "control_contact_force.png", dpi=110)
    plt.close(fig)
    return str(path)
