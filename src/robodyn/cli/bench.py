"""``robodyn bench``: robodyn against whatever peers are installed, as time ratios.

The repository's ``benchmarks/`` scripts are the full, documented measurements (they
write docs/benchmarks.md) and are not in the wheel, so this is a small runner shipped
in the package: each case checks that robodyn and the peer agree on the result, then
times them interleaved (median of repeats, process CPU time) and prints
peer time / robodyn time (> 1: robodyn is faster). Peers that are not installed are
listed as skipped. When run from a source checkout it also names the full scripts.

>>> sorted(CASES)
['dynamics', 'kinematics', 'rotations']
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import statistics
import time
import timeit
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from robodyn.errors import InputError

__all__ = ["CASES", "Row", "add_parser", "find_benchmarks_dir", "run_bench"]


@dataclass
class Row:
    group: str
    name: str
    peer: str
    robodyn_us: float
    peer_us: float
    agree: bool

    @property
    def ratio(self) -> float:
        return self.peer_us / self.robodyn_us


def _interleaved_us(f_ours, f_peer, number: int, repeat: int) -> tuple[float, float]:
    a, b = [], []
    for _ in range(repeat):
        a.append(timeit.timeit(f_ours, number=number, timer=time.process_time))
        b.append(timeit.timeit(f_peer, number=number, timer=time.process_time))
    return (statistics.median(a) / number * 1e6, statistics.median(b) / number * 1e6)


def _have(mod: str) -> bool:
    return importlib.util.find_spec(mod) is not None


def _rotations(quick: bool) -> tuple[list, list[str]]:
    """Euler ZYX → rotation matrix and quaternion product (batch of 1000), vs SciPy
    (its time includes building the Rotation and reading the result out, as it is used)."""
    from scipy.spatial.transform import Rotation

    from robodyn import spatial as sp

    rng = np.random.default_rng(0)
    ang = rng.uniform(-1, 1, (1000, 3))
    cases = [("euler zyx → C, 1000", lambda: sp.euler_to_rotmat(ang, "zyx"),
              lambda: Rotation.from_euler("ZYX", ang).as_matrix(),
              lambda a, b: np.allclose(a, b, atol=1e-12))]
    q1 = sp.rotmat_to_quat(sp.euler_to_rotmat(ang, "zyx"))
    q2 = q1[::-1].copy()
    r1 = Rotation.from_quat(q1[:, [1, 2, 3, 0]])
    r2 = Rotation.from_quat(q2[:, [1, 2, 3, 0]])
    cases.append(("quaternion product, 1000", lambda: sp.quat_multiply(q1, q2),
                  lambda: (r1 * r2).as_quat(),
                  lambda a, b: np.allclose(np.abs(a), np.abs(np.asarray(b)[:, [3, 0, 1, 2]]),
                                           atol=1e-12)))
    return [("scipy", *c) for c in cases], []


def _panda_pin():
    import pinocchio as pin

    import robodyn as rd
    from robodyn.model.robots import example_robot_data_dir

    m = rd.models.panda()                     # the fingers locked at 0, as below
    path = example_robot_data_dir() / "robots/panda_description/urdf/panda.urdf"
    full = pin.buildModelFromUrdf(str(path))
    ids = [full.getJointId(n) for n in ("panda_finger_joint1", "panda_finger_joint2")]
    pm = pin.buildReducedModel(full, ids, pin.neutral(full))
    return m, pm, pm.createData()


def _kinematics(quick: bool) -> tuple[list, list[str]]:
    """Panda frame pose and frame Jacobian (world-aligned) vs Pinocchio."""
    if not (_have("pinocchio") and _erd()):
        return [], ["pinocchio (and example-robot-data)"]
    import pinocchio as pin

    import robodyn as rd

    m, pm, pd = _panda_pin()
    q = np.random.default_rng(1).uniform(-1, 1, m.nq)
    fid = pm.getFrameId("panda_hand_tcp")

    def pin_pose():
        pin.framesForwardKinematics(pm, pd, q)
        return pd.oMf[fid].homogeneous

    def pin_jac():
        return pin.computeFrameJacobian(pm, pd, q, fid, pin.LOCAL_WORLD_ALIGNED)

    close = lambda a, b: np.allclose(a, b, atol=1e-9)  # noqa: E731
    return [("pinocchio", "frame pose (Panda)", lambda: rd.frame_pose(m, q, "ee"), pin_pose,
             close),
            ("pinocchio", "frame Jacobian (Panda)", lambda: rd.frame_jacobian(m, q, "ee"),
             pin_jac, close)], []


def _erd() -> bool:
    try:
        from robodyn.model.robots import example_robot_data_dir
        example_robot_data_dir()
        return True
    except Exception:
        return False


def _dynamics(quick: bool) -> tuple[list, list[str]]:
    """Panda RNEA, CRBA and ABA vs Pinocchio."""
    if not (_have("pinocchio") and _erd()):
        return [], ["pinocchio (and example-robot-data)"]
    import pinocchio as pin

    import robodyn as rd

    m, pm, pd = _panda_pin()
    rng = np.random.default_rng(2)
    q, v, a = (rng.uniform(-1, 1, m.nq) for _ in range(3))
    tau = rd.rnea(m, q, v, a)   # the rigid-body dynamics, as Pinocchio's (no joint damping)
    close = lambda x, y: np.allclose(x, y, atol=1e-8)  # noqa: E731

    def same_M(ours, upper):  # Pinocchio's CRBA fills the upper triangle only
        return close(ours, np.triu(upper) + np.triu(upper, 1).T)

    return [("pinocchio", "RNEA (Panda)", lambda: rd.rnea(m, q, v, a),
             lambda: pin.rnea(pm, pd, q, v, a), close),
            ("pinocchio", "CRBA M(q) (Panda)", lambda: rd.mass_matrix(m, q),
             lambda: pin.crba(pm, pd, q), same_M),
            ("pinocchio", "ABA (Panda)", lambda: rd.aba(m, q, v, tau),
             lambda: pin.aba(pm, pd, q, v, tau), close)], []


CASES: dict[str, Callable[[bool], tuple[list, list[str]]]] = {
    "rotations": _rotations,
    "kinematics": _kinematics,
    "dynamics": _dynamics,
}


def find_benchmarks_dir(start: Path | None = None) -> Path | None:
    """The repository's ``benchmarks/`` folder above ``start`` (cwd) or the package, if any."""
    here = Path(__file__).resolve()
    for base in [Path(start or os.getcwd()).resolve(), *here.parents]:
        for d in [base, *base.parents]:
            cand = d / "benchmarks"
            if (cand / "_report.py").is_file() and (d / "pyproject.toml").is_file():
                return cand
    return None


