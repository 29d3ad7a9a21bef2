"""Kinematics benchmark: robodyn against Pinocchio, measured in the same run.

FK, frame pose and frame Jacobian (world-aligned, incl. FK) on the Panda
(7 dof, fingers locked) and ANYmal C (floating base, nv = 18): single-call
latency (median of repeated timeit runs) and batched throughput over 10,000
configurations (robodyn's batch call vs Pinocchio called in a Python loop).
Also ``import robodyn`` and the first kinematics call with a warm numba cache,
each in a fresh interpreter.

robodyn and Pinocchio are timed interleaved (one timeit run of each in turn, repeated),
so that a neighbour's load hits both alike; the table gives medians and the ratio of the
medians, and the ratio of the best runs in parentheses. Single calls and serial batches
are timed in process CPU time, the opt-in parallel batches in wall-clock time. The
machine's load average is printed before and after.

    python benchmarks/kinematics.py [--quick] [--docs]

``--docs`` also writes the "Kinematics" section of docs/benchmarks.md (the table, the
start-up times, which targets are met, and the notes in ``NOTES``).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
import timeit

import numpy as np
import pinocchio as pin

import robodyn as rd
from _report import write_section


def median_us(fn, number: int, repeat: int) -> float:
    return statistics.median(timeit.repeat(fn, number=number, repeat=repeat)) / number * 1e6


def interleaved_us(fns, number: int, repeat: int,
                   timer=time.perf_counter) -> list[tuple[float, float]]:
    """(median, min) µs per call of each of ``fns``, timed in turn ``repeat`` times."""
    timers = [timeit.Timer(f, timer=timer) for f in fns]
    runs = [[] for _ in fns]
    for _ in range(repeat):
        for k, t in enumerate(timers):
            runs[k].append(t.timeit(number=number) / number * 1e6)
    return [(statistics.median(r), min(r)) for r in runs]


SINGLE_TIMER = time.process_time
"""Single calls and serial batches are timed in this process's CPU time, which a busy
neighbour on the shared cores inflates far less than wall-clock time; the parallel batches
(and the Pinocchio loop they are compared with) in wall-clock time."""


def load() -> str:
    one, five, _ = os.getloadavg()
    return f"load average {one:.2f} (1 min), {five:.2f} (5 min) on {os.cpu_count()} cores"


def pin_robot(name: str):
    root = rd.models.example_robot_data_dir() / "robots"
    if name == "panda":
        pm = pin.buildModelFromUrdf(str(root / "panda_description/urdf/panda.urdf"))
        lock = [pm.getJointId("panda_finger_joint1"), pm.getJointId("panda_finger_joint2")]
        pm = pin.buildReducedModel(pm, lock, pin.neutral(pm))
        return pm, pm.getFrameId("panda_hand_tcp")
    pm = pin.buildModelFromUrdf(str(root / "anymal_c_simple_description/urdf/anymal.urdf"),
                                pin.JointModelFreeFlyer())
    return pm, pm.getFrameId("RH_FOOT", pin.FrameType.BODY)


def to_pin_q(model, pm, q):
    """Map robodyn q (r, w, x, y, z, joints) to Pinocchio's (r, x, y, z, w, joints by name)."""
    qp = np.zeros(pm.nq)
    for j in range(1, pm.njoints):
        jm = pm.joints[j]
        if jm.shortname() == "JointModelFreeFlyer":
            qp[:3], qp[3:6], qp[6] = q[:3], q[4:7], q[3]
        else:
            qp[jm.idx_q] = q[model.q_slice(pm.names[j])][0]
    return qp


