"""Benchmark robodyn's recursive dynamics against Pinocchio and MuJoCo, in the same run.

    python benchmarks/dynamics.py [--quick] [--markdown] [--docs]

``--docs`` also writes the "Dynamics" section of docs/benchmarks.md (the table, which
targets are met, and the notes in ``NOTES``).

RNEA, CRBA (dense M), ABA, g and b on the Panda (7 dof, fingers locked) and
ANYmal C (floating base, nv = 18). Single calls: median over timeit repeats
(µs per call). Batched: 10,000 states in one robodyn call against a Python loop
over Pinocchio. Ratios are peer time / robodyn time (> 1: robodyn is faster).
The peers get the same models: Pinocchio loads the same URDFs, MuJoCo gets an
exact rebuild of the robodyn model through MjSpec.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import timeit

import numpy as np

import robodyn as rd
from _report import write_section

try:
    import pinocchio as pin
except ImportError:  # pragma: no cover
    pin = None
try:
    import mujoco
except ImportError:  # pragma: no cover
    mujoco = None


def median_us(fn, number: int, repeat: int) -> float:
    fn()
    times = timeit.repeat(fn, number=number, repeat=repeat)
    return statistics.median(times) / number * 1e6


def interleaved_us(fns, number: int, repeat: int) -> list[float]:
    """Median µs per call of each function, their repeats interleaved (a shared machine's load
    then affects all of them alike). None entries give NaN."""
    live = [f for f in fns if f is not None]
    for f in live:
        f()
    times: dict[int, list[float]] = {id(f): [] for f in live}
    for _ in range(repeat):
        for f in live:
            times[id(f)].append(timeit.timeit(f, number=number) / number * 1e6)
    return [statistics.median(times[id(f)]) if f is not None else float("nan") for f in fns]


# -- peers ------------------------------------------------------------------------------------

def pin_model(name: str):
    from robodyn.model.robots import example_robot_data_dir

    robots = example_robot_data_dir() / "robots"
    if name == "panda":
        pm = pin.buildModelFromUrdf(str(robots / "panda_description/urdf/panda.urdf"))
        ids = [pm.getJointId(n) for n in ("panda_finger_joint1", "panda_finger_joint2")]
        return pin.buildReducedModel(pm, ids, pin.neutral(pm))
    return pin.buildModelFromUrdf(str(robots / "anymal_c_simple_description/urdf/anymal.urdf"),
                                  pin.JointModelFreeFlyer())


def _quat_wxyz(R):
    w = np.sqrt(max(0.0, 1 + R[0, 0] + R[1, 1] + R[2, 2])) / 2
    x = np.copysign(np.sqrt(max(0.0, 1 + R[0, 0] - R[1, 1] - R[2, 2])) / 2, R[2, 1] - R[1, 2])
    y = np.copysign(np.sqrt(max(0.0, 1 - R[0, 0] + R[1, 1] - R[2, 2])) / 2, R[0, 2] - R[2, 0])
    z = np.copysign(np.sqrt(max(0.0, 1 - R[0, 0] - R[1, 1] + R[2, 2])) / 2, R[1, 0] - R[0, 1])
    return np.array([w, x, y, z])


def mujoco_model(model):
    """An exact MjSpec rebuild of a robodyn model (same tree, joints, inertias)."""
    spec = mujoco.MjSpec()
    spec.option.gravity = list(model.gravity)
    made = []
    for b in model.bodies:
        parent = spec.worldbody if b.parent < 0 else made[b.parent]
        T = b.joint.placement
        body = parent.add_body(pos=T[:3, 3], quat=_quat_wxyz(T[:3, :3]))
        I = b.inertia.inertia
        body.mass = max(b.inertia.mass, 1e-9)
        body.ipos = b.inertia.com
        body.fullinertia = [I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]]
        body.explicitinertial = True
        if b.joint.type == rd.JointType.FREE:
            body.add_freejoint()
        elif b.joint.type != rd.JointType.FIXED:
            t = (mujoco.mjtJoint.mjJNT_HINGE if b.joint.type == rd.JointType.REVOLUTE
                 else mujoco.mjtJoint.mjJNT_SLIDE)
            body.add_joint(type=t, axis=b.joint.axis)
        made.append(body)
    spec.compiler.balanceinertia = True
    return spec.compile()


# -- the run -----------------------------------------------------------------------------------

def bench(name: str, model, number: int, repeat: int, nbatch: int):
    rng = np.random.default_rng(0)
    q = model.random_configuration(rng)
    v, a, tau = (rng.normal(size=model.nv) for _ in range(3))
    Q = model.random_configuration(rng, size=nbatch)
    V, A, TAU = (rng.normal(size=(nbatch, model.nv)) for _ in range(3))
    rows = []
    ours = {
        "RNEA": lambda: rd.rnea(model, q, v, a),
        "CRBA": lambda: rd.mass_matrix(model, q),
        "ABA": lambda: rd.aba(model, q, v, tau),
        "g": lambda: rd.gravity_forces(model, q),
        "b": lambda: rd.coriolis_centrifugal(model, q, v),
        "M⁻¹": lambda: rd.inverse_mass_matrix(model, q),
    }
    ours_batch = {
        "RNEA": lambda: rd.rnea(model, Q, V, A),
        "CRBA": lambda: rd.mass_matrix(model, Q),
        "ABA": lambda: rd.aba(model, Q, V, TAU),
        "g": lambda: rd.gravity_forces(model, Q),
        "b": lambda: rd.coriolis_centrifugal(model, Q, V),
        "M⁻¹": lambda: rd.inverse_mass_matrix(model, Q),
    }
    peer, peer_loop, mj = {}, {}, {}
    if pin is not None:
        pm = pin_model(name)
        pd = pm.createData()
        assert pm.nv == model.nv
        qp = pin.randomConfiguration(pm)
        qp[np.isnan(qp)] = 0.0
        QP = np.array([pin.randomConfiguration(pm) for _ in range(nbatch)])
        peer = {
            "RNEA": lambda: pin.rnea(pm, pd, qp, v, a),
            "CRBA": lambda: pin.crba(pm, pd, qp),
            "ABA": lambda: pin.aba(pm, pd, qp, v, tau),
            "g": lambda: pin.computeGeneralizedGravity(pm, pd, qp),
            "b": lambda: pin.nonLinearEffects(pm, pd, qp, v),  # b + g: the same one pass
            "M⁻¹": lambda: pin.computeMinverse(pm, pd, qp),  # upper triangle only
        }

        def loop(f):
            return lambda: [f(QP[k], V[k], A[k]) for k in range(nbatch)]

        peer_loop = {
            "RNEA": loop(lambda x, y, z: pin.rnea(pm, pd, x, y, z)),
            "CRBA": loop(lambda x, y, z: pin.crba(pm, pd, x)),
            "ABA": loop(lambda x, y, z: pin.aba(pm, pd, x, y, z)),
            "g": loop(lambda x, y, z: pin.computeGeneralizedGravity(pm, pd, x)),
            "b": loop(lambda x, y, z: pin.nonLinearEffects(pm, pd, x, y)),
            "M⁻¹": loop(lambda x, y, z: pin.computeMinverse(pm, pd, x)),
        }
    if mujoco is not None:
        m = mujoco_model(model)
        d = mujoco.MjData(m)
        d.qpos[:], d.qvel[:], d.qacc[:], d.qfrc_applied[:] = q, v, a, tau
        res = np.zeros(m.nv)
        Mfull = np.zeros((m.nv, m.nv))

        def mj_rnea():
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            mujoco.mj_comVel(m, d)
            mujoco.mj_rne(m, d, 1, res)

        def mj_crba():
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            mujoco.mj_crb(m, d)
            mujoco.mj_fullM(m, d, Mfull)

        mj = {"RNEA": mj_rnea, "CRBA": mj_crba, "ABA": lambda: mujoco.mj_forward(m, d)}
    for op in ours:
        t_ours, t_pin, t_mj = interleaved_us([ours[op], peer.get(op), mj.get(op)], number,
                                             repeat)
        tb_ours, tb_pin = (x / nbatch for x in interleaved_us(
            [ours_batch[op], peer_loop.get(op)], 1, max(3, repeat // 2)))
        rows.append((name, op, t_ours, t_pin, t_mj, tb_ours, tb_pin))
    return rows


NOTES = """\
**Batches.** Serial batches of RNEA, b, b + g, g, CRBA, ABA and M⁻¹ run in
structure-of-arrays block kernels (`robodyn/dynamics/_blocks.py`, `_crba_block.py`,
`_aba_block.py`): 64 states at a time, body after body, each step a loop over the block's
states with the joint kind fixed, so LLVM emits AVX2 code across states (every state of
one model takes the same branches). Joint sin/cos come from the kinematics' branch-free
`_sincos` in lanes (libm's past |q| = 1e5 and for NaN, as the single calls do), inputs are
tested in lanes and only a failing block is redone state by state. Each lane does the
single call's arithmetic (no fast-math, no FMA), so batch == loop bit for bit, M⁻¹
included. ABA keeps per body and lane C, p, v (then a), c, the articulated inertia (21
floats), p^A, U, D⁻¹ and u; the floating base's 6 × 6 U, D and Cholesky inverse have rows
of their own, and a block in which some D is not positive is redone by the per-state
kernel (which names the first failing state). M⁻¹ is the CRBA block followed by the
Lᵀ L factorization, L⁻¹ and L⁻¹ L⁻ᵀ in lanes, every loop walking ancestor chains (L and
L⁻¹ have entries only at (dof, ancestor)). The skipped terms are exact zeros, so this gives
the bits of the single call's dense loops (which stay: walking the chains made the single
call 25 % slower on ANYmal C, 4.2 against 3.3 µs).
Against the per-state kernels (the same process, busy machine): RNEA 3.1–3.3×, b 3.0–3.5×,
g 2.5×, CRBA 2.3× (Panda) and 1.6× (ANYmal C) when they were built; this round (serial
batches of 10,000, µs a state, measured an hour apart): ABA 1.02 → 0.32 (Panda) and
2.33 → 0.79 (ANYmal C), M⁻¹ 0.78 → 0.32 and 2.57 → 1.33, ANYmal C's CRBA block
1.11–1.24 → 0.81–0.89.
What it took: a step's lane loop must be small (one loop over a whole RNEA forward step
stayed scalar; split into X v, X a, joint terms and I a + v ×* I v it vectorizes), and
everything a loop reads from the model is hoisted into scalars first. A loop that writes
rows at a run-time distance from those it reads (a parent's rows, or a second scratch
array) stayed scalar: the composite-inertia update took 16 ns a body and state, 6 ns once
its increments go to spare rows of the body itself and are then added into the parent's
rows one row per loop; ABA does the same for I^A and p^A, and copies the parent's v and a
into scratch rows first (its pass 2 went from 0.30 to 0.10 µs a Panda state). The 324
rows of ANYmal C's M are padded to 65 lanes: 512 bytes apart, the transposed write aliased
with the column reads modulo 4 KiB (2.7× slower in isolation, ≈ 8 % in the kernel).
ANYmal C's CRBA: the block computes M in ≈ 0.44 µs a state; writing the 26 MB result out
of the lanes costs another ≈ 0.37 µs (a sequential write of the same bytes 0.10–0.13 µs;
tiled transposes and a staging buffer were not faster). Cold compile (CPU, one kernel at
a time): RNEA block ≈ 50 s, g ≈ 32 s, CRBA ≈ 45 s (was 25 s before this round's changes),
ABA ≈ 45 s, M⁻¹ ≈ 47 s. Measured trade-offs: ABA's floating-base columns as one loop over
rows that hold S instead of six inlined copies for constant columns, 51 → 45 s at the same
speed; the CRBA's floating-base 6 × 6 block as a numba-level call (shared by the CRBA and
M⁻¹ kernels) instead of inlined, 48 → 44.5 s, ANYmal C's CRBA batch within the noise
(0.81–0.85 µs); making the row-loop counts run-time values (no unrolling) saved nothing.
For RNEA and g, numba-level calls throughout compiled in 32 s and 6.5 s but ran 50 % and
17 % slower. Parallel batches (256+ states, only while the
1-minute load average leaves a core idle; `_entry.PARALLEL` forces either choice) still
use the per-state kernels, so where a block kernel exists (all but f_ext and joint
wrenches) `"auto"` goes parallel only with 4 or more threads (`_entry.BLOCK_THREADS`).
With other jobs on both cores every parallel region (numba's OpenMP layer, spinning wait
policy) took ≈ 16 ms whatever its size.

