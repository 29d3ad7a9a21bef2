"""Simulated steps per second: robodyn.sim against MuJoCo stepping the same models.

    python benchmarks/simulation.py [--seconds 1.0] [--batch 32]

Cases (dt = 1 ms, both simulators in the same run, the same kinematic and
inertial data: the MuJoCo models are built through ``mujoco.MjSpec`` from the
robodyn models):

1. IRB 120 under joint PD (no gravity compensation), RK4:
   robodyn's Python loop, robodyn's compiled loop (``engine="compiled"``),
   MuJoCo with the PD computed in Python per step (``qfrc_applied``, then
   ``mj_step``) and MuJoCo with the PD as position actuators stepped natively
   (``mj_step(nstep=n)``); batched: robodyn's compiled rollouts (one per
   thread) against ``mujoco.rollout`` (its C thread pool).
2. ANYmal C dropped on the ground under joint PD: robodyn with hard contacts
   (KKT + impact map + release, RK4; the Python loop and the compiled loop,
   ``engine="compiled"``: KKT, impact map and release in numba) and with soft
   contacts (spring-damper + regularized Coulomb friction, RK4): the Python loop, the compiled loop
   (``engine="compiled"``: feet kinematics, contact law and ABA in numba), and
   batches (compiled rollouts, one per thread; the Python loop through the
   vectorized ABA); MuJoCo with sphere feet on a plane (its soft-constraint
   contacts, Euler, PD actuators; natively and through ``mujoco.rollout``).
   The contact physics differ; the figures compare the cost of a simulated step.

Ratios are robodyn steps/s divided by MuJoCo steps/s (> 1: robodyn faster).
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np

import robodyn as rd
from robodyn.sim import HardContacts, JointPD, RobotSystem, SoftContact, simulate

try:
    import mujoco
    from mujoco import rollout as mj_rollout
except ImportError:  # pragma: no cover
    mujoco = None

FEET = ["LF_FOOT", "LH_FOOT", "RF_FOOT", "RH_FOOT"]
FOOT_RADIUS = 0.02


# -- MuJoCo twins through MjSpec ----------------------------------------------------------

def _quat(R: np.ndarray) -> np.ndarray:
    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R).reshape(9))
    return q


def mjspec_from_model(model, kp=None, kd=None, feet=(), floor=False, integrator="RK4"):
    """A MuJoCo model with robodyn's bodies, joints, inertias (and PD position actuators)."""
    spec = mujoco.MjSpec()
    spec.option.timestep = 1e-3
    spec.option.gravity = model.gravity
    spec.option.integrator = getattr(mujoco.mjtIntegrator, f"mjINT_{integrator}")
    if floor:
        spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[10, 10, 0.1])
    bodies = []
    for b in model.bodies:
        parent = spec.worldbody if b.parent < 0 else bodies[b.parent]
        P = b.joint.placement
        body = parent.add_body(name=b.name, pos=P[:3, 3], quat=_quat(P[:3, :3]))
        I = b.inertia
        m = max(I.mass, 1e-9)
        Th = I.inertia
        body.mass = m
        body.ipos = I.com
        body.fullinertia = [max(Th[0, 0], 1e-12), max(Th[1, 1], 1e-12), max(Th[2, 2], 1e-12),
                            Th[0, 1], Th[0, 2], Th[1, 2]]
        jt = b.joint.type.name.lower()
        if jt == "free":
            body.add_freejoint()
        elif jt in ("revolute", "prismatic"):
            kind = mujoco.mjtJoint.mjJNT_HINGE if jt == "revolute" else mujoco.mjtJoint.mjJNT_SLIDE
            j = body.add_joint(name=b.joint.name, type=kind, axis=b.joint.axis)
            j.armature = float(b.joint.armature[0])
            j.damping = [float(b.joint.damping[0]), 0.0, 0.0]
        bodies.append(body)
    for f in feet:
        fr = model.frame(f)
        bodies[fr.body].add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[FOOT_RADIUS, 0, 0],
                                 pos=fr.placement[:3, 3], contype=1, conaffinity=1)
    if kp is not None:
        for k, name in enumerate(model.joint_names):
            a = spec.add_actuator(name=f"pd_{name}", target=name,
                                  trntype=mujoco.mjtTrn.mjTRN_JOINT)
            a.gaintype = mujoco.mjtGain.mjGAIN_FIXED
            a.biastype = mujoco.mjtBias.mjBIAS_AFFINE
            a.gainprm[0] = kp[k]
            a.biasprm[:3] = [0.0, -kp[k], -kd[k]]
    for g in spec.geoms:  # only the feet collide with the floor
        if g.type != mujoco.mjtGeom.mjGEOM_SPHERE and g.type != mujoco.mjtGeom.mjGEOM_PLANE:
            g.contype = g.conaffinity = 0
    return spec.compile()


