"""What the viewer shows, without a browser: shapes hung from moving bodies, and their poses.

A :class:`Scene` is a list of :class:`Shape` (triangle meshes, each fixed in a body
frame by body_T_shape) plus a function from a state x to the world poses world_T_body
of the bodies, optional contact-force arrows and a trail point. Builders:

- :func:`robot_scene` — a robot :class:`~robodyn.model.Model`: its URDF visuals (STL,
  DAE, OBJ meshes, boxes, cylinders, spheres) or, where a body has none, simple shapes
  (a rod to each child joint and frame, a ball at the centre of mass);
- :func:`multicopter_scene` — arms, rotor discs and the trajectory of a multicopter;
- :func:`aircraft_scene` — fuselage, wing and tail of a fixed-wing aircraft (NED state).

The scene is plain numpy: tests read its meshes and transforms directly, and
:mod:`robodyn.viz.viewer` turns it into a browser view.

>>> import numpy as np, robodyn as rd
>>> s = robot_scene(rd.models.pendulum())
>>> sorted(s.poses(np.array([0.0, 0.0])))
['/pendulum/frames/tip', '/pendulum/rod']
>>> s.poses(np.array([np.pi / 2, 0.0]))["/pendulum/rod"][:3, :3].round(3)[0]
array([0., 0., 1.])
"""

from __future__ import annotations

import functools
import os
import re
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from robodyn._typing import ArrayLike
from robodyn.errors import InputError, ModelFileError

if TYPE_CHECKING:
    from collections.abc import Sequence
    from typing import TypeAlias

    from robodyn.fixedwing.aircraft import Aircraft
    from robodyn.model.model import Model
    from robodyn.rotorcraft.vehicle import Multirotor
    from robodyn.sim.contacts import SoftContact
    from robodyn.sim.robot import RobotSystem

    Viewable: TypeAlias = "Scene | Model | RobotSystem | Multirotor | Aircraft"

__all__ = ["Scene", "Shape", "aircraft_scene", "load_mesh", "multicopter_scene", "robot_scene"]

_GREY = (170, 175, 185)
_ORANGE = (235, 120, 40)
_BLUE = (60, 110, 200)
_FORCE = (220, 30, 30)
FORCE_SCALE = 50.0  # contact-force arrows: N per metre of arrow


@dataclass
class Shape:
    """One triangle mesh: ``vertices`` (n, 3) and ``faces`` (m, 3) in its own frame,
    placed in the ``body`` node's frame by ``T`` = body_T_shape (4, 4)."""

    name: str
    body: str
    T: np.ndarray
    vertices: np.ndarray
    faces: np.ndarray
    color: tuple[int, int, int] = _GREY
    source: str = ""

    def world_vertices(self, world_T_body: np.ndarray) -> np.ndarray:
        """The vertices in the world frame: world_T_body · body_T_shape · v."""
        T = world_T_body @ self.T
        return self.vertices @ T[:3, :3].T + T[:3, 3]


