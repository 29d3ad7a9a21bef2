"""Built-in robots (``rd.models``): the course's models, teaching models, and real robots.

- :func:`irb120`: the ABB IRB 120 of exercises 1–2 (course or CAD parameters);
- :func:`planar_legged`: the planar legged robot with an arm of exercise 3;
- teaching models :func:`planar_2r`, :func:`planar_3r`, :func:`pendulum`,
  :func:`cart_pole`;
- from ``example-robot-data`` (``pip install example-robot-data``):
  :func:`panda`, :func:`ur5`, :func:`anymal_c`, :func:`anymal_b`,
  :func:`solo12`, :func:`go1`.

>>> import robodyn as rd
>>> m = rd.models.irb120()
>>> m.nq, m.joint_names[0], "ee" in m.frame_names
(6, 'joint1', True)
"""

from __future__ import annotations

import importlib.metadata
import math
import os
import sys
import sysconfig
import warnings
from pathlib import Path

import numpy as np

from robodyn.errors import InputError, ModelFileError, ModelWarning
from robodyn.model.builder import ModelBuilder
from robodyn.model.dh import from_axis_offsets
from robodyn.model.inertia import Inertia
from robodyn.model.model import Frame, Model

__all__ = ["anymal_b", "anymal_c", "available", "cart_pole", "example_robot_data_dir", "go1",
           "irb120", "panda", "pendulum", "planar_2r", "planar_3r", "planar_legged",
           "solo12", "ur5"]

_DEG = math.pi / 180.0

# -- ABB IRB 120 ------------------------------------------------------------------------------

_IRB_AXES = ("z", "y", "y", "x", "y", "x")
_IRB_OFFSETS = ((0, 0, 0.145), (0, 0, 0.145), (0, 0, 0.270), (0.134, 0, 0.070), (0.168, 0, 0),
                (0.072, 0, 0))
_IRB_LOWER = np.array([-165, -110, -110, -160, -120, -400]) * _DEG
_IRB_UPPER = np.array([165, 110, 70, 160, 120, 400]) * _DEG
_IRB_VELOCITY = np.array([250, 250, 250, 320, 320, 420]) * _DEG
# The course's parameter set: (mass, CoM in frame k, diag inertia about the CoM in frame k).
_IRB_COURSE = ((3.0, (0, 0, 0.062), (0.014, 0.010, 0.014)),
               (3.9, (0, 0, 0.12), (0.060, 0.026, 0.042)),
               (2.9, (0.5, 0, 0.03), (0.008, 0.013, 0.017)),
               (1.3, (0, 0, 0.07), (0.003, 0.005, 0.004)),
               (0.55, (0, 0, 0.03), (0.0004, 0.0008, 0.0009)),
               (0.014, (0, 0, 0), (0.002, 0.002, 0.003)))
# ROS-Industrial abb_irb120_support (irb120_3_58): mass, CoM and (ixx, ixy, ixz, iyy, iyz, izz)
# in the ROS link frames. Those frames are parallel to the course's frames at q = 0; ROS's
# link_1 sits 0.145 m lower (along joint 1's axis) and link_4 0.134 m further back (along
# joint 4's axis), shifts _IRB_CAD_SHIFT that stay constant in the link frame.
_IRB_CAD = ((3.067, (9.77e-05, -0.00012, 0.23841),
             (0.0142175, -1.28579e-05, -2.31364e-05, 0.0144041, 1.93404e-05, 0.0104533)),
            (3.909, (0.00078, -0.00212, 0.10124),
             (0.0603111, 9.83431e-06, 5.72407e-05, 0.041569, -0.00050497, 0.0259548)),
            (2.944, (0.02281, 0.00106, 0.05791),
             (0.00835606, -8.01545e-05, 0.00142884, 0.016713, -0.000182227, 0.0126984)),
            (1.328, (0.2247, 0.00015, 0.00041),
             (0.00284661, -2.12765e-05, -1.6435e-05, 0.00401346, 1.31336e-05, 0.0052535)),
            (0.546, (-0.00109, 3.68e-05, 6.22e-05),
             (0.000404891, 1.61943e-06, 8.46805e-07, 0.000892825, -1.51792e-08, 0.000815468)),
            (0.137, (-0.00706, -0.00017, -1.32e-06), (0.001, 0, 0, 0.001, 0, 0.001)))
_IRB_CAD_SHIFT = ((0, 0, 0.145), (0, 0, 0), (0, 0, 0), (0.134, 0, 0), (0, 0, 0), (0, 0, 0))