def bench_robot(label, model, frame, pm, pfid, n_batch, number, repeat):
    rng = np.random.default_rng(0)
    pd = pm.createData()
    Q = model.random_configuration(rng, size=n_batch)
    q = Q[0].copy()
    qp = to_pin_q(model, pm, q)
    Qp = [to_pin_q(model, pm, x) for x in Q]
    # correctness check before timing
    pin.framesForwardKinematics(pm, pd, qp)
    assert np.allclose(rd.frame_pose(model, q, frame), pd.oMf[pfid].homogeneous, atol=1e-10)

    # warm up (compile or load from cache) every path
    rd.forward_kinematics(model, Q[:2]), rd.frame_pose(model, Q[:2], frame)
    rd.frame_jacobian(model, Q[:2], frame)
    T_out, P_out, J_out = np.empty((model.nbodies, 4, 4)), np.empty((4, 4)), np.empty((6, model.nv))
    LWA = pin.LOCAL_WORLD_ALIGNED

    def pin_pose():
        pin.forwardKinematics(pm, pd, qp)
        pin.updateFramePlacement(pm, pd, pfid)

    def pin_fk_array():  # the same output as ours: every body's pose, as one array
        pin.forwardKinematics(pm, pd, qp)
        return np.array([M.homogeneous for M in pd.oMi])

    rows = []
    single = [
        ("forward kinematics",
         lambda: rd.forward_kinematics(model, q), lambda: rd.forward_kinematics(model, q, T_out),
         lambda: pin.forwardKinematics(pm, pd, qp)),
        ("forward kinematics, poses read out as an array",
         lambda: rd.forward_kinematics(model, q), lambda: rd.forward_kinematics(model, q, T_out),
         pin_fk_array),
        ("frame pose",
         lambda: rd.frame_pose(model, q, frame), lambda: rd.frame_pose(model, q, frame, P_out),
         pin_pose),
        ("frame Jacobian (incl. FK)",
         lambda: rd.frame_jacobian(model, q, frame),
         lambda: rd.frame_jacobian(model, q, frame, out=J_out),
         lambda: pin.computeFrameJacobian(pm, pd, qp, pfid, LWA)),
    ]
    for name, ours, ours_out, theirs in single:
        for f in (ours, ours_out, theirs):
            f()
        (t_rd, m_rd), (t_out, m_out), (t_pin, m_pin) = interleaved_us(
            (ours, ours_out, theirs), number, repeat, SINGLE_TIMER)
        rows.append((label, f"{name}, single", t_rd, t_out, t_pin, min(m_rd, m_out) / m_pin))

    def loop(fn):
        def run():
            for x in Qp:
                fn(x)
        return run

    def pin_pose_b(x):
        pin.forwardKinematics(pm, pd, x)
        pin.updateFramePlacement(pm, pd, pfid)

    batched = [
        ("forward kinematics", lambda: rd.forward_kinematics(model, Q),
         loop(lambda x: pin.forwardKinematics(pm, pd, x))),
        ("frame pose", lambda: rd.frame_pose(model, Q, frame), loop(pin_pose_b)),
        ("frame Jacobian (incl. FK)", lambda: rd.frame_jacobian(model, Q, frame),
         loop(lambda x: pin.computeFrameJacobian(pm, pd, x, pfid, LWA))),
    ]
    base = _kin_base()
    has_par = base is not None and hasattr(base, "PAR_MIN")

    def parallel(fn):  # the opt-in parallel kernels
        def run():
            old = base.PAR_MIN
            base.PAR_MIN = 1
            try:
                fn()
            finally:
                base.PAR_MIN = old
        return run

    for name, ours, theirs in batched:
        ours(), theirs()
        r = max(3, repeat // 3)
        (t_rd, m_rd), (t_pin, m_pin) = interleaved_us((ours, theirs), 1, r, SINGLE_TIMER)
        rows.append((label, f"{name}, batch of {n_batch}", t_rd / n_batch, None,
                     t_pin / n_batch, m_rd / m_pin))
        if has_par:  # wall-clock time against the Pinocchio loop's wall-clock time
            par = parallel(ours)
            par()
            (t_par, m_par), (t_pw, m_pw) = interleaved_us((par, theirs), 1, r)
            rows.append((label, f"{name}, batch, parallel (opt-in; wall-clock)", t_par / n_batch,
                         None, t_pw / n_batch, m_par / m_pw))

    def pin_fk_arrays():  # the same output as ours: a (B, nb, 4, 4) array
        return np.array([(pin.forwardKinematics(pm, pd, x), [M.homogeneous for M in pd.oMi])[1]
                         for x in Qp])

    ours = batched[0][1]
    (t_rd, m_rd), (t_pin, m_pin) = interleaved_us((ours, pin_fk_arrays), 1, 3, SINGLE_TIMER)
    rows.append((label, f"forward kinematics, poses read out as an array, batch of {n_batch}",
                 t_rd / n_batch, None, t_pin / n_batch, m_rd / m_pin))
    return rows


def _kin_base():
    try:
        from robodyn.kinematics import _base
    except ImportError:  # pragma: no cover
        return None
    return _base


def fresh(code: str, **env: str) -> float:
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                         text=True, env={**os.environ, **env}).stdout
    return float(out.strip().splitlines()[-1])