@dataclass
class Scene:
    """Shapes, the moving bodies' poses ``pose_fn(x) -> {body: world_T_body}``, and extras.

    ``arrow_fn(x) -> (N, 2, 3)`` gives force arrows (tail, head) in the world frame;
    ``trail_fn(x) -> (3,)`` a point whose path is drawn; ``frames`` the bodies that get
    coordinate axes; ``root`` = world_T_scene (e.g. z-up from NED).
    """

    name: str
    shapes: list[Shape]
    pose_fn: Callable[[np.ndarray], dict[str, np.ndarray]]
    arrow_fn: Callable[[np.ndarray], np.ndarray] | None = None
    trail_fn: Callable[[np.ndarray], np.ndarray] | None = None
    frames: list[str] = field(default_factory=list)
    root: np.ndarray = field(default_factory=lambda: np.eye(4))
    camera: tuple[tuple[float, float, float], tuple[float, float, float]] = \
        ((1.6, 1.6, 1.2), (0.0, 0.0, 0.4))
    axes_length: float = 0.1
    nx: int | None = None
    skipped: list[str] = field(default_factory=list)

    @property
    def bodies(self) -> list[str]:
        return sorted({s.body for s in self.shapes} | set(self.frames))

    def check_state(self, x: ArrayLike) -> np.ndarray:
        x = np.asarray(x, dtype=float).reshape(-1)
        if self.nx is not None and x.shape[0] != self.nx:
            raise InputError(f"scene {self.name!r} needs a state of {self.nx} entries, "
                             f"got {x.shape[0]}")
        if not np.all(np.isfinite(x)):
            raise InputError(f"scene {self.name!r}: the state has NaN or inf entries")
        return x

    def poses(self, x: ArrayLike) -> dict[str, np.ndarray]:
        """{body: world_T_body} at state x (the scene's root applied)."""
        return {k: self.root @ T for k, T in self.pose_fn(self.check_state(x)).items()}

    def arrows(self, x: ArrayLike) -> np.ndarray:
        """(N, 2, 3) force arrows at state x, world frame (N = 0 without ``arrow_fn``)."""
        if self.arrow_fn is None:
            return np.zeros((0, 2, 3))
        a = np.asarray(self.arrow_fn(self.check_state(x)), dtype=float).reshape(-1, 2, 3)
        return a @ self.root[:3, :3].T + self.root[:3, 3]

    def trail(self, xs: ArrayLike) -> np.ndarray:
        """(N, 3) trail points of the states xs, world frame (N = 0 without ``trail_fn``)."""
        if self.trail_fn is None:
            return np.zeros((0, 3))
        p = np.array([self.trail_fn(self.check_state(x)) for x in xs]).reshape(-1, 3)
        return p @ self.root[:3, :3].T + self.root[:3, 3]

    def bounds(self, x: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """(low, high) corners of the box holding every shape at state x."""
        P = self.poses(x)
        pts = [s.world_vertices(P[s.body]) for s in self.shapes]
        pts += [T[None, :3, 3] for T in P.values()] or [np.zeros((1, 3))]
        pts = np.vstack(pts)
        return pts.min(axis=0), pts.max(axis=0)


# -- meshes -----------------------------------------------------------------------------------

@functools.lru_cache(maxsize=64)
def _load_mesh_cached(path: str, scale: tuple[float, float, float]):
    try:
        import trimesh
    except ImportError as exc:
        raise ModelFileError("loading mesh files needs trimesh: pip install "
                             "'robodyn[viz]'") from exc
    try:
        m = trimesh.load(path, force="mesh")
    except Exception as exc:  # trimesh raises many kinds
        raise ModelFileError(f"cannot read mesh {path!r}: {exc}") from exc
    v = np.asarray(m.vertices, dtype=float) * np.asarray(scale, dtype=float)
    f = np.asarray(m.faces, dtype=np.uint32)
    if v.size == 0 or f.size == 0:
        raise ModelFileError(f"mesh {path!r} has no triangles")
    v.flags.writeable = False
    f.flags.writeable = False
    return v, f


def load_mesh(path: str | os.PathLike,
              scale: ArrayLike = (1.0, 1.0, 1.0)) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (n, 3), faces (m, 3)) of an STL, DAE (Collada) or OBJ file, scaled."""
    p = Path(path)
    if not p.is_file():
        raise ModelFileError(f"mesh file not found: {str(p)!r}")
    return _load_mesh_cached(str(p.resolve()), tuple(float(s) for s in np.broadcast_to(
        np.asarray(scale, dtype=float), (3,))))


def _box(size) -> tuple[np.ndarray, np.ndarray]:
    s = np.asarray(size, dtype=float) / 2
    v = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float) * s
    f = np.array([[0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4],
                  [2, 6, 3], [3, 6, 7], [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5]], np.uint32)
    return v, f


def _cylinder(radius: float, length: float, n: int = 20) -> tuple[np.ndarray, np.ndarray]:
    """A cylinder along z, centred at the origin."""
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    ring = np.c_[radius * np.cos(a), radius * np.sin(a)]
    v = np.vstack([np.c_[ring, np.full(n, -length / 2)], np.c_[ring, np.full(n, length / 2)],
                   [[0, 0, -length / 2], [0, 0, length / 2]]])
    f = []
    for i in range(n):
        j = (i + 1) % n
        f += [[i, j, n + i], [j, n + j, n + i], [2 * n, j, i], [2 * n + 1, n + i, n + j]]
    return v, np.array(f, np.uint32)


def _sphere(radius: float, n: int = 12) -> tuple[np.ndarray, np.ndarray]:
    th = np.linspace(0, np.pi, n + 1)
    ph = np.linspace(0, 2 * np.pi, 2 * n, endpoint=False)
    v = np.array([[np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)]
                  for t in th for p in ph]) * radius
    m = len(ph)
    f = []
    for i in range(n):
        for j in range(m):
            a, b = i * m + j, i * m + (j + 1) % m
            f += [[a, a + m, b], [b, a + m, b + m]]
    return v, np.array(f, np.uint32)


def _rod(p0, p1, radius: float) -> tuple[np.ndarray, np.ndarray] | None:
    """A cylinder from p0 to p1 (None when they coincide)."""
    d = np.asarray(p1, float) - np.asarray(p0, float)
    L = float(np.linalg.norm(d))
    if L < 1e-6:
        return None
    v, f = _cylinder(radius, L)
    z = d / L
    x = np.cross(z, [1.0, 0, 0] if abs(z[0]) < 0.9 else [0, 1.0, 0])
    x /= np.linalg.norm(x)
    R = np.c_[x, np.cross(z, x), z]
    return v @ R.T + (np.asarray(p0) + np.asarray(p1)) / 2, f


def _node(name: str) -> str:
    """A scene-path-safe name: 'irb120 (course)' → 'irb120_course'."""
    return re.sub(r"[^A-Za-z0-9_-]+", "_", str(name)).strip("_") or "robot"


def _T(xyz=(0.0, 0.0, 0.0), R=None) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = xyz
    if R is not None:
        T[:3, :3] = R
    return T


# -- robots ----------------------------------------------------------------------------------

def _visual_shape(geom: dict, where: str):
    kind = geom.get("type")
    if kind == "mesh":
        fn = geom.get("filename")
        if not fn:
            return None
        v, f = load_mesh(fn, geom.get("scale") or (1.0, 1.0, 1.0))
        return v, f, fn
    if kind == "box":
        return (*_box(geom["size"]), "box")
    if kind == "cylinder":
        return (*_cylinder(float(geom["radius"]), float(geom["length"])), "cylinder")
    if kind == "sphere":
        return (*_sphere(float(geom["radius"])), "sphere")
    raise InputError(f"{where}: unknown visual geometry {kind!r}; expected mesh, box, "
                     "cylinder or sphere")


def _color(rgba) -> tuple[int, int, int]:
    if rgba is None:
        return _GREY
    c = np.clip(np.asarray(rgba, dtype=float)[:3], 0, 1)
    return tuple(int(np.rint(255 * k)) for k in c)


def robot_scene(model: Model, contacts: Sequence[SoftContact] | None = None, visuals: bool = True,
                frames: Sequence[str] | None = None) -> Scene:
    """The scene of a robot model; its state is x = (q, v) (or q alone).

    Bodies with URDF visuals show them (``visuals=False`` ignores them); bodies without
    get a rod to each child joint and frame and a ball at the centre of mass (radius
    ∝ m^(1/3)). ``contacts`` (e.g. :class:`~robodyn.sim.SoftContact`) add arrows of their
    forces F (drawn at ``FORCE_SCALE`` = 50 N per metre) at the contact frames. ``frames`` names the
    frames that get axes (default: the operational frames, e.g. ``"ee"``).
    """
    from robodyn.kinematics import frame_pose

    root = f"/{_node(model.name)}"
    node = {i: f"{root}/{b.name}" for i, b in enumerate(model.bodies)}
    node[-1] = f"{root}/world"
    shapes: list[Shape] = []
    skipped: list[str] = []
    has_visual: set[int] = set()
    if visuals:
        for k, (bi, T, geom) in enumerate(model.visuals):
            try:
                got = _visual_shape(geom, f"visual {k} of body {node[bi]!r}")
            except ModelFileError as exc:     # a broken mesh file: simple shapes instead
                skipped.append(f"{node[bi]}: {exc}")
                got = None
            if got is None:
                continue
            v, f, src = got
            shapes.append(Shape(f"{node[bi]}/visual{k}", node[bi], np.asarray(T, float), v, f,
                                _color(geom.get("rgba")), src))
            has_visual.add(bi)
    total = max(float(model.total_mass) if hasattr(model, "total_mass") else 1.0, 1e-6)
    reach = 0.0
    for b in model.bodies:
        reach += float(np.linalg.norm(b.joint.placement[:3, 3]))
    radius = max(0.01, 0.025 * max(reach, 0.2))
    for i, b in enumerate(model.bodies):
        if i in has_visual:
            continue
        ends = [c.joint.placement[:3, 3] for c in model.bodies if c.parent == i]
        ends += [f.placement[:3, 3] for f in model.frames if f.body == i and f.kind == "op"]
        for k, e in enumerate(ends):
            rod = _rod(np.zeros(3), e, radius)
            if rod is not None:
                shapes.append(Shape(f"{node[i]}/rod{k}", node[i], np.eye(4), *rod, _ORANGE,
                                    "rod"))
        m = float(b.inertia.mass)
        if m > 0:
            r = max(radius * 1.3, 0.08 * max(reach, 0.2) * (m / total) ** (1 / 3))
            shapes.append(Shape(f"{node[i]}/com", node[i], _T(np.asarray(b.inertia.com)),
                                *_sphere(r), _BLUE, "com"))
        jr = _rod([0, 0, 0], np.asarray(b.joint.axis, float) * 2.4 * radius, radius * 1.4) \
            if b.joint.type in ("revolute", "continuous", "prismatic") else None
        if jr is not None:
            v, f = jr
            shapes.append(Shape(f"{node[i]}/joint", node[i], np.eye(4),
                                v - np.asarray(b.joint.axis, float) * 1.2 * radius, f, _GREY,
                                "joint"))
    if frames is None:
        frames = [f.name for f in model.frames if f.kind == "op"]
    frame_nodes = {name: f"{root}/frames/{name}" for name in frames}
    body_names = [b.name for b in model.bodies]
    nq, nv = model.nq, model.nv
    world_shapes = any(s.body == node[-1] for s in shapes)
    contacts = list(contacts or ())

    def pose_fn(x):
        q = x[:nq]
        out = {node[i]: frame_pose(model, q, n) for i, n in enumerate(body_names)}
        for name, nd in frame_nodes.items():
            out[nd] = frame_pose(model, q, name)
        if world_shapes:
            out[node[-1]] = np.eye(4)
        return out

    def arrow_fn(x):
        q = x[:nq]
        v = x[nq:nq + nv] if x.shape[0] >= nq + nv else np.zeros(nv)
        arrows = []
        for c in contacts:
            F, _ = c.forces(model, q, v)
            F = np.asarray(F).reshape(-1, 3)
            for fr, Fi in zip(c.frames, F):
                p = frame_pose(model, q, fr)[:3, 3]
                arrows.append((p, p + Fi / FORCE_SCALE))
        return np.array(arrows).reshape(-1, 2, 3)

    lo_hi = max(reach, 0.3)
    if skipped:
        warnings.warn(f"{len(skipped)} visual(s) of {model.name!r} could not be read and are "
                      f"drawn as simple shapes; the first: {skipped[0]}", stacklevel=2)
    return Scene(model.name or "robot", shapes, pose_fn, skipped=skipped,
                 arrow_fn=arrow_fn if contacts else None,
                 frames=list(frame_nodes.values()),
                 camera=((1.8 * lo_hi, 1.8 * lo_hi, 1.2 * lo_hi), (0.0, 0.0, 0.3 * lo_hi)),
                 axes_length=0.15 * lo_hi, nx=None)


# -- vehicles ---------------------------------------------------------------------------------

def _quat_rotmat(xi) -> np.ndarray:
    from robodyn.spatial import quat_to_rotmat
    return quat_to_rotmat(np.asarray(xi, dtype=float) / np.linalg.norm(xi))


def multicopter_scene(vehicle: Multirotor) -> Scene:
    """A multicopter (state (r, ξ_IB, v, ω), z up): arms, rotor discs, body, its trail."""
    p = vehicle.params
    body = f"/{_node(p.name)}/body"
    arm = float(np.linalg.norm(p.rotor_positions, axis=1).max())
    shapes = [Shape(f"{body}/hub", body, np.eye(4), *_box((0.3 * arm, 0.3 * arm, 0.08 * arm)),
                    _BLUE, "box")]
    for i, (r, ax, s) in enumerate(zip(p.rotor_positions, p.rotor_axes, p.spins)):
        rod = _rod(np.zeros(3), r, 0.04 * arm)
        if rod is not None:
            shapes.append(Shape(f"{body}/arm{i}", body, np.eye(4), *rod, _GREY, "rod"))
        disc_v, disc_f = _cylinder(float(p.rotor_radius), 0.02 * arm, 24)
        z = np.asarray(ax, float) / np.linalg.norm(ax)
        x = np.cross(z, [1.0, 0, 0] if abs(z[0]) < 0.9 else [0, 1.0, 0])
        x /= np.linalg.norm(x)
        shapes.append(Shape(f"{body}/rotor{i}", body,
                            _T(np.asarray(r) + 0.05 * arm * z, np.c_[x, np.cross(z, x), z]),
                            disc_v, disc_f, _ORANGE if s > 0 else (90, 90, 90), "rotor"))

    def pose_fn(x):
        return {body: _T(x[:3], _quat_rotmat(x[3:7]))}

    return Scene(p.name, shapes, pose_fn, trail_fn=lambda x: x[:3], frames=[body],
                 camera=((3.0, -3.0, 2.5), (0.0, 0.0, 1.0)), axes_length=0.5 * arm, nx=13)


# z-up world (x = north, y = west, z = up) from NED: a rotation by π about the north axis
_ZUP_NED = _T(R=np.diag([1.0, -1.0, -1.0]))


def aircraft_scene(aircraft: Aircraft) -> Scene:
    """A fixed-wing aircraft (state (u, v, w, p, q, r, φ, θ, ψ, n, e, d), NED and FRD body):
    fuselage, wing, tailplane and fin sized from span and chord, and its trail."""
    from robodyn.fixedwing.eom import rotation_ned_body

    b, c = float(aircraft.span), float(aircraft.chord)
    body = f"/{_node(aircraft.name)}/body"
    L = 0.55 * b
    shapes = [
        Shape(f"{body}/fuselage", body, _T((-0.1 * L, 0, 0)), *_box((L, 0.08 * L, 0.08 * L)),
              _GREY, "box"),
        Shape(f"{body}/wing", body, _T((0.1 * L, 0, 0)), *_box((c, b, 0.02 * b)), _BLUE, "box"),
        Shape(f"{body}/tailplane", body, _T((-0.55 * L, 0, 0)),
              *_box((0.7 * c, 0.35 * b, 0.015 * b)), _BLUE, "box"),
        Shape(f"{body}/fin", body, _T((-0.55 * L, 0, -0.1 * b)),   # FRD: up is −z
              *_box((0.7 * c, 0.015 * b, 0.2 * b)), _ORANGE, "box"),
    ]

    def pose_fn(x):
        return {body: _T(x[9:12], rotation_ned_body(x[6], x[7], x[8]))}

    return Scene(aircraft.name, shapes, pose_fn, trail_fn=lambda x: x[9:12], frames=[body],
                 root=_ZUP_NED, camera=((-8 * b, 8 * b, 4 * b), (0.0, 0.0, 0.0)),
                 axes_length=0.3 * b, nx=12)


def scene_for(thing: Viewable, **kwargs: Any) -> Scene:
    """The scene of a robot :class:`~robodyn.model.Model`, a :class:`~robodyn.sim.RobotSystem`
    (its contacts become force arrows), a multicopter or a fixed-wing aircraft."""
    from robodyn.model import Model

    if isinstance(thing, Scene):
        return thing
    if isinstance(thing, Model):
        return robot_scene(thing, **kwargs)
    model = getattr(thing, "model", None)
    if isinstance(model, Model):
        kwargs.setdefault("contacts", getattr(thing, "contacts", None))
        return robot_scene(model, **kwargs)
    if hasattr(getattr(thing, "params", None), "rotor_positions"):
        return multicopter_scene(thing)
    if hasattr(thing, "span") and hasattr(thing, "chord"):
        return aircraft_scene(thing)
    vehicle = getattr(thing, "aircraft", None)
    if vehicle is not None and hasattr(vehicle, "span"):
        return aircraft_scene(vehicle)
    raise InputError(f"no scene for a {type(thing).__name__}; expected a Model, RobotSystem, "
                     "multicopter or fixed-wing aircraft")
