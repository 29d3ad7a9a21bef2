"""The joint-agnostic kernels (robodyn.model.joints + kinematics/dynamics ``_kernels``) against
robodyn's current core and Pinocchio, in one run.

Single calls on Panda and ANYmal C (frame pose and world-aligned Jacobian of the end
effector / a foot, RNEA, CRBA, ABA), each timed three ways, interleaved round by round:

- ``new``: the new kernel's compiled entry point on preallocated outputs,
- ``cur``: the current kernel's entry point (what rd.* calls after its checks),
- ``pin``: Pinocchio's Python call (frame pose: forwardKinematics + updateFramePlacement;
  Jacobian: computeFrameJacobian LOCAL_WORLD_ALIGNED).

Then the cold-compile CPU seconds (``time.process_time`` in a subprocess with an empty
NUMBA_CACHE_DIR) of the five new single-state kernels and of the current ones that the five
public single calls use. ``--quick`` times fewer rounds.

    .venv/bin/python benchmarks/joint_core.py
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

FRAMES = {"panda": None, "anymal_c": None}


def _frame(m) -> str:
    for f in ("ee", "panda_hand", "LF_FOOT", "LH_FOOT"):
        if f in m.frame_names:
            return f
    return m.frame_names[-1]


def _best(f, n: int) -> float:
    t = time.perf_counter()
    for _ in range(n):
        f()
    return (time.perf_counter() - t) / n


def _pin(m):
    import pinocchio as pin

    sys.path.insert(0, str(ROOT / "tests" / "joints"))
    from _joint_trees import pin_model, to_pin

    from robodyn.model.joints import from_model

    tree = from_model(m)
    return pin, pin_model(tree), to_pin, tree


def single_calls(name: str, rounds: int, n: int) -> dict[str, dict[str, float]]:
    import robodyn as rd
    from robodyn.dynamics import articulated_body as AB
    from robodyn.dynamics import composite_rigid_body as CR
    from robodyn.dynamics import newton_euler as NE
    from robodyn.dynamics._entry import cache as dyn_cache
    from robodyn.dynamics._joint_core import JointCore
    from robodyn.kinematics import forward as FW
    from robodyn.kinematics import jacobians as JA
    from robodyn.kinematics._base import cache as kin_cache

    m = getattr(rd.models, name)()
    f = _frame(m)
    rng = np.random.default_rng(0)
    q = m.random_configuration(rng)
    v, a = rng.normal(size=m.nv), rng.normal(size=m.nv)
    # warm up every entry point (compile or load)
    rd.frame_pose(m, q, f), rd.frame_jacobian(m, q, f), rd.rnea(m, q, v, a, passive=True)
    rd.mass_matrix(m, q), rd.aba(m, q, v, a, passive=True)
    kc, dc = kin_cache(m), dyn_cache(m)
    plan = kc.plans[f] if f in kc.plans else kc.plan(f)
    T, J, tau, M, qdd = (np.empty((4, 4)), np.empty((6, m.nv)), np.empty(m.nv),
                         np.empty((m.nv, m.nv)), np.empty(m.nv))
    c = JointCore(m)
    fs = c.spec(f)
    d = c.d
    pin, pm, to_pin, tree = _pin(m)
    pd = pm.createData()
    qp, vp, ap, _ = to_pin(tree, q, v, a)
    fid = pm.getFrameId(f)
    LWA = pin.LOCAL_WORLD_ALIGNED

    def pin_pose():
        pin.forwardKinematics(pm, pd, qp)
        return pin.updateFramePlacement(pm, pd, fid)

    cases = {
        "frame pose": (lambda: c._pose(d, fs, q, T), lambda: FW._pose(plan, q, T),
                       pin_pose),
        "jacobian": (lambda: c._jac(d, fs, q, J), lambda: JA._jac(plan, q, 0, J),
                     lambda: pin.computeFrameJacobian(pm, pd, qp, fid, LWA)),
        "rnea": (lambda: c._rnea(d, q, v, a, tau),
                 lambda: NE._rnea1(dc.P, q, v, a, tau, NE._RNEA),
                 lambda: pin.rnea(pm, pd, qp, vp, ap)),
        "crba": (lambda: c._crba(d, q, M), lambda: CR._crba1(dc.P, q, M),
                 lambda: pin.crba(pm, pd, qp)),
        "aba": (lambda: c._aba(d, q, v, a, qdd),
                lambda: AB._aba1(dc.P, q, v, a, qdd, AB._DAMPED),
                lambda: pin.aba(pm, pd, qp, vp, ap)),
    }
    out = {}
    for case, fns in cases.items():
        best = [np.inf, np.inf, np.inf]
        for _ in range(rounds):  # interleaved: new, current, pinocchio, new, ...
            for k, fn in enumerate(fns):
                best[k] = min(best[k], _best(fn, n))
        out[case] = dict(zip(("new", "cur", "pin"), best, strict=True))
    return out


_COLD_NEW = """
import time, numpy as np, robodyn as rd
from robodyn.dynamics._joint_core import JointCore
m = rd.models.panda(); q = m.neutral(); v = np.zeros(m.nv)
t = time.process_time()
c = JointCore(m)
c.frame_pose(q, 'ee'); c.frame_jacobian(q, 'ee'); c.rnea(q, v, v); c.crba(q); c.aba(q, v, v)
print(time.process_time() - t)
"""
_COLD_CUR = """
import time, numpy as np, robodyn as rd
m = rd.models.panda(); q = m.neutral(); v = np.zeros(m.nv)
t = time.process_time()
rd.frame_pose(m, q, 'ee'); rd.frame_jacobian(m, q, 'ee'); rd.rnea(m, q, v, v, passive=True)
rd.mass_matrix(m, q); rd.aba(m, q, v, v, passive=True)
print(time.process_time() - t)
"""


def cold_compile(code: str) -> float:
    with tempfile.TemporaryDirectory() as d:
        env = {**os.environ, "NUMBA_CACHE_DIR": d, "PYTHONPATH": str(ROOT / "src")}
        r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                           text=True, check=True)
        return float(r.stdout.strip().splitlines()[-1])


def line_counts() -> dict[str, int]:
    src = ROOT / "src" / "robodyn"
    new = ["model/joints/_joint.py", "model/joints/layout.py", "kinematics/_kernels.py",
           "dynamics/_kernels.py"]
    cur = ["kinematics/_core.py", "dynamics/_rnea.py", "dynamics/_crba.py", "dynamics/_aba.py",
           "dynamics/_spatial.py"]
    count = lambda fs: sum(len((src / f).read_text().splitlines()) for f in fs)  # noqa: E731
    return {"new (joint interface + layout + FK/J + RNEA/CRBA/ABA)": count(new),
            "current single-state (kinematics/_core, dynamics/_rnea/_crba/_aba/_spatial)":
                count(cur)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--no-compile", action="store_true")
    args = ap.parse_args()
    rounds, n = (10, 500) if args.quick else (30, 1000)
    print(f"single calls, µs (best of {rounds} interleaved rounds of {n} calls)")
    print(f"{'robot':<9} {'call':<11} {'new':>7} {'current':>8} {'pinocchio':>10} "
          f"{'new/cur':>8} {'new/pin':>8}")
    for name in ("panda", "anymal_c"):
        res = single_calls(name, rounds, n)
        for case, t in res.items():
            print(f"{name:<9} {case:<11} {t['new'] * 1e6:7.3f} {t['cur'] * 1e6:8.3f} "
                  f"{t['pin'] * 1e6:10.3f} {t['new'] / t['cur']:8.2f} "
                  f"{t['new'] / t['pin']:8.2f}")
    if not args.no_compile:
        print("\ncold compile, CPU s (empty NUMBA_CACHE_DIR, time.process_time)")
        new, cur = cold_compile(_COLD_NEW), cold_compile(_COLD_CUR)
        print(f"  new kernels (5 single-state):      {new:6.1f}")
        print(f"  current kernels (the same 5 calls): {cur:6.1f}   new/cur {new / cur:.2f}")
    print("\nlines")
    for k, v in line_counts().items():
        print(f"  {k}: {v}")


if __name__ == "__main__":
    main()