def irb120(params: str = "course", friction: float | bool = 0.0) -> Model:
    """The ABB IRB 120 of the course (exercises 1a–2b): 6 revolute joints, frame ``"ee"``.

    Kinematics from the course's table: step k translates by r_{k-1,k} in frame
    k-1 and rotates about axis n_k (z, y, y, x, y, x) in frame k; T_I0 = T_6E = I.
    At q = 0 the end effector is at (0.374, 0, 0.630) m. Limits: the
    manufacturer's position and velocity limits. Bodies ``link1`` … ``link6``,
    joints ``joint1`` … ``joint6``.

    ``params="course"`` (default) are the course's dynamic parameters, which
    its solutions use. Two of them are physically odd and kept on purpose so
    students reproduce the course's numbers: link 3's CoM lies 0.5 m out
    along x, and link 6 weighs only 14 g. ``params="cad"`` are the
    manufacturer's CAD values as published in ROS-Industrial's
    ``abb_irb120_support`` (moved into the course's link frames; link 6's
    inertia there is a placeholder 0.001 kg m²). ``friction``: viscous joint
    damping [N m s/rad] (the course's value is 0.1; ``True`` means 0.1).

    >>> m = irb120()
    >>> [round(b.inertia.mass, 3) for b in m.bodies]
    [3.0, 3.9, 2.9, 1.3, 0.55, 0.014]
    """
    if params == "course":
        inert = [Inertia.from_diag(m, c, d) for m, c, d in _IRB_COURSE]
    elif params == "cad":
        inert = []
        for (m, c, (xx, xy, xz, yy, yz, zz)), s in zip(_IRB_CAD, _IRB_CAD_SHIFT):
            inert.append(Inertia(m, np.subtract(c, s), [[xx, xy, xz], [xy, yy, yz],
                                                         [xz, yz, zz]]))
    else:
        raise InputError(f"params must be 'course' or 'cad', got {params!r}")
    fr = 0.1 if friction is True else float(friction)
    if fr < 0:
        raise InputError(f"friction must be non-negative, got {friction!r}")
    return from_axis_offsets(_IRB_AXES, _IRB_OFFSETS, inertias=inert, lower=_IRB_LOWER,
                             upper=_IRB_UPPER, velocity=_IRB_VELOCITY, damping=fr,
                             name=f"irb120 ({params})")


# -- planar legged robot of exercise 3 -----------------------------------------------------

def planar_legged() -> Model:
    """The planar (x–z) legged robot with an arm of exercise 3: nq = nv = 10, 7 actuated.

    q = (x_B, z_B, θ_B, q1 … q7): joints ``base_x``, ``base_z`` (prismatic
    along x, z through massless bodies), ``base_pitch`` (revolute about y, body
    ``base``), then ``hind_hip``, ``hind_knee`` (leg at x = −0.3 m),
    ``front_hip``, ``front_knee`` (leg at x = +0.3 m), ``shoulder``, ``elbow``,
    ``wrist`` (arm at x = +0.15 m). All joints rotate about +y. Base cuboid
    0.6 × 0.2 × 0.1 m, 10 kg; thighs and shanks 0.3 m, 0.5 kg, radius 0.015 m,
    hanging along −z; upper and lower arm 0.3 m, 0.5 kg, hand 0.15 m, 0.1 kg,
    pointing along +z (radius 0.015 m assumed); CoMs at mid-length, inertias of
    solid cylinders. Frames ``foot_hind``, ``foot_front`` (centres of the
    0.02 m foot spheres, at the shank ends) and ``hand`` (the hand's tip).
    Effort limit 50 N m on the actuated joints. Start state of the exercise:
    :data:`PLANAR_LEGGED_START`.

    >>> m = planar_legged()
    >>> m.nq, m.joint_names[:4]
    (10, ('base_x', 'base_z', 'base_pitch', 'hind_hip'))
    """
    b = ModelBuilder("planar_legged")
    b.add_body("base_x", None, "prismatic", joint_name="base_x", axis="x")
    b.add_body("base_z", "base_x", "prismatic", joint_name="base_z", axis="z")
    b.add_body("base", "base_z", "revolute", joint_name="base_pitch", axis="y",
               inertia=Inertia.cuboid(10.0, (0.6, 0.2, 0.1)))
    r, L = 0.015, 0.3
    for leg, x in (("hind", -0.3), ("front", 0.3)):
        b.add_body(f"{leg}_thigh", "base", "revolute", joint_name=f"{leg}_hip", axis="y",
                   xyz=(x, 0, -0.05), effort=50.0,
                   inertia=Inertia.cylinder(0.5, r, L, "z", com=(0, 0, -L / 2)))
        b.add_body(f"{leg}_shank", f"{leg}_thigh", "revolute", joint_name=f"{leg}_knee",
                   axis="y", xyz=(0, 0, -L), effort=50.0,
                   inertia=Inertia.cylinder(0.5, r, L, "z", com=(0, 0, -L / 2)))
        b.add_frame(f"foot_{leg}", f"{leg}_shank", xyz=(0, 0, -L))
    b.add_body("upper_arm", "base", "revolute", joint_name="shoulder", axis="y",
               xyz=(0.15, 0, 0.05), effort=50.0,
               inertia=Inertia.cylinder(0.5, r, L, "z", com=(0, 0, L / 2)))
    b.add_body("lower_arm", "upper_arm", "revolute", joint_name="elbow", axis="y",
               xyz=(0, 0, L), effort=50.0,
               inertia=Inertia.cylinder(0.5, r, L, "z", com=(0, 0, L / 2)))
    b.add_body("hand_link", "lower_arm", "revolute", joint_name="wrist", axis="y",
               xyz=(0, 0, L), effort=50.0,
               inertia=Inertia.cylinder(0.1, r, 0.15, "z", com=(0, 0, 0.075)))
    b.add_frame("hand", "hand_link", xyz=(0, 0, 0.15))
    return b.build()


