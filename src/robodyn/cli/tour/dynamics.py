"""Tour chapter: multi-body dynamics of the IRB 120 (exercise 2a), by every route of the lecture."""

from __future__ import annotations

import time

import numpy as np

# the chapter's state (within the joint limits) and the simulation
Q_2A = np.array([0.3, -0.4, 0.5, 0.2, 0.6, -0.1])
DQ_2A = np.array([0.5, -0.3, 0.8, 1.0, -0.6, 0.4])
DT = 1e-3
DURATION, DURATION_QUICK = 2.0, 0.5


def _fmt(v, precision: int = 4) -> str:
    return np.array2string(np.asarray(v), precision=precision, suppress_small=True,
                           floatmode="fixed", max_line_width=120)


def _rk4(model, q, v, dt: float, steps: int):
    """Fixed-step RK4 of q̈ = ABA(q, q̇, τ = 0), frictionless (fixed base: q and q̇ add)."""
    import robodyn as rd

    zero = np.zeros(model.nv)

    def f(x):
        return np.concatenate([x[model.nq:], rd.aba(model, x[:model.nq], x[model.nq:], zero)])

    X = np.empty((steps + 1, model.nq + model.nv))
    X[0] = np.concatenate([q, v])
    for k in range(steps):
        x = X[k]
        k1 = f(x)
        k2 = f(x + dt / 2 * k1)
        k3 = f(x + dt / 2 * k2)
        k4 = f(x + dt * k3)
        X[k + 1] = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return X[:, :model.nq], X[:, model.nq:]


def run(ctx) -> list[tuple[str, str]]:
    import robodyn as rd

    model = rd.models.irb120()
    q, dq = Q_2A, DQ_2A
    ctx.echo("2a  M(q), b(q, q̇), g(q) of the IRB 120 (the course's parameters) at")
    ctx.echo("    q = " + _fmt(q) + " rad,  q̇ = " + _fmt(dq) + " rad/s")

    routes = {}
    t0 = time.perf_counter()
    routes["CRBA/RNEA"] = (rd.mass_matrix(model, q), rd.coriolis_centrifugal(model, q, dq),
                           rd.gravity_forces(model, q))
    routes["projected Newton-Euler"] = rd.projected_newton_euler(model, q, dq)
    routes["Lagrange II"] = rd.lagrange_dynamics(model, q, dq)
    symbolic_note = None
    try:
        from robodyn.dynamics.symbolic import symbolic_dynamics
    except ModuleNotFoundError:
        symbolic_dynamics = None
        symbolic_note = "sympy is not installed: pip install 'robodyn[symbolic]'"
    if symbolic_dynamics is not None and not ctx.quick:
        ts = time.perf_counter()
        f = symbolic_dynamics(model, simplify=False).lambdify()
        routes["symbolic (sympy)"] = (f.M(q), f.b(q, dq), f.g(q))
        symbolic_note = f"IRB 120 generated and lambdified in {time.perf_counter() - ts:.1f} s"
    M, b, g = routes["CRBA/RNEA"]
    ctx.echo("\n    M (CRBA) =")
    for row in _fmt(M).splitlines():
        ctx.echo("      " + row)
    ctx.echo("    b (RNEA) = " + _fmt(b))
    ctx.echo("    g (RNEA) = " + _fmt(g))
    ctx.echo(f"\n    the same from every route (max |difference| to CRBA/RNEA, "
             f"{time.perf_counter() - t0:.2f} s):")
    numbers = []
    worst = 0.0
    for name, (Mr, br, gr) in routes.items():
        if name == "CRBA/RNEA":
            continue
        dM, db, dg = (float(np.abs(Mr - M).max()), float(np.abs(br - b).max()),
                      float(np.abs(gr - g).max()))
        worst = max(worst, dM, db, dg)
        ctx.echo(f"      {name:<24} M {dM:.1e}   b {db:.1e}   g {dg:.1e}")
        numbers.append((f"max diff {name} [M, b, g]", f"{max(dM, db, dg):.1e}"))
    if symbolic_note:
        ctx.echo(f"      ({symbolic_note})")

    eig = np.linalg.eigvalsh(M)
    ctx.echo("\n    eigenvalues of M: " + _fmt(eig, 5) + "  (all > 0: positive definite)")
    E = rd.total_energy(model, q, dq)
    ctx.echo(f"    energy: T = {rd.kinetic_energy(model, q, dq):.5f} J, "
             f"U = {rd.potential_energy(model, q):.5f} J, E = T + U = {E:.5f} J")

    # the symbolic route on the 2R arm: closed form, simplified
    if symbolic_dynamics is not None:
        ts = time.perf_counter()
        sd2 = symbolic_dynamics(rd.models.planar_2r())
        ctx.echo(f"\n    symbolic 2R arm (rods, m = l = 1; {time.perf_counter() - ts:.1f} s): "
                 f"M = {sd2.M.tolist()}")
        ctx.echo(f"      b = {sd2.b.T.tolist()[0]},  g = {sd2.g.T.tolist()[0]}")

    # forward dynamics, τ = 0, no friction: the energy stays constant
    dur = DURATION_QUICK if ctx.quick else DURATION
    steps = round(dur / DT)
    ts = time.perf_counter()
    Q, V = _rk4(model, q, dq, DT, steps)
    T = rd.kinetic_energy(model, Q, V)
    U = rd.potential_energy(model, Q)
    Et = T + U
    drift = float(np.abs(Et - Et[0]).max() / np.abs(T).max())
    ctx.echo(f"\n    forward dynamics (RK4 of ABA, τ = 0, no friction, dt = {DT} s, {dur} s, "
             f"{time.perf_counter() - ts:.2f} s):")
    ctx.echo(f"    max |E(t) − E(0)| / max T = {drift:.2e};  T swings between {T.min():.3f} "
             f"and {T.max():.3f} J")
    plot = _plot(ctx, np.arange(steps + 1) * DT, T, U, Et)
    if plot:
        ctx.echo(f"    energy plot: {plot}")
    numbers += [
        ("min eigenvalue of M [kg m^2]", f"{eig.min():.4e}"),
        ("total energy E [J]", f"{E:.6f}"),
        ("relative energy drift (RK4)", f"{drift:.2e}"),
    ]
    return numbers


def _plot(ctx, t, T, U, E) -> str | None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.6))
    ax[0].plot(t, T, label="kinetic T")
    ax[0].plot(t, U - U[0], label="potential U − U(0)")
    ax[0].plot(t, E - E[0], "k", label="E − E(0)")
    ax[0].set(title="IRB 120 falling freely (τ = 0)", xlabel="t [s]", ylabel="energy [J]")
    ax[0].legend()
    ax[1].plot(t, (E - E[0]) / np.abs(T).max())
    ax[1].set(title="relative energy drift (RK4)", xlabel="t [s]",
              ylabel="(E − E(0)) / max T [-]")
    fig.tight_layout()
    from robodyn.viz import plots

    path = plots.save(fig, ctx.out / "dynamics_energy.png", dpi=110)
    plt.close(fig)
    return str(path)
