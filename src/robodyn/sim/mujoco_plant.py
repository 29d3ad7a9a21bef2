"""A robot simulated by MuJoCo and driven by robodyn's controllers: an independent plant.

Needs the ``[mjcf]`` extra (``pip install "robodyn[mjcf]"``); ``MujocoPlant.panda()``
also ``[robots]`` (example-robot-data).

MuJoCo does the physics (its own URDF/MJCF import, its own dynamics and
integrator, contacts where the file has collision geometry); robodyn only
computes the control. The controller is any :class:`~robodyn.sim.system.Controller`
``u = controller(t, x)`` on x = (q, v) in the robodyn model's joint order —
the same objects :func:`~robodyn.sim.simulate` takes — called at its ``rate``
(default ``control_rate``, 1 kHz) and held over the MuJoCo steps in between
(zero-order hold, applied as ``qfrc_applied``); the run is a
:class:`~robodyn.sim.trajectory.Trajectory`.

Joints are matched to MuJoCo's by name. The passive terms are set to match the
robodyn model so that both describe the same robot: armature and viscous
damping from the model (MuJoCo's ``dof_armature``, ``dof_damping``), no
``frictionloss``, joint limits off (``joint_limits=True`` turns MuJoCo's limit
constraints on), torques clipped at the model's effort limits like
:class:`~robodyn.sim.robot.RobotSystem`. A URDF is loaded without its
``<visual>``/``<collision>`` elements (free-space arm: the inertias are what
matter; no mesh paths to resolve) and with its fixed links kept as bodies, so
``frame_pose`` reads MuJoCo's own kinematics of e.g. the Panda's ``panda_hand_tcp``.

>>> import numpy as np, robodyn as rd
>>> plant = MujocoPlant.panda()                  # needs robodyn[mjcf] (and [robots])
>>> q0 = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
>>> ctrl = rd.control.dynamic.JointInverseDynamics(plant.model, 100.0, 20.0, q0)
>>> tr = plant.simulate(ctrl, np.r_[q0 + 0.1, np.zeros(7)], 1.5)   # 1 kHz, MuJoCo at 2 kHz
>>> bool(np.abs(tr.x[-1, :7] - q0).max() < 1e-4)           # ë + 20 ė + 100 e = 0
True
"""

from __future__ import annotations

import math
import os
import time
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from robodyn._typing import ArrayLike, FloatArray
from robodyn.errors import InputError, ModelFileError, SimulationError, UnknownNameError
from robodyn.model.model import Model
from robodyn.sim.trajectory import Trajectory

if TYPE_CHECKING:
    from collections.abc import Callable

    from robodyn.sim.system import Controller

__all__ = ["MujocoPlant", "stripped_urdf"]

_INTEGRATORS = ("euler", "rk4", "implicit", "implicitfast")


def _mujoco():
    try:
        import mujoco
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError("MujocoPlant needs MuJoCo: pip install 'robodyn[mjcf]' "
                          "(or pip install mujoco)") from exc
    return mujoco


def stripped_urdf(path: str | os.PathLike, lock_joints: Sequence[str] = ()) -> str:
    """The URDF at ``path`` as a string for MuJoCo: no visual/collision geometry,
    ``lock_joints`` made fixed (mimics on or of them dropped), fixed links kept as
    bodies (``<mujoco><compiler fusestatic="false"/>``).

    >>> from robodyn.model.robots import example_robot_data_dir
    >>> p = example_robot_data_dir() / "robots/panda_description/urdf/panda.urdf"
    >>> s = stripped_urdf(p, ["panda_finger_joint1", "panda_finger_joint2"])
    >>> "<visual" in s, "<mesh" in s, 'fusestatic="false"' in s
    (False, False, True)
    """
    try:
        root = ET.parse(os.fspath(path)).getroot()
    except (OSError, ET.ParseError) as exc:
        raise ModelFileError(f"cannot read the URDF {os.fspath(path)!r}: {exc}") from exc
    for link in root.iter("link"):
        for tag in ("visual", "collision"):
            for e in link.findall(tag):
                link.remove(e)
    names = {j.get("name") for j in root.iter("joint")}
    missing = [n for n in lock_joints if n not in names]
    if missing:
        raise UnknownNameError(f"lock_joints {missing} are not joints of {os.fspath(path)!r}")
    for j in root.iter("joint"):
        locked = j.get("name") in lock_joints
        if locked:
            j.set("type", "fixed")
        for e in j.findall("mimic"):          # a mimic of (or on) a locked joint goes too
            if locked or e.get("joint") in lock_joints:
                j.remove(e)
    for e in root.findall("mujoco"):
        root.remove(e)
    ext = ET.SubElement(root, "mujoco")
    ET.SubElement(ext, "compiler", {"fusestatic": "false", "discardvisual": "true"})
    return ET.tostring(root, encoding="unicode")