# -- timing helpers ---------------------------------------------------------------------------

def _best(fn, repeat=3):
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def irb120_case(seconds: float, batch: int, rows: list):
    model = rd.models.irb120()
    sys = RobotSystem(model, torque_limit=False)
    kp = np.array([500, 300, 50, 10, 5, 0.1])
    kd = 0.2 * kp
    qd = np.full(6, 0.2)
    pd = JointPD(sys, kp=kp, kd=kd, q_des=qd)
    x0 = sys.state(np.array([0.3, 0.5, -0.4, 0.2, 0.6, 0.1]))
    n = round(seconds / 1e-3)
    simulate(sys, x0, 0.01, 1e-3, pd, progress=False)  # compile
    t_py = _best(lambda: simulate(sys, x0, seconds, 1e-3, pd, engine="python",
                                  progress=False), 1)
    t_cc = _best(lambda: simulate(sys, x0, seconds, 1e-3, pd, engine="compiled",
                                  progress=False))
    rng = np.random.default_rng(0)
    X0 = sys.state(0.5 * model.random_configuration(rng, size=batch))
    simulate(sys, X0[:2], 0.01, 1e-3, pd, progress=False)
    t_b = _best(lambda: simulate(sys, X0, seconds, 1e-3, pd, progress=False), 2)

    m = mjspec_from_model(model)
    d = mujoco.MjData(m)

    def mj_python():
        d.qpos[:], d.qvel[:] = x0[:6], 0.0
        for _ in range(n):
            d.qfrc_applied[:] = kp * (qd - d.qpos) - kd * d.qvel
            mujoco.mj_step(m, d)

    ma = mjspec_from_model(model, kp, kd)
    da = mujoco.MjData(ma)
    da.ctrl[:] = qd

    def mj_native():
        da.qpos[:], da.qvel[:] = x0[:6], 0.0
        mujoco.mj_step(ma, da, nstep=n)

    state0 = np.zeros((batch, mujoco.mj_stateSize(ma, mujoco.mjtState.mjSTATE_FULLPHYSICS)))
    for b in range(batch):
        da.qpos[:], da.qvel[:], da.time = X0[b, :6], 0.0, 0.0
        mujoco.mj_getState(ma, da, state0[b], mujoco.mjtState.mjSTATE_FULLPHYSICS)
    ctrl = np.broadcast_to(qd, (batch, n, 6)).copy()
    datas = [mujoco.MjData(ma) for _ in range(2)]
    mj_rollout.rollout(ma, datas, state0, ctrl[:, :10])
    t_mp, t_mn = _best(mj_python, 2), _best(mj_native)
    t_mb = _best(lambda: mj_rollout.rollout(ma, datas, state0, ctrl), 2)
    rows += [
        ("IRB 120, joint PD, RK4", "robodyn Python loop vs MuJoCo, PD in Python", n / t_py,
         n / t_mp),
        ("IRB 120, joint PD, RK4", "robodyn compiled loop vs MuJoCo native PD actuators",
         n / t_cc, n / t_mn),
        ("IRB 120, joint PD, RK4", f"batch of {batch}: robodyn compiled vs mujoco.rollout",
         batch * n / t_b, batch * n / t_mb),
    ]