#: The exercise's start state (x_B, z_B, θ_B, q1 … q7) of :func:`planar_legged`.
PLANAR_LEGGED_START = (0.0, 0.49, 0.0, 0.9, -1.5, 0.9, -1.5, 0.5, 0.8, 0.6)


# -- teaching models ------------------------------------------------------------------------

def _rod(m: float, length: float) -> Inertia:
    """A slender uniform rod along x from the origin: m l²/12 across it about its CoM."""
    return Inertia.from_diag(m, (length / 2, 0, 0), (0.0, m * length**2 / 12, m * length**2 / 12))


def _planar(n: int, lengths, masses, name: str) -> Model:
    lengths = np.broadcast_to(np.asarray(lengths, dtype=float), (n,))
    masses = np.broadcast_to(np.asarray(masses, dtype=float), (n,))
    if (lengths <= 0).any() or (masses < 0).any():
        raise InputError("lengths must be positive and masses non-negative")
    b = ModelBuilder(name)
    parent, x = None, 0.0
    for i in range(n):
        b.add_body(f"link{i + 1}", parent, "revolute", joint_name=f"joint{i + 1}", axis="-y",
                   xyz=(x, 0, 0), inertia=_rod(float(masses[i]), float(lengths[i])))
        parent, x = f"link{i + 1}", float(lengths[i])
    b.add_frame("ee", parent, xyz=(x, 0, 0))
    return b.build()


def planar_2r(lengths=(1.0, 1.0), masses=(1.0, 1.0)) -> Model:
    """A planar 2R arm in the vertical x–z plane (gravity −z), links along x at q = 0.

    Joint axes are −y, so positive angles lift the arm (rotate x toward +z).
    Links are slender uniform rods; frame ``"ee"`` at the tip.

    >>> float(planar_2r().frame("ee").placement[0, 3])
    1.0
    """
    return _planar(2, lengths, masses, "planar_2r")


def planar_3r(lengths=(1.0, 1.0, 1.0), masses=(1.0, 1.0, 1.0)) -> Model:
    """A planar 3R arm, as :func:`planar_2r` with a third link.

    >>> planar_3r().nq
    3
    """
    return _planar(3, lengths, masses, "planar_3r")


def pendulum(length: float = 1.0, mass: float = 1.0) -> Model:
    """A point mass on a massless rod, hanging along −z at q = 0, swinging about +y.

    Frame ``"tip"`` at the mass.

    >>> float(pendulum().frame("tip").placement[2, 3])
    -1.0
    """
    b = ModelBuilder("pendulum")
    b.add_body("rod", None, "revolute", joint_name="hinge", axis="y",
               inertia=Inertia(mass, (0, 0, -length), np.zeros((3, 3))))
    b.add_frame("tip", "rod", xyz=(0, 0, -length))
    return b.build()


def cart_pole(cart_mass: float = 1.0, pole_mass: float = 0.1, pole_length: float = 1.0) -> Model:
    """A cart on a rail along x (joint ``cart``) with a uniform pole (joint ``pole``, about +y).

    The pole stands upright (+z) at q = 0; positive angles tip it toward +x.
    Frame ``"tip"`` at the pole's end.

    >>> cart_pole().joint_names
    ('cart', 'pole')
    """
    b = ModelBuilder("cart_pole")
    b.add_body("cart", None, "prismatic", joint_name="cart", axis="x",
               inertia=Inertia.cuboid(cart_mass, (0.3, 0.2, 0.1)))
    L = pole_length
    b.add_body("pole", "cart", "revolute", joint_name="pole", axis="y",
               inertia=Inertia.from_diag(pole_mass, (0, 0, L / 2),
                                         (pole_mass * L**2 / 12, pole_mass * L**2 / 12, 0.0)))
    b.add_frame("tip", "pole", xyz=(0, 0, L))
    return b.build()


# -- example-robot-data ---------------------------------------------------------------------

