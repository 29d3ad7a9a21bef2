"""Benchmark robodyn.rotorcraft against RotorPy, in the same run.

Run ``python benchmarks/rotorcraft.py`` (``--quick`` for shorter runs, ``--no-write`` to
leave docs/benchmarks.md alone). The workload is RotorPy's own: its Crazyflie parameters
(aerodynamic effects off, first-order motors τ = 0.072 s), a 1 m circle at 0.2 Hz, an SE(3)
geometric controller at 100 Hz with RotorPy's SE3Control gains, a simulated step = one
10 ms control period. Figures are medians over repeats, in simulated steps per second:

- RotorPy single: ``Environment.run`` (its simulate loop: scipy ``solve_ivp`` RK45 per
  step, plus its IMU/mocap/estimator bookkeeping);
- robodyn single: ``rd.rotorcraft.rollout`` (one compiled loop: Lee controller, allocation,
  RKMK4 on SO(3) with 2 sub-steps of 5 ms; also with 10 sub-steps of 1 ms);
- robodyn through ``robodyn.sim.simulate`` (Python-level vehicle and controller objects,
  RK4 at 5 ms), for reference;
- batched: 1,000 vehicles from starts scattered by 5 cm, ``rollout`` on its lane kernel
  (numba ``prange`` over blocks of vehicles, and on one thread) and on its row kernel;
  RotorPy's batched torch ``simulate_batch`` on the same starts, with its default adaptive
  ``dopri5`` and its fixed-step ``rk4`` (skipped, with a note, when torch, torchdiffeq or
  roma is missing: ``pip install robodyn[bench]``).

A ratio above 1 means robodyn is faster.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np

import robodyn
import robodyn.rotorcraft as rc
from _report import write_section
from robodyn.rotorcraft._lanes import L as LANES

DOCS = Path(__file__).resolve().parents[1] / "docs" / "benchmarks.md"
SECTION = "## Rotorcraft"
RATE = 100.0
BATCH = 1000


def crazyflie():
    from rotorpy.vehicles.crazyflie_params import quad_params as p

    pos = np.array([p["rotor_pos"][k] for k in ("r1", "r2", "r3", "r4")])
    J = np.array([[p["Ixx"], p["Ixy"], p["Ixz"]], [p["Ixy"], p["Iyy"], p["Iyz"]],
                  [p["Ixz"], p["Iyz"], p["Izz"]]])
    v = rc.quadrotor(mass=p["mass"], inertia=J, rotor_positions=pos,
                     spins=-np.asarray(p["rotor_directions"], float), thrust_constant=p["k_eta"],
                     drag_constant=p["k_m"], motor_time_constant=p["tau_m"],
                     omega_max=p["rotor_speed_max"], gravity=9.81)
    m, Jd = p["mass"], np.diag(J)
    # RotorPy's SE3Control gains (kp_pos, kd_pos scaled by m; kp_att, kd_att by the inertia)
    gains = dict(kx=m * np.array([6.5, 6.5, 15.0]), kv=m * np.array([4.0, 4.0, 9.0]),
                 kR=310.0 * Jd, kOmega=57.0 * Jd)
    return v, gains


def best_of(fn, repeat: int) -> float:
    """Median wall time of ``fn()`` over ``repeat`` runs."""
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def rotorpy_numbers(quick: bool) -> dict:
    import rotorpy
    from rotorpy.controllers.quadrotor_control import SE3Control
    from rotorpy.environments import Environment
    from rotorpy.trajectories.circular_traj import ThreeDCircularTraj
    from rotorpy.vehicles.crazyflie_params import quad_params
    from rotorpy.vehicles.multirotor import Multirotor
    from rotorpy.wind.default_winds import NoWind

    T = 2.0 if quick else 5.0
    out: dict = {"version": getattr(rotorpy, "__version__", "3.0")}

    def run():
        traj = ThreeDCircularTraj(center=np.zeros(3), radius=np.array([1.0, 1.0, 0.0]),
                                  freq=np.array([0.2, 0.2, 0.0]))
        x0 = {"x": np.array([1.0, 0, 0]), "v": np.zeros(3), "q": np.array([0, 0, 0, 1.0]),
              "w": np.zeros(3), "wind": np.zeros(3), "rotor_speeds": np.full(4, 1788.53)}
        veh = Multirotor(quad_params, initial_state=x0, aero=False)
        env = Environment(vehicle=veh, controller=SE3Control(quad_params), trajectory=traj,
                          wind_profile=NoWind(), sim_rate=int(RATE))
        res = env.run(t_final=T, terminate=False, plot=False)
        out["err"] = float(np.linalg.norm(res["state"]["x"] - res["flat"]["x"], axis=1)[
            len(res["time"]) // 2 :].max())
        return len(res["time"]) - 1

    steps = run()
    wall = best_of(run, 2 if quick else 3)
    out["single"] = steps / wall
    out["batch"] = rotorpy_batched(quick)
    return out


def rotorpy_batched(quick: bool) -> dict:
    """RotorPy's batched torch simulation (``simulate_batch``) of the same scenario, 1,000 drones.

    Its ``BatchedMultirotor`` with the Crazyflie parameters (aero off), ``BatchedSE3Control``
    (its default gains, the same as SE3Control's), ``BatchedThreeDCircularTraj``, no wind, its
    batched IMU, collision checks off; both of its integrators: ``dopri5`` (the default,
    adaptive) and ``rk4`` (one fixed 10 ms step per control period). Returns drone-steps/s per
    integrator, or a note when torch, torchdiffeq or roma is missing.
    """
    import importlib.util

    missing = [m for m in ("torch", "torchdiffeq", "roma") if importlib.util.find_spec(m) is None]
    if missing:
        return {"note": f"skipped: {', '.join(missing)} not installed (pip install "
                        "robodyn[bench])"}
    import torch
    from rotorpy.controllers.quadrotor_control import BatchedSE3Control
    from rotorpy.sensors.imu import BatchedImu
    from rotorpy.simulate import simulate_batch
    from rotorpy.trajectories.circular_traj import BatchedThreeDCircularTraj
    from rotorpy.vehicles.crazyflie_params import quad_params
    from rotorpy.vehicles.multirotor import BatchedMultirotor, BatchedMultirotorParams
    from rotorpy.wind.default_winds import BatchedNoWind
    from rotorpy.world import World

    N = BATCH
    dev = torch.device("cpu")
    X0 = np.array([1.0, 0, 0]) + 0.05 * np.random.default_rng(0).normal(size=(N, 3))

    def init():
        d = torch.double
        return {"x": torch.tensor(X0, dtype=d), "v": torch.zeros(N, 3, dtype=d),
                "q": torch.tensor([0, 0, 0, 1.0], dtype=d).repeat(N, 1),
                "w": torch.zeros(N, 3, dtype=d), "wind": torch.zeros(N, 3, dtype=d),
                "rotor_speeds": torch.full((N, 4), 1788.53, dtype=d)}

    params = BatchedMultirotorParams([quad_params] * N, N, dev)
    circle = BatchedThreeDCircularTraj([[0, 0, 0]] * N, [[1.0, 1.0, 0]] * N, [[0.2, 0.2, 0]] * N,
                                       [False] * N, dev)

    class SharedClock:  # simulate_batch passes per-drone times (all equal here); the circle
        def update(self, t):  # wants one scalar time
            return circle.update(float(np.asarray(t).ravel()[0]))

    import numba

    torch.set_num_threads(numba.config.NUMBA_NUM_THREADS)  # as many threads as robodyn's batch
    world = World.empty([-10, 10, -10, 10, -10, 10])
    out: dict = {"threads": torch.get_num_threads()}
    T = 1.0 if quick else 2.0  # dopri5 slows down in the start transient: not too short
    for integ in ("dopri5", "rk4"):
        def run(integ=integ):
            veh = BatchedMultirotor(params, N, init(), dev, aero=False, integrator=integ)
            res = simulate_batch(world, init(), veh, BatchedSE3Control(params, N, dev),
                                 SharedClock(), BatchedNoWind(N), BatchedImu(N), np.full(N, T),
                                 1.0 / RATE, 0.25, terminate=False, check_collisions=False)
            return res[0].shape[0] - 1
        steps = run()
        out[integ] = N * steps / best_of(run, 1 if quick else 2)
    return out


def robodyn_numbers(quick: bool) -> dict:
    import robodyn.sim as sim

    v, gains = crazyflie()
    ref = rc.Circle(radius=1.0, period=5.0, center=(0, 0, 0))
    ctrl = rc.GeometricController(v, ref, rate=RATE, **gains)
    x0 = v.hover_state((1.0, 0, 0))
    out: dict = {}
    T = 20.0 if quick else 100.0
    rep = 3 if quick else 7
    for sub in (2, 10):
        rc.rollout(v, ctrl, x0, 1.0, substeps=sub)  # compile / load the cache
        wall = best_of(lambda s=sub: rc.rollout(v, ctrl, x0, T, substeps=s), rep)
        out[f"single_{sub}"] = T * RATE / wall
    res = rc.rollout(v, ctrl, x0, 10.0, substeps=2)
    pos = ref.sample(res.t)[:, :3]
    out["err"] = float(np.linalg.norm(res.x[:, :3] - pos, axis=1)[len(res.t) // 2 :].max())
    Ts = 1.0 if quick else 3.0
    wall = best_of(lambda: sim.simulate(v, x0, Ts, 0.005, controller=ctrl, progress=False), 2)
    out["python"] = Ts * RATE / wall
    N = BATCH
    rng = np.random.default_rng(0)
    X0 = np.array([v.hover_state((1.0, 0, 0) + 0.05 * rng.normal(size=3)) for _ in range(N)])
    Tb = 2.0 if quick else 10.0
    for kern in ("lanes", "rows"):  # compile / load the caches
        rc.rollout(v, ctrl, X0[:40], 0.1, log_every=0, kernel=kern)
        rc.rollout(v, ctrl, X0[:40], 0.1, log_every=0, parallel=False, kernel=kern)
    wall = best_of(lambda: rc.rollout(v, ctrl, X0, Tb, log_every=0), 3)
    out["batch"] = N * Tb * RATE / wall
    wall = best_of(lambda: rc.rollout(v, ctrl, X0, Tb, log_every=0, parallel=False), 3)
    out["batch_serial"] = N * Tb * RATE / wall
    wall = best_of(lambda: rc.rollout(v, ctrl, X0, Tb, log_every=0, parallel=False,
                                      kernel="rows"), 2)
    out["batch_rows"] = N * Tb * RATE / wall
    out["N"] = N
    return out


def environment(rp_version: str) -> str:
    import numba

    return (f"{_dt.date.today().isoformat()}, Python {platform.python_version()}, numpy "
            f"{np.__version__}, numba {numba.__version__}, rotorpy {rp_version}, robodyn "
            f"{robodyn.__version__}; {platform.machine()}, {os.cpu_count()} CPUs")


def table(rd: dict, rp: dict) -> str:
    import numba

    s = rp["single"]
    b = rp["batch"]
    n = f"{rd['N']:,}"
    rows = [
        "| single vehicle (Crazyflie, circle, SE(3) control at 100 Hz) | steps/s | "
        "vs RotorPy single |",
        "| --- | ---: | ---: |",
        f"| RotorPy single (`Environment.run`, RK45 per step) | {s:,.0f} | 1.0× |",
        f"| robodyn single, compiled rollout, RKMK4 2 × 5 ms | {rd['single_2']:,.0f} | "
        f"**{rd['single_2'] / s:,.0f}×** |",
        f"| robodyn single, compiled rollout, RKMK4 10 × 1 ms | {rd['single_10']:,.0f} | "
        f"{rd['single_10'] / s:,.0f}× |",
        f"| robodyn single, `robodyn.sim.simulate` (Python objects, RK4 5 ms) | "
        f"{rd['python']:,.0f} | {rd['python'] / s:.1f}× |",
        "",
        f"| batch of {n} vehicles (same scenario) | drone-steps/s | vs RotorPy batched "
        "dopri5 | vs RotorPy batched rk4 |",
        "| --- | ---: | ---: | ---: |",
    ]
    if "note" in b:
        rows.append(f"| RotorPy batched (`simulate_batch`, torch) | – ({b['note']}) | – | – |")
        ref5 = ref4 = None
    else:
        ref5, ref4 = b["dopri5"], b["rk4"]
        th = f"{b['threads']} thread" + ("s" if b["threads"] > 1 else "")
        rows += [
            f"| RotorPy batched, `simulate_batch`, dopri5 (its default), torch CPU, "
            f"{th} | {ref5:,.0f} | 1.0× | {ref5 / ref4:.2f}× |",
            f"| RotorPy batched, `simulate_batch`, rk4 (one 10 ms step), torch CPU, "
            f"{th} | {ref4:,.0f} | {ref4 / ref5:.1f}× | 1.0× |",
        ]

    def ratios(v):
        if ref5 is None:
            return "– | –"
        return f"**{v / ref5:,.0f}×** | {v / ref4:,.0f}×"

    rows += [
        f"| robodyn batch, lane kernel (SIMD over vehicles), RKMK4 2 × 5 ms, parallel | "
        f"{rd['batch']:,.0f} | {ratios(rd['batch'])} |",
        f"| robodyn batch, lane kernel, RKMK4 2 × 5 ms, one thread | "
        f"{rd['batch_serial']:,.0f} | {ratios(rd['batch_serial'])} |",
        f"| robodyn batch, row kernel (one vehicle at a time), one thread | "
        f"{rd['batch_rows']:,.0f} | {ratios(rd['batch_rows'])} |",
        "",
        f"Tracking error in the second half of the run: robodyn {rd['err'] * 1e3:.2f} mm, "
        f"RotorPy {rp['err'] * 1e3:.2f} mm (single vehicle). numba threads: "
        f"{numba.config.NUMBA_NUM_THREADS} (torch uses as many; a busy shared machine makes the "
        "batch rows noisy).",
    ]
    return "\n".join(rows)


def write_docs(text: str, env: str) -> None:
    body = (
        f"{SECTION}\n\n"
        "Measured by `python benchmarks/rotorcraft.py` (medians of repeats, both simulators in "
        "the same run; above 1: robodyn is faster). The workload is RotorPy's Crazyflie "
        "(aerodynamics off, first-order motors) tracking a 1 m circle at 0.2 Hz under an "
        "SE(3) geometric controller at 100 Hz with RotorPy's gains; one step is one 10 ms "
        "control period. RotorPy integrates each step with scipy's adaptive RK45 inside its "
        "`Environment.run` loop; robodyn runs controller, allocation and RKMK4 integration "
        "on SO(3) in one compiled loop. The two models agree to 3e-10 on the same motor "
        "commands (`tests/rotorcraft/test_rc_rotorpy.py`). The batch rows run 1,000 "
        "vehicles from starts scattered by 5 cm: RotorPy's torch `simulate_batch` (its "
        "`BatchedMultirotor`, `BatchedSE3Control`, batched circle and IMU; collision checks "
        "off) against robodyn's `rollout`, which steps every vehicle through controller, "
        "allocation and integrator inside numba kernels: for quadrotors the lane kernel "
        f"(blocks of {LANES} vehicles as SIMD lanes, structure of arrays, `prange` over "
        "blocks), "
        "and the row kernel (one vehicle after another) it falls back to.\n\n"
        f"Environment: {env}.\n\n{text}\n"
    )
    write_section(SECTION, body, DOCS)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="shorter runs")
    ap.add_argument("--no-write", action="store_true", help="do not update docs/benchmarks.md")
    args = ap.parse_args(argv)
    rd = robodyn_numbers(args.quick)
    rp = rotorpy_numbers(args.quick)
    env = environment(rp["version"])
    text = table(rd, rp)
    print(f"robodyn.rotorcraft benchmark ({env})\n{text}")
    if not args.no_write:
        write_docs(text, env)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