def _per_joint(value, model: Model, name: str) -> np.ndarray:
    if isinstance(value, str):
        if value != "model":
            raise InputError(f"{name} must be 'model', a scalar or ({model.nv},), got {value!r}")
        return np.asarray(getattr(model, name), dtype=float).copy()
    a = np.asarray(value, dtype=float)
    if a.ndim > 1 or (a.ndim == 1 and a.shape != (model.nv,)):
        raise InputError(f"{name} must be 'model', a scalar or ({model.nv},), got {a.shape}")
    a = np.broadcast_to(a, (model.nv,)).copy()
    if not (np.isfinite(a).all() and (a >= 0).all()):
        raise InputError(f"{name} must be finite and non-negative, got {value!r}")
    return a


class MujocoPlant:
    """A fixed-base robot in MuJoCo, in the joint order of the robodyn ``model`` (see module).

    ``source``: a ``.urdf`` (loaded stripped, see :func:`stripped_urdf`) or an
    MJCF ``.xml`` file; ``model``: the robodyn model whose joints (by name)
    define q, v and τ (default: ``rd.load(source, lock_joints=...)``);
    ``lock_joints``: URDF joints held fixed (the Panda's finger slides);
    ``timestep`` [s] and ``integrator`` ("rk4", "euler", "implicit",
    "implicitfast") of MuJoCo; ``armature``, ``damping``: "model" (the
    robodyn model's) or values (scalar or (nv,)); ``frictionloss``
    (default 0); ``joint_limits``: MuJoCo's limit constraints on or off;
    ``torque_limit``: None (the model's effort limits), False, or a scalar /
    (nv,) array. ``mj_model``, ``mj_data`` are MuJoCo's objects.
    """

    def __init__(self, source: str | os.PathLike, model: Model | None = None, *,
                 lock_joints: Sequence[str] = (), timestep: float = 5e-4,
                 integrator: str = "rk4", armature: str | ArrayLike = "model",
                 damping: str | ArrayLike = "model",
                 frictionloss: ArrayLike = 0.0, joint_limits: bool = False,
                 torque_limit: bool | ArrayLike | None = None) -> None:
        mujoco = _mujoco()
        path = Path(source)
        if not path.is_file():
            raise ModelFileError(f"model file not found: {os.fspath(path)!r}")
        suffix = path.suffix.lower()
        if suffix == ".urdf":
            spec = mujoco.MjSpec.from_string(stripped_urdf(path, lock_joints))
        elif suffix in (".xml", ".mjcf"):
            if lock_joints:
                raise InputError("lock_joints works for URDF sources only")
            spec = mujoco.MjSpec.from_file(os.fspath(path))
        else:
            raise ModelFileError(f"unknown model file suffix {path.suffix!r}; use .urdf or .xml")
        if model is None:
            from robodyn.model.loaders import load

            model = load(path, lock_joints=tuple(lock_joints)) if lock_joints else load(path)
        if model.floating_base or model.nq != model.nv:
            raise InputError("MujocoPlant needs a fixed-base robodyn model (nq = nv)")
        self.model = model
        n = model.nv
        self.nq = self.nv = n
        self.nx, self.nu = 2 * n, n
        timestep = float(timestep)
        if not (timestep > 0 and math.isfinite(timestep)):
            raise InputError(f"timestep must be positive and finite, got {timestep!r}")
        if integrator not in _INTEGRATORS:
            raise InputError(f"integrator must be one of {', '.join(_INTEGRATORS)}, "
                             f"got {integrator!r}")
        arm = _per_joint(armature, model, "armature")
        damp = _per_joint(damping, model, "damping")
        fric = _per_joint(frictionloss, model, "frictionloss")

        joints = {j.name: j for j in spec.joints}
        names = model.joint_names
        missing = [nm for nm in names if nm not in joints]
        extra = [nm for nm in joints if nm not in names]
        if missing or extra:
            raise UnknownNameError(f"the robodyn model and the MuJoCo model have different "
                                   f"joints: missing in MuJoCo {missing}, extra in MuJoCo "
                                   f"{extra}")
        for k, nm in enumerate(names):
            j = joints[nm]
            if j.type not in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE):
                raise InputError(f"joint {nm!r} is not a hinge or slide joint in MuJoCo")
            j.armature = arm[k]
            dvec = np.zeros(np.size(j.damping))
            dvec.flat[0] = damp[k]
            j.damping = dvec if dvec.size > 1 else float(damp[k])
            j.frictionloss = fric[k]
            j.limited = mujoco.mjtLimited.mjLIMITED_TRUE if joint_limits else \
                mujoco.mjtLimited.mjLIMITED_FALSE
        spec.option.timestep = timestep
        spec.option.integrator = {"euler": mujoco.mjtIntegrator.mjINT_EULER,
                                  "rk4": mujoco.mjtIntegrator.mjINT_RK4,
                                  "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
                                  "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST
                                  }[integrator]
        spec.option.gravity = np.asarray(model.gravity, dtype=float)
        try:
            self.mj_model = spec.compile()
        except Exception as exc:
            raise ModelFileError(f"MuJoCo could not compile {os.fspath(path)!r}: {exc}") from exc
        self.mj_data = mujoco.MjData(self.mj_model)
        self.timestep, self.integrator = timestep, integrator
        m = self.mj_model
        self._qadr = np.array([m.joint(nm).qposadr[0] for nm in names], dtype=np.int64)
        self._vadr = np.array([m.joint(nm).dofadr[0] for nm in names], dtype=np.int64)
        if torque_limit is False:
            lim = np.full(n, np.inf)
        elif torque_limit is None:
            lim = np.asarray(model.effort_limit, dtype=float).copy()
            lim = np.where(lim > 0, lim, np.inf)
        else:
            lim = np.broadcast_to(np.asarray(torque_limit, dtype=float), (n,)).copy()
            if (lim <= 0).any():
                raise InputError(f"torque_limit must be positive, got {torque_limit!r}")
        self.torque_limit = lim
        self._mujoco = mujoco

    @classmethod
    def panda(cls, **kw: Any) -> MujocoPlant:
        """The Franka Panda from the URDF :func:`robodyn.models.panda` loads, fingers locked."""
        from robodyn.model import robots

        path = robots.example_robot_data_dir() / "robots/panda_description/urdf/panda.urdf"
        fingers = ("panda_finger_joint1", "panda_finger_joint2")
        return cls(path, robots.panda(), lock_joints=fingers, **kw)

    def __repr__(self) -> str:
        return (f"<MujocoPlant {self.model.name!r}: nv={self.nv}, timestep={self.timestep}, "
                f"integrator={self.integrator}>")

    # -- state ---------------------------------------------------------------
    @property
    def time(self) -> float:
        return float(self.mj_data.time)

    def set_state(self, x: ArrayLike, t: float = 0.0) -> None:
        """Put MuJoCo at x = (q, v) (robodyn order), time t, zero applied forces."""
        x = np.asarray(x, dtype=float)
        if x.shape != (self.nx,):
            raise InputError(f"x must have shape ({self.nx},) = (q, v), got {x.shape}")
        if not np.isfinite(x).all():
            raise InputError("x contains NaN or infinity")
        d = self.mj_data
        self._mujoco.mj_resetData(self.mj_model, d)
        d.qpos[self._qadr] = x[: self.nq]
        d.qvel[self._vadr] = x[self.nq:]
        d.time = float(t)
        self._mujoco.mj_forward(self.mj_model, d)

    def state(self) -> np.ndarray:
        """x = (q, v) in the robodyn model's order."""
        d = self.mj_data
        return np.concatenate([d.qpos[self._qadr], d.qvel[self._vadr]])

    def step(self, tau: ArrayLike, n: int = 1) -> np.ndarray:
        """Hold τ (robodyn order; clipped at ``torque_limit``) over ``n`` MuJoCo steps."""
        tau = np.asarray(tau, dtype=float).reshape(-1)
        if tau.shape != (self.nu,):
            raise InputError(f"τ must have shape ({self.nu},), got {tau.shape}")
        d = self.mj_data
        d.qfrc_applied[:] = 0.0
        d.qfrc_applied[self._vadr] = np.clip(tau, -self.torque_limit, self.torque_limit)
        for _ in range(int(n)):
            self._mujoco.mj_step(self.mj_model, d)
        return self.state()

    def frame_pose(self, body: str) -> np.ndarray:
        """world_T_body (4, 4) of a MuJoCo body, from MuJoCo's own kinematics."""
        try:
            b = self.mj_model.body(body)
        except KeyError:
            raise UnknownNameError(f"MuJoCo has no body {body!r}") from None
        T = np.eye(4)
        T[:3, :3] = self.mj_data.xmat[b.id].reshape(3, 3)
        T[:3, 3] = self.mj_data.xpos[b.id]
        return T

    # -- runs ----------------------------------------------------------------
    def simulate(self, controller: Controller | Callable[[float, FloatArray], ArrayLike],
                 x0: ArrayLike, t_final: float, *, control_rate: float = 1000.0,
                 u: ArrayLike | None = None, log_every: int = 1,
                 divergence_bound: float = 1e8) -> Trajectory:
        """Run from x0 over [0, t_final] under ``controller`` (or the constant input ``u``).

        The controller runs at its ``rate`` [Hz] when it has one, else at
        ``control_rate``; 1/rate must be a multiple of ``timestep``. The log has
        one sample per ``log_every`` control ticks (and the final state);
        ``u`` rows are the torques held from that sample on (before clipping).
        A NaN/∞ or a state beyond ``divergence_bound`` raises SimulationError.
        """
        rate = getattr(controller, "rate", None) if controller is not None else None
        rate = float(control_rate if rate is None else rate)
        if not (rate > 0 and math.isfinite(rate)):
            raise InputError(f"control rate must be positive and finite [Hz], got {rate!r}")
        sub = round(1.0 / (rate * self.timestep))
        if sub < 1 or abs(sub * self.timestep * rate - 1.0) > 1e-9:
            raise InputError(f"the control period 1/{rate:g} s is not a multiple of the MuJoCo "
                             f"timestep {self.timestep:g} s")
        period = sub * self.timestep
        n = round(float(t_final) / period)
        if n < 0 or abs(n * period - float(t_final)) > 1e-9 * max(1.0, abs(t_final)):
            raise InputError(f"t_final = {t_final} is not a non-negative multiple of the "
                             f"control period {period:g} s")
        log_every = int(log_every)
        if log_every < 1:
            raise InputError(f"log_every must be ≥ 1, got {log_every}")
        self.set_state(np.asarray(x0, dtype=float))
        if controller is not None and hasattr(controller, "reset"):
            controller.reset()
        u_const = np.zeros(self.nu) if u is None else \
            np.broadcast_to(np.asarray(u, dtype=float), (self.nu,)).copy()
        n_log = n // log_every + 1 + (1 if n % log_every else 0)
        T = np.empty(n_log)
        X = np.empty((n_log, self.nx))
        U = np.empty((n_log, self.nu))
        sig: dict[str, list] = {}
        j = 0
        x = self.state()
        uk = u_const
        bound2 = float(divergence_bound) ** 2
        wall0 = time.perf_counter()
        for k in range(n + 1):
            t = k * period
            if controller is not None:
                uk = np.asarray(controller(t, x), dtype=float).reshape(-1)
                if uk.shape != (self.nu,):
                    raise InputError(f"the controller returned shape {uk.shape} at t = {t:.6g}"
                                     f", expected ({self.nu},)")
            if k % log_every == 0 or k == n:
                T[j], X[j], U[j] = t, x, uk
                for name, val in (getattr(controller, "signals", None) or {}).items():
                    sig.setdefault(name, [None] * n_log)[j] = np.array(val, dtype=float)
                j += 1
            if k == n:
                break
            x_prev = x
            x = self.step(uk, sub)
            if not float(np.vdot(x, x)) <= bound2:
                err = SimulationError(f"the MuJoCo state diverged at t = {t + period:.6g} s: "
                                      f"x = {np.array2string(x, precision=4)}")
                err.t, err.x, err.x_prev = t + period, x, x_prev
                err.trajectory = Trajectory(T[:j], X[:j], U[:j], {}, {"diverged_at": t})
                raise err
        wall = time.perf_counter() - wall0
        signals = {}
        for name, col in sig.items():
            col = col[:j]
            proto = next(c for c in col if c is not None)
            signals[name] = np.stack([np.full(proto.shape, np.nan) if c is None else c
                                      for c in col])
        info = {"dt": self.timestep, "control_period": period, "t0": 0.0,
                "t_final": float(t_final), "steps": n * sub, "controller_calls": n + 1,
                "integrator": f"mujoco:{self.integrator}", "log_every": log_every,
                "wall_time": wall, "engine": "mujoco",
                "steps_per_second": n * sub / wall if wall > 0 else math.inf,
                "real_time_factor": float(t_final) / wall if wall > 0 else math.inf,
                "system": "MujocoPlant",
                "controller": type(controller).__name__ if controller is not None else None}
        return Trajectory(T[:j], X[:j], U[:j], signals, info)