IMPORT = "import time; t = time.perf_counter(); import robodyn; print(time.perf_counter() - t)"
FIRST = ("import numpy as np, robodyn as rd, time; m = rd.models.panda(); q = m.neutral(); "
         "t = time.perf_counter(); rd.frame_jacobian(m, q, 'ee'); "
         "print(time.perf_counter() - t)")
FIRST_NUMBA = ("import numba, numpy as np, robodyn as rd, time; m = rd.models.panda(); "
               "q = m.neutral(); t = time.perf_counter(); rd.frame_jacobian(m, q, 'ee'); "
               "print(time.perf_counter() - t)")
NUMBA = "import time; t = time.perf_counter(); import numba; print(time.perf_counter() - t)"
SCIPY = ("import numpy, time; t = time.perf_counter(); import scipy.linalg; "
         "print(time.perf_counter() - t)")
SECOND = ("import numpy as np, robodyn as rd, time; m = rd.models.panda(); q = m.neutral(); "
          "rd.frame_jacobian(m, q, 'ee'); t = time.perf_counter(); rd.frame_pose(m, q, 'ee'); "
          "print(time.perf_counter() - t)")


NOTES = """\
How the kernels work (see ``robodyn/kinematics/_core.py``): one packed plan vector per
model (forward kinematics) or per frame (the frame's chain, root first), cached on the
Model; single calls go straight to the compiled entry point after a type/shape/dtype
check, with no other numpy call. sin and cos of joint angles come from a branch-free
polynomial (FreeBSD msun's argument reduction and kernels; ≤ 1 ulp, libm beyond
|q| = 1e5), ≈ 2 ns a pair in SIMD lanes against ≈ 20 ns for libm's.

Batches (``robodyn/kinematics/_soa.py``): frame poses, frame Jacobians (every reference,
body points too) and forward kinematics run as a structure of arrays, 64 configurations
at a time, plan record after plan record, each record one loop over the configurations
that LLVM vectorizes (4 lanes of AVX2 here). The block's q is first copied into
(coordinate, lane) order, so that sin/cos run in the lanes too (the previous pose batch
read q with a stride and left them scalar). The workspaces are flat, indexed unsigned
(no negative-index wrap-around) with rows 64 apart: LLVM then needs one overlap check per
pair of arrays, where 2-D indices needed one per pair of rows and the loops of the free
joint and of the Jacobian columns stayed scalar. Jacobian columns are built in lanes (the
joint's world axis and origin as its record passes, the cross products n_k × (r_IE −
r_Ik) and the reference at the end) and written out per block through a map of row
offsets; forward kinematics keeps only the poses that a later, non-adjacent body hangs
from. Each lane does the single call's arithmetic in the same order (no fast-math, no FMA
contraction), so a batch equals the loop of single calls bit for bit, signs of zeros
included, with the same status codes (tests/kinematics/test_soa_batches.py). A step costs
≈ 4 ns a configuration (half of it sin/cos). What is left is mostly memory: a batched
Jacobian of ANYmal C writes 6 × 18 doubles per configuration (≈ 0.04 µs of its ≈ 0.1),
forward kinematics 16 nb doubles (Panda 0.9 kB, ANYmal C 1.7 kB per configuration:
allocating and filling such an array alone takes 0.03–0.06 / 0.06–0.13 µs per
configuration here, the more when the interleaved Pinocchio loop has just run), about
half its time, which keeps it under 5× the Pinocchio loop. Alone (no Pinocchio loop in
between) the batches are 10–30 % faster than in this table. Cold compile of the three
batch kernels: ≈ 25 s CPU. Batches are serial: on this shared 2-core machine the opt-in
parallel kernels (``ROBODYN_KINEMATICS_PARALLEL_MIN``, one configuration at a time)
paid only while the other core was idle.

Where the single-call time goes (Panda, CPU time): entering the compiled entry point
with three arrays ≈ 0.2 µs (numba wraps each array in a new MemInfo), the output
allocation ≈ 0.1 µs, and for ``forward_kinematics`` its ``Kinematics`` result ≈ 0.1 µs
and an (nb, 4, 4) array, where Pinocchio's ``forwardKinematics`` writes into its
``Data`` and returns nothing.

Start-up: numba's loader refreshes its typing and target contexts before it loads any
cached function (it imports and installs every lowering registry, and ``scipy.linalg``,
which ``numba.np.arraymath`` imports to detect BLAS): ≈ 0.3–0.45 s, though linking cached
object code needs none of it. ``robodyn._numba_start`` (installed by ``import robodyn``
without importing numba) makes a cache load of robodyn's own kernels initialize only
numba's runtime; a cache miss, or any other numba function, still compiles after the full
refresh (tests/base/test_numba_start.py checks both paths give identical results in fresh
interpreters). The target is judged on the first call with numba already imported;
importing numba itself (the line above) comes on top in a fresh interpreter."""