def anymal_case(seconds: float, batch: int, rows: list):
    model = rd.models.anymal_c()
    q = model.neutral()
    for leg, s in (("LF", 1), ("RF", 1), ("LH", -1), ("RH", -1)):
        q[model.q_slice(f"{leg}_HFE")] = 0.4 * s
        q[model.q_slice(f"{leg}_KFE")] = -0.8 * s
    lowest = min(rd.frame_pose(model, q, f)[2, 3] for f in FEET)
    q[2] = 0.05 - lowest + FOOT_RADIUS
    qj = q[7:].copy()
    kp, kd = np.full(12, 300.0), np.full(12, 8.0)
    n = round(seconds / 1e-3)

    hard = RobotSystem(model, hard_contacts=HardContacts(FEET, radius=FOOT_RADIUS))
    soft = RobotSystem(model, contacts=[SoftContact(FEET, stiffness=2e4,
                                                    damping=2 * np.sqrt(2e4 * 12.0),
                                                    friction=0.8, radius=FOOT_RADIUS)])
    pd_h, pd_s = JointPD(hard, kp=kp, kd=kd, q_des=qj), JointPD(soft, kp=kp, kd=kd, q_des=qj)
    simulate(hard, hard.state(q), 0.01, 1e-3, pd_h, engine="python", progress=False)
    t_h = _best(lambda: simulate(hard, hard.state(q), seconds, 1e-3, pd_h, engine="python",
                                 progress=False), 1)
    simulate(hard, hard.state(q), 0.01, 1e-3, pd_h, engine="compiled", progress=False)
    t_hc = _best(lambda: simulate(hard, hard.state(q), seconds, 1e-3, pd_h, engine="compiled",
                                  progress=False))
    t_s = _best(lambda: simulate(soft, soft.state(q), seconds, 1e-3, pd_s, engine="python",
                                 progress=False), 1)
    simulate(soft, soft.state(q), 0.01, 1e-3, pd_s, engine="compiled", progress=False)
    t_sc = _best(lambda: simulate(soft, soft.state(q), seconds, 1e-3, pd_s, engine="compiled",
                                  progress=False))
    rng = np.random.default_rng(1)
    Q = np.tile(q, (batch, 1))
    Q[:, 7:] += 0.05 * rng.normal(size=(batch, 12))
    t_sb = _best(lambda: simulate(soft, soft.state(Q), seconds, 1e-3, pd_s, engine="python",
                                  progress=False), 1)
    simulate(soft, soft.state(Q), 0.01, 1e-3, pd_s, engine="compiled", progress=False)
    t_sbc = _best(lambda: simulate(soft, soft.state(Q), seconds, 1e-3, pd_s, engine="compiled",
                                   progress=False), 2)

    ma = mjspec_from_model(model, kp, kd, feet=FEET, floor=True, integrator="EULER")
    da = mujoco.MjData(ma)
    da.ctrl[:] = qj

    def mj_native():
        da.qpos[:], da.qvel[:] = q, 0.0
        mujoco.mj_step(ma, da, nstep=n)

    state0 = np.zeros((batch, mujoco.mj_stateSize(ma, mujoco.mjtState.mjSTATE_FULLPHYSICS)))
    for b in range(batch):
        da.qpos[:], da.qvel[:], da.time = Q[b], 0.0, 0.0
        mujoco.mj_getState(ma, da, state0[b], mujoco.mjtState.mjSTATE_FULLPHYSICS)
    ctrl = np.broadcast_to(qj, (batch, n, 12)).copy()
    datas = [mujoco.MjData(ma) for _ in range(2)]
    t_mn = _best(mj_native)
    t_mb = _best(lambda: mj_rollout.rollout(ma, datas, state0, ctrl), 2)
    rows += [
        ("ANYmal C drop, joint PD", "robodyn hard contacts (KKT, RK4), Python loop vs MuJoCo "
         "(Euler)", n / t_h, n / t_mn),
        ("ANYmal C drop, joint PD", "robodyn hard contacts (KKT, RK4), compiled loop vs MuJoCo "
         "(Euler)", n / t_hc, n / t_mn),
        ("ANYmal C drop, joint PD", "robodyn soft contacts (RK4), Python loop vs MuJoCo "
         "(Euler)", n / t_s, n / t_mn),
        ("ANYmal C drop, joint PD", "robodyn soft contacts (RK4), compiled loop vs MuJoCo "
         "(Euler)", n / t_sc, n / t_mn),
        ("ANYmal C drop, joint PD", f"batch of {batch}: robodyn soft, Python loop vectorized "
         "vs mujoco.rollout", batch * n / t_sb, batch * n / t_mb),
        ("ANYmal C drop, joint PD", f"batch of {batch}: robodyn soft, compiled vs "
         "mujoco.rollout", batch * n / t_sbc, batch * n / t_mb),
    ]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=1.0, help="simulated seconds per run")
    ap.add_argument("--batch", type=int, default=32)
    args = ap.parse_args()
    if mujoco is None:
        raise SystemExit("this benchmark needs mujoco")
    import numba

    print(f"robodyn {rd.__version__}, mujoco {mujoco.__version__}, numpy {np.__version__}, "
          f"numba {numba.__version__}, Python {platform.python_version()}, "
          f"{numba.config.NUMBA_NUM_THREADS} threads; {args.seconds:g} s at dt = 1 ms")
    rows: list = []
    irb120_case(args.seconds, args.batch, rows)
    anymal_case(args.seconds, args.batch, rows)
    print("| case | comparison | robodyn steps/s | MuJoCo steps/s | robodyn / MuJoCo |")
    print("| --- | --- | ---: | ---: | ---: |")
    for case, what, a, b in rows:
        print(f"| {case} | {what} | {a:,.0f} | {b:,.0f} | {a / b:.3g} |")


if __name__ == "__main__":
    main()