_ERD_REL = Path("cmeel.prefix") / "share" / "example-robot-data"


def example_robot_data_dir() -> Path:
    """The installed ``example-robot-data`` folder (it holds ``robots/``).

    Found through the package's metadata, then the interpreter's site folders
    and ``sys.path``. Raises :class:`ModelFileError` with an install hint if
    it is not installed.
    """
    candidates: list[Path] = []
    try:
        dist = importlib.metadata.distribution("example-robot-data")
        for f in dist.files or ():
            parts = Path(f).parts
            if "example-robot-data" in parts and "robots" in parts:
                p = Path(dist.locate_file(f))
                k = len(p.parts) - 1 - p.parts[::-1].index("example-robot-data")
                candidates.append(Path(*p.parts[: k + 1]))
                break
    except importlib.metadata.PackageNotFoundError:
        pass
    for key in ("purelib", "platlib"):
        try:
            candidates.append(Path(sysconfig.get_paths()[key]) / _ERD_REL)
        except KeyError:
            pass
    candidates += [Path(p) / _ERD_REL for p in sys.path if p]
    for c in candidates:
        if (c / "robots").is_dir():
            return c
    raise ModelFileError("example-robot-data is not installed; install it with "
                         "`pip install example-robot-data` to load this robot")


def _erd_urdf(rel: str, floating_base: bool, ee: tuple[str, str] | None = None, **kw) -> Model:
    from robodyn.model.urdf import load_urdf

    root = example_robot_data_dir()
    path = root / "robots" / rel
    if not path.is_file():
        raise ModelFileError(f"{str(path)!r} is missing from example-robot-data; reinstall it")
    # some links of these files (ANYmal C's cameras and hatch, the Go1's base) carry inertias
    # that violate the triangle inequality; Pinocchio loads them, the merged bodies are
    # physical, so the built-in robots load without the ModelWarning rd.load would give
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModelWarning)
        m = load_urdf(path, floating_base=floating_base, package_dirs=[os.fspath(root.parent)],
                      **kw)
    if ee is None:
        return m
    name, of = ee
    f = m.frame(of)
    frames = (*m.frames, Frame(name, f.body, f.placement, "op"))
    return Model(m.name, m.bodies, frames, m.gravity, visuals=m.visuals)


def panda(fingers: bool = False) -> Model:
    """Franka Emika Panda (example-robot-data): 7 arm joints, frame ``"ee"`` = ``panda_hand_tcp``.

    ``fingers=False`` (default) locks the two finger slides (their mass is
    merged into the hand); ``fingers=True`` keeps them as two independent
    prismatic joints (nq = 9; the URDF's mimic coupling is not enforced).
    """
    if fingers:
        return _erd_urdf("panda_description/urdf/panda.urdf", False, ("ee", "panda_hand_tcp"),
                         mimic="independent")
    return _erd_urdf("panda_description/urdf/panda.urdf", False, ("ee", "panda_hand_tcp"),
                     lock_joints=("panda_finger_joint1", "panda_finger_joint2"))


def ur5() -> Model:
    """Universal Robots UR5 (example-robot-data): 6 joints, frame ``"ee"`` = ``tool0``."""
    return _erd_urdf("ur_description/urdf/ur5_robot.urdf", False, ("ee", "tool0"))


def anymal_c() -> Model:
    """ANYbotics ANYmal C (example-robot-data, simple): floating base + 12 joints.

    Legs in the file's order LF, LH, RF, RH; feet frames ``LF_FOOT`` … ``RH_FOOT``.
    """
    return _erd_urdf("anymal_c_simple_description/urdf/anymal.urdf", True)


def anymal_b() -> Model:
    """ANYbotics ANYmal B (example-robot-data, simple): floating base + 12 joints.

    Feet frames ``LF_FOOT``, ``RF_FOOT``, ``LH_FOOT``, ``RH_FOOT``.
    """
    return _erd_urdf("anymal_b_simple_description/robots/anymal.urdf", True)


def solo12() -> Model:
    """ODRI Solo 12 (example-robot-data): floating base + 12 joints.

    Feet frames ``FL_FOOT``, ``FR_FOOT``, ``HL_FOOT``, ``HR_FOOT``.
    """
    return _erd_urdf("solo_description/robots/solo12.urdf", True)


def go1() -> Model:
    """Unitree Go1 (example-robot-data): floating base + 12 joints.

    Feet frames ``FR_foot``, ``FL_foot``, ``RR_foot``, ``RL_foot``.
    """
    return _erd_urdf("go1_description/urdf/go1.urdf", True)


def available() -> tuple[str, ...]:
    """Names of the built-in robots, for ``getattr(rd.models, name)()``.

    >>> "irb120" in available()
    True
    """
    return tuple(n for n in __all__ if n not in ("available", "example_robot_data_dir"))