def _check_groups(only: list[str] | None) -> list[str]:
    names = list(only) if only else list(CASES)
    for n in names:
        if n not in CASES:
            raise InputError(f"unknown benchmark {n!r}; choose one of: {', '.join(CASES)}")
    return names


def run_bench(only: list[str] | None = None, quick: bool = False,
              echo=print) -> tuple[list[Row], list[str]]:
    """Run the chosen groups (all by default); returns (rows, skipped peers)."""
    names = _check_groups(only)
    number, repeat = (20, 5) if quick else (200, 9)
    rows: list[Row] = []
    skipped: list[str] = []
    for n in names:
        cases, missing = CASES[n](quick)
        skipped += [f"{n}: {m} not installed" for m in missing]
        for peer, label, ours, theirs, agree in cases:
            ok = bool(agree(np.asarray(ours()), np.asarray(theirs())))
            ours(), theirs()  # warm (numba compiles on the first call)
            t_ours, t_peer = _interleaved_us(ours, theirs, number, repeat)
            rows.append(Row(n, label, peer, t_ours, t_peer, ok))
    return rows, skipped


def _cmd(args: argparse.Namespace) -> int:
    if args.list:
        for n, f in CASES.items():
            print(f"{n:<12} {(f.__doc__ or '').strip().splitlines()[0]}")
        return 0
    _check_groups(args.only)  # before the header: a typo gives only the error
    print(f"load average {os.getloadavg()[0]:.2f} (1 min); process CPU time, median of "
          f"{'5' if args.quick else '9'} interleaved repeats")
    rows, skipped = run_bench(args.only, args.quick)
    w = max([len(r.name) for r in rows] + [10])
    print(f"{'case':<{w}}  {'peer':<10} {'robodyn µs':>11} {'peer µs':>10} {'ratio':>7}  agree")
    for r in rows:
        print(f"{r.name:<{w}}  {r.peer:<10} {r.robodyn_us:>11.2f} {r.peer_us:>10.2f} "
              f"{r.ratio:>6.2f}×  {'yes' if r.agree else 'NO'}")
    print("ratio = peer time / robodyn time (> 1: robodyn is faster)")
    for s in skipped:
        print(f"skipped {s}")
    bdir = find_benchmarks_dir()
    if bdir is None:
        print("full benchmarks: not available (benchmarks/ is in the source repository, not "
              "in the installed package)")
    else:
        print(f"full benchmarks: python {bdir}/<name>.py --quick  (they update "
              "docs/benchmarks.md)")
    if any(not r.agree for r in rows):
        print("robodyn: error: a peer disagreed with robodyn on a result above")
        return 1
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser(
        "bench",
        help="time robodyn against the installed peers (Pinocchio, SciPy) and print ratios",
        description="Time robodyn against whatever peers are installed; print peer/robodyn "
                    "time ratios after checking both agree.",
    )
    p.add_argument("--quick", action="store_true", help="fewer repeats")
    p.add_argument("--only", action="append", metavar="NAME",
                   help=f"run only this group ({', '.join(CASES)}); repeatable")
    p.add_argument("--list", action="store_true", help="list the groups and exit")
    p.set_defaults(func=_cmd)