What made the single calls fast:

- **One packed model vector per model** (`_spatial.plan`). It holds the header,
  one record per body (joint kind with principal axes ±x/±y/±z told apart,
  placement, axis, m, h = m c, Θ about the body origin, armature, damping) and a
  scratch tail that single calls use as their workspace. It is cached on the
  Model. A single call passes P, q, v, a, the output and a mode int: 6 arguments
  instead of 10, and nothing is allocated inside the kernel. Each array argument
  costs ≈ 40 ns at the entry point.
- **Scalar spatial algebra** in body coordinates: C (3×3) and p instead of
  6×6 transforms, and cross products and inertia products written out. An
  axis-aligned revolute joint mixes two columns of its placement rotation.
  Articulated inertias are three 3×3 blocks; they are rotated and then shifted
  (A22' = A22 + P A12 + (P A12)ᵀ − P A11 P) instead of going through a 6×6
  congruence. A 1-dof joint's D⁻¹ is a scalar.
- **Flat offset indexing, no views.** Helpers that index arrays are inlined at
  numba's IR level (no reference counting); helpers on scalars only are plain
  njit functions that LLVM inlines. The per-state functions are *not*
  IR-inlined. Each is compiled once and shared by the single-call, serial and
  parallel kernels (inputs of any layout). This cut the cold compile from ≈ 5 min
  to ≈ 1 min CPU and costs ≈ 5 % of run time.
- **g has its own kernel** (linear accelerations only, no velocity terms). b and
  nonlinear effects use the RNEA kernel with mode bits.
- **Wrappers**: the per-model cache is read straight from `model.__dict__`. Type
  checks are chained (`type(q) is ND is type(v)`, `q.dtype is F8 is v.dtype`). The
  kernel's entry point replaces the module global on the first call. The kernel
  returns a status code for non-finite input or a zero quaternion.
- **No fast-math.** With FMA contraction the same state function inlined into
  different kernels gave different last bits, and the tests require batched ==
  looped and parallel == serial exactly."""


def _targets(rows) -> str:
    single = [(f"{n} {op}", t / tp) for n, op, t, tp, *_ in rows if not np.isnan(tp)]
    batch = [(f"{n} {op}", tbp / tb) for n, op, *_, tb, tbp in rows if not np.isnan(tbp)]
    worst_s = max(single, key=lambda x: x[1])
    worst_b = min(batch, key=lambda x: x[1])
    met_s = sum(r <= 1.5 for _, r in single)
    met_b = sum(r >= 5 for _, r in batch)
    return (f"**Targets** (this run). Single call within 1.5× of Pinocchio: {met_s} of "
            f"{len(single)} met (slowest: {worst_s[0]}, {worst_s[1]:.2f}× Pinocchio's time). "
            f"Batch ≥ 5× the Pinocchio loop: {met_b} of {len(batch)} met (range "
            f"{min(r for _, r in batch):.2f}–{max(r for _, r in batch):.2f}×; lowest: "
            f"{worst_b[0]}).")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats")
    ap.add_argument("--markdown", action="store_true", help="print only the markdown table")
    ap.add_argument("--docs", action="store_true",
                    help="also write the Dynamics section of docs/benchmarks.md")
    args = ap.parse_args(argv)
    number, repeat, nbatch = (2000, 5, 2000) if args.quick else (20000, 9, 10000)
    import numba

    rows = []
    load0 = os.getloadavg()
    for name, make in (("Panda (7)", rd.models.panda), ("ANYmal C (18)", rd.models.anymal_c)):
        model = make()
        rows += bench("panda" if "Panda" in name else "anymal", model, number, repeat, nbatch)
        for k in range(len(rows) - 6, len(rows)):
            rows[k] = (name, *rows[k][1:])
    head = ("| robot | op | robodyn µs | Pinocchio µs | pin/robodyn | MuJoCo µs | mj/robodyn "
            f"| robodyn batched µs/state ({nbatch:,}) | pin loop µs/state | loop/batched |")
    lines = [head, "|" + " --- |" * 10]
    for name, op, t, tp, tm, tb, tbp in rows:
        def f(x):
            return "–" if np.isnan(x) else f"{x:.2f}"

        def r(x, y):
            return "–" if np.isnan(x) else f"{x / y:.2f}×"

        lines.append(f"| {name} | {op} | {t:.2f} | {f(tp)} | {r(tp, t)} | {f(tm)} | {r(tm, t)} "
                     f"| {tb:.3f} | {f(tbp)} | {r(tbp, tb)} |")
    env = (f"Python {platform.python_version()}, numpy {np.__version__}, numba "
           f"{numba.__version__}, threads {numba.get_num_threads()}, "
           f"pin {getattr(pin, '__version__', '–')}, "
           f"mujoco {getattr(mujoco, '__version__', '–')}, load average "
           f"{load0[0]:.2f} → {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    what = ("b: Pinocchio's nonLinearEffects (b + g, the same single pass); M⁻¹: "
            "computeMinverse (fills the upper triangle); MuJoCo RNEA = mj_kinematics + "
            "mj_comPos + mj_comVel + mj_rne, CRBA = … + mj_crb + mj_fullM, ABA = mj_forward")
    if not args.markdown:
        print(env)
        print(what)
    print("\n".join(lines))
    if args.docs:
        write_section("## Dynamics", "\n\n".join([
            "## Dynamics",
            f"`python benchmarks/dynamics.py --docs` ({env}). Single calls: µs per call, "
            f"median of {repeat} timeit repeats of {number:,} calls, robodyn's, Pinocchio's "
            "and MuJoCo's repeats interleaved. Batched: µs per state over "
            f"{nbatch:,} random states in one robodyn call, against a Python loop over "
            "Pinocchio (interleaved too). Ratios are peer / robodyn, so above 1 means "
            "robodyn is faster. Panda: 7 dof, fingers locked; ANYmal C: floating base, "
            "nv = 18. Pinocchio loads the same URDFs; MuJoCo gets the same model rebuilt "
            "exactly through `MjSpec`. " + what + ".",
            "\n".join(lines), _targets(rows), NOTES]) + "\n")


if __name__ == "__main__":
    main()