def _targets(rows, imp: float, first: float) -> str:
    single = [(op, lab, t / p) for lab, op, t, o, p, _ in rows
              if "single" in op for t in [t if o is None else min(t, o)]]
    batch = [(op, lab, p / t) for lab, op, t, _, p, _ in rows
             if "batch of" in op]
    ok_s = [f"{lab} {op.rsplit(',', 1)[0]} ({r:.2f}×)" for op, lab, r in single if r <= 1.5]
    no_s = [f"{lab} {op.rsplit(',', 1)[0]} ({r:.2f}×)" for op, lab, r in single if r > 1.5]
    ok_b = [f"{lab} {op.rsplit(',', 1)[0]} ({r:.1f}×)" for op, lab, r in batch if r >= 5]
    no_b = [f"{lab} {op.rsplit(',', 1)[0]} ({r:.1f}×)" for op, lab, r in batch if r < 5]
    def lst(x):
        return "; ".join(x) if x else "none"
    return (f"**Targets** (this run). Single call within 1.5× of Pinocchio — met: {lst(ok_s)}; "
            f"missed: {lst(no_s)}. Batch ≥ 5× the Pinocchio loop — met: {lst(ok_b)}; "
            f"missed: {lst(no_b)}. `import robodyn` < 0.5 s: "
            f"{'met' if imp < 0.5 else 'missed'} ({imp * 1e3:.0f} ms). First call with a warm "
            f"cache < 0.1 s: {'met' if first < 0.1 else 'missed'} ({first * 1e3:.0f} ms).")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats and a smaller batch")
    ap.add_argument("--docs", action="store_true",
                    help="also write the Kinematics section of docs/benchmarks.md")
    args = ap.parse_args(argv)
    n_batch, number, repeat = (1000, 2000, 5) if args.quick else (10_000, 20_000, 15)

    load0 = load()
    rows = []
    pm, fid = pin_robot("panda")
    rows += bench_robot("Panda (nv 7)", rd.models.panda(), "ee", pm, fid, n_batch, number,
                        repeat)
    pm, fid = pin_robot("anymal")
    rows += bench_robot("ANYmal C (nv 18)", rd.models.anymal_c(), "RH_FOOT", pm, fid, n_batch,
                        number, repeat)
    load1 = load()
    import numba

    head = (f"robodyn {rd.__version__}, Pinocchio {pin.__version__}, numpy {np.__version__}, "
            f"numba {numba.__version__}; µs per call (batch: µs per configuration), median of "
            "interleaved runs; CPU time of this process, parallel batches wall-clock time")
    lines = ["| robot | operation | robodyn | robodyn, out= | Pinocchio | robodyn / Pinocchio "
             "(best runs) | Pinocchio / robodyn |",
             "| --- | --- | ---: | ---: | ---: | ---: | ---: |"]
    for label, op, t_rd, t_out, t_pin, best in rows:
        out = "–" if t_out is None else f"{t_out:.2f}"
        ratio = f"{t_rd / t_pin:.2f}"
        if t_out is not None:
            ratio += f", {t_out / t_pin:.2f} with out="
        fastest = t_rd if t_out is None else min(t_rd, t_out)
        lines.append(f"| {label} | {op} | {t_rd:.2f} | {out} | {t_pin:.2f} | {ratio} "
                     f"({best:.2f}) | {t_pin / fastest:.1f}× |")
    print(head)
    print(f"machine before: {load0}; after: {load1}")
    print()
    print("\n".join(lines))
    print()
    fresh(FIRST)  # make sure the numba cache is warm
    imp = sorted(fresh(IMPORT) for _ in range(5))[2]
    numba_imp = sorted(fresh(NUMBA) for _ in range(5))[2]
    scipy_imp = sorted(fresh(SCIPY) for _ in range(5))[2]
    first = sorted(fresh(FIRST) for _ in range(5))[2]
    first_nb = sorted(fresh(FIRST_NUMBA) for _ in range(5))[2]
    first_full = sorted(fresh(FIRST_NUMBA, ROBODYN_NUMBA_FULL_INIT="1") for _ in range(5))[2]
    second = sorted(fresh(SECOND) for _ in range(5))[2]
    with tempfile.TemporaryDirectory() as empty:  # no cache at all: numba compiles the kernel
        cold = fresh(FIRST, NUMBA_CACHE_DIR=empty)
    start = [
        f"import robodyn (fresh interpreter, median of 5): {imp * 1e3:.0f} ms",
        f"import numba alone: {numba_imp * 1e3:.0f} ms; import scipy.linalg alone: "
        f"{scipy_imp * 1e3:.0f} ms",
        f"first frame_jacobian call, warm numba cache (includes importing numba): "
        f"{first * 1e3:.0f} ms",
        f"first frame_jacobian call, warm cache, numba already imported: "
        f"{first_nb * 1e3:.0f} ms",
        f"first frame_jacobian call, warm cache, numba already imported, numba's own cache "
        f"loading (ROBODYN_NUMBA_FULL_INIT=1, the registry refresh): {first_full * 1e3:.0f} ms",
        f"then the first frame_pose call (one more cached kernel): {second * 1e3:.1f} ms",
        f"first frame_jacobian call with an empty numba cache (cold JIT: compiles its kernel): "
        f"{cold:.1f} s",
    ]
    print("\n".join(start))
    if args.docs:
        body = "\n\n".join([
            "## Kinematics",
            f"`python benchmarks/kinematics.py --docs` ({head}; machine before: {load0}; "
            f"after: {load1}). Panda: 7 dof, fingers locked, frame `ee` (`panda_hand_tcp`); "
            "ANYmal C: floating base, nv = 18, frame `RH_FOOT`; Jacobians world-aligned. "
            "Batches: 10,000 random configurations in one robodyn call against Pinocchio "
            "called in a Python loop.",
            "\n".join(lines),
            "Start-up, fresh interpreters (medians of 5):\n\n"
            + "\n".join(f"- {x}" for x in start),
            _targets(rows, imp, first_nb),
            NOTES,
        ])
        write_section("## Kinematics", body + "\n")


if __name__ == "__main__":
    t0 = time.perf_counter()
    main()
    print(f"(benchmark took {time.perf_counter() - t0:.0f} s)")
