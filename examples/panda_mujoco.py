"""robodyn's dynamic controllers driving a Franka Panda that MuJoCo simulates.

MuJoCo loads the Panda from the same URDF as ``rd.models.panda()`` and does the
physics (RK4 at 2 kHz); robodyn computes the torques at 1 kHz (zero-order hold).
Three runs from the same start: PD + gravity compensation to a joint target,
task-space inverse dynamics to the pose of that target, and operational space
control of the pose with a null-space posture task. The pose errors are measured
with MuJoCo's own kinematics of ``panda_hand_tcp``.

    python examples/panda_mujoco.py [--seconds 3] [--out panda_mujoco.png]
"""

from __future__ import annotations

import argparse

import numpy as np

import robodyn as rd
from robodyn.control.dynamic import (
    JointImpedance,
    OperationalSpaceControl,
    TaskSpaceInverseDynamics,
)


def tcp_error(plant, T_des):
    T = plant.frame_pose("panda_hand_tcp")
    return (float(np.linalg.norm(T_des[:3, 3] - T[:3, 3])),
            float(np.linalg.norm(rd.spatial.rotation_error(T_des[:3, :3], T[:3, :3]))))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=3.0)
    ap.add_argument("--out", default="panda_mujoco.png")
    args = ap.parse_args()

    plant = rd.sim.MujocoPlant.panda()
    model = plant.model
    q_start = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
    q_target = q_start + np.array([0.3, 0.2, -0.2, 0.3, 0.2, -0.2, 0.3])
    T_des = rd.frame_pose(model, q_target, "ee")
    Mii = np.diag(rd.mass_matrix(model, q_target))
    controllers = {
        "PD + g (joint target)": JointImpedance(model, 100.0 * Mii, 20.0 * Mii, q_target),
        "task-space ID": TaskSpaceInverseDynamics(model, "ee", T_des, kp=25.0, kd=10.0,
                                                  posture_kd=5.0),
        "OSC + null-space posture": OperationalSpaceControl(
            model, "ee", T_des, kp=25.0, kd=10.0, q_posture=q_start, kp_posture=20.0,
            kd_posture=5.0),
    }
    runs = {}
    x0 = np.r_[q_start, np.zeros(7)]
    for name, ctrl in controllers.items():
        tr = plant.simulate(ctrl, x0, args.seconds, log_every=5)
        runs[name] = tr
        dp, dr = tcp_error(plant, T_des)
        print(f"{name:>26}: final TCP error {dp * 1e3:.4f} mm, {dr * 1e3:.4f} mrad "
              f"(MuJoCo's kinematics); max |q − q*| {np.abs(tr.x[-1, :7] - q_target).max():.2e}"
              f" rad; real-time factor {tr.real_time_factor:.1f}")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot")
        return
    fig, ax = plt.subplots(figsize=(7, 4))
    for name, tr in runs.items():
        p = rd.frame_pose(model, tr.x[:, :7], "ee")[:, :3, 3]
        ax.semilogy(tr.t, np.linalg.norm(p - T_des[:3, 3], axis=1) + 1e-12, label=name)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("‖r* − r‖ [m]")
    ax.set_title("Panda in MuJoCo, robodyn controllers at 1 kHz")
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
