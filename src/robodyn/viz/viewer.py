"""The browser viewer (viser): live during a simulation, replaying a Trajectory, offline HTML.

- :class:`Viewer` starts a viser server (``http://127.0.0.1:8080`` by default), draws a
  :class:`~robodyn.viz.scene.Scene` and moves it: ``update(x)``, ``play(trajectory)``;
- :class:`LiveController` wraps a controller so that ``robodyn.sim.simulate`` updates a
  viewer as it runs;
- :func:`export_html` writes one self-contained HTML file (viser's client and the
  recorded animation inlined, no CDN, opens from ``file://`` offline).

>>> import numpy as np, tempfile, pathlib, robodyn as rd
>>> from robodyn.sim import Trajectory
>>> tr = Trajectory([0.0, 0.5, 1.0], [[0.0, 0], [0.5, 0], [1.0, 0]], np.zeros((3, 1)))
>>> out = export_html(rd.models.pendulum(), tr, pathlib.Path(tempfile.mkdtemp()) / "p.html")
>>> html = out.read_text()
>>> "__VISER_EMBED_DATA__" in html, "<script src=\\"http" in html
(True, False)
"""

from __future__ import annotations

import contextlib
import io
import os
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from robodyn._typing import ArrayLike, FloatArray
from robodyn.errors import InputError
from robodyn.viz.scene import _FORCE, Scene, scene_for

if TYPE_CHECKING:
    from collections.abc import Callable

    from robodyn.fixedwing.rollout import FastTrajectory
    from robodyn.sim.trajectory import Trajectory
    from robodyn.viz.scene import Viewable

__all__ = ["LiveController", "Viewer", "export_html"]


def _viser():
    try:
        import viser
    except ImportError as exc:
        raise InputError("the 3D viewer needs viser: pip install 'robodyn[viz]'") from exc
    return viser


def _wxyz(R: np.ndarray) -> np.ndarray:
    from robodyn.spatial import rotmat_to_quat
    return rotmat_to_quat(R)


class Viewer:
    """A viser scene of ``thing`` (a Scene, Model, RobotSystem, multicopter or aircraft).

    ``port=0`` picks a free port; ``url`` tells where to point a browser. Call
    ``update(x)`` to move it, ``play(trajectory)`` to replay a run, ``close()`` to stop.
    """

    def __init__(self, thing: Viewable, host: str = "127.0.0.1", port: int = 8080,
                 trail: bool = True, quiet: bool = True) -> None:
        viser = _viser()
        self.scene: Scene = scene_for(thing)
        # viser prints a banner even with verbose=False; keep it off the CLI's output
        sink = io.StringIO() if quiet else None
        with contextlib.redirect_stdout(sink) if sink else contextlib.nullcontext():
            self.server = viser.ViserServer(host=host, port=port, verbose=not quiet)
        self.host, self.port = host, self.server.get_port()
        self._trail_on = trail
        self._trail: list[np.ndarray] = []
        self._handles: dict = {}
        self._arrows = None
        self._trail_handle = None
        self._build()

    @property
    def url(self) -> str:
        return f"http://{self.host}:{self.port}"

    def _build(self) -> None:
        s, sc = self.server.scene, self.scene
        cam_pos, look_at = sc.camera
        self.server.initial_camera.position = cam_pos
        self.server.initial_camera.look_at = look_at
        s.set_up_direction("+z")
        s.add_grid("/grid", width=4 * max(abs(np.asarray(cam_pos))), height=4 * max(
            abs(np.asarray(cam_pos))), cell_size=max(0.1, round(max(abs(np.asarray(cam_pos)))
                                                               / 8, 1)))
        for body in sc.bodies:
            if body in sc.frames:
                self._handles[body] = s.add_frame(body, axes_length=sc.axes_length,
                                                  axes_radius=0.04 * sc.axes_length)
            else:
                self._handles[body] = s.add_frame(body, show_axes=False)
        for sh in sc.shapes:
            p, q = sh.T[:3, 3], _wxyz(sh.T[:3, :3])
            s.add_mesh_simple(sh.name, vertices=sh.vertices.astype(np.float32),
                              faces=sh.faces.astype(np.uint32), color=sh.color,
                              position=tuple(p), wxyz=tuple(q), flat_shading=False)

    def frame_states(self, xs: ArrayLike) -> None:
        """Point the (initial) camera at the box holding the scene over the states xs."""
        xs = np.asarray(xs, dtype=float)
        pick = xs[np.unique(np.linspace(0, len(xs) - 1, min(len(xs), 20)).astype(int))]
        lo, hi = zip(*(self.scene.bounds(x) for x in pick))
        lo, hi = np.min(lo, axis=0), np.max(hi, axis=0)
        c, size = (lo + hi) / 2, max(float(np.max(hi - lo)), 0.2)
        self.server.initial_camera.look_at = tuple(c)
        self.server.initial_camera.position = tuple(c + size * np.array([1.1, 1.1, 0.8]))

    def update(self, x: ArrayLike, t: float | None = None) -> None:
        """Move the bodies to state x (and the force arrows, and the trail)."""
        with self.server.atomic():
            for body, T in self.scene.poses(x).items():
                h = self._handles.get(body)
                if h is not None:
                    h.position = tuple(T[:3, 3])
                    h.wxyz = tuple(_wxyz(T[:3, :3]))
            if self.scene.arrow_fn is not None:
                a = self.scene.arrows(x)
                if self._arrows is not None:
                    self._arrows.remove()
                    self._arrows = None
                if len(a):
                    self._arrows = self.server.scene.add_arrows(
                        "/forces", points=a.astype(np.float32), colors=_FORCE,
                        shaft_radius=0.05 * self.scene.axes_length,
                        head_radius=0.12 * self.scene.axes_length,
                        head_length=0.25 * self.scene.axes_length)
            if self._trail_on and self.scene.trail_fn is not None:
                self._trail.append(self.scene.trail([x])[0])
                if len(self._trail) >= 2:
                    pts = np.asarray(self._trail, dtype=np.float32)
                    seg = np.stack([pts[:-1], pts[1:]], axis=1)
                    if self._trail_handle is not None:
                        self._trail_handle.remove()
                    self._trail_handle = self.server.scene.add_line_segments(
                        "/trail", points=seg, colors=(40, 40, 40))

    def play(self, trajectory: Trajectory | FastTrajectory, speed: float = 1.0, fps: float = 30.0,
             serializer: Any | None = None,
             max_frames: int | None = None) -> int:
        """Replay a Trajectory at ``speed`` × real time, ``fps`` frames per second (at most
        ``max_frames``); ``serializer``: record into it instead of sleeping. Returns the
        number of frames shown."""
        t = np.asarray(trajectory.t, dtype=float)
        x = np.asarray(trajectory.x, dtype=float)
        if x.ndim != 2 or len(t) == 0:
            raise InputError(f"play needs a trajectory of states (N, nx), got x {x.shape}")
        if speed <= 0 or not np.isfinite(speed):
            raise InputError(f"speed must be positive, got {speed}")
        if fps <= 0 or not np.isfinite(fps):
            raise InputError(f"fps must be positive, got {fps}")
        frames = _frame_indices(t, fps / speed, max_frames)
        self._trail.clear()
        prev = t[frames[0]]
        t_start = time.perf_counter()
        for k in frames:
            if serializer is not None:
                if t[k] > prev:
                    serializer.insert_sleep(float(t[k] - prev) / speed)
            else:
                wait = (t[k] - t[frames[0]]) / speed - (time.perf_counter() - t_start)
                if wait > 0:
                    time.sleep(wait)
            self.update(x[k], t=float(t[k]))
            prev = t[k]
        return len(frames)

    def close(self) -> None:
        with contextlib.redirect_stdout(io.StringIO()):
            self.server.stop()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _frame_indices(t: np.ndarray, fps: float, max_frames: int | None = None) -> list[int]:
    """Indices of the samples nearest to a frame clock of ``fps`` over t (first and last kept)."""
    if len(t) == 1:
        return [0]
    n = int(np.floor((t[-1] - t[0]) * fps)) + 1
    if max_frames is not None:
        n = min(n, max_frames)
    clock = np.linspace(t[0], t[-1], max(n, 2))
    idx = np.unique(np.clip(np.searchsorted(t, clock, side="left"), 0, len(t) - 1))
    return [int(i) for i in idx]


class LiveController:
    """A controller that updates ``viewer`` (every ``every`` calls) before it calls
    ``controller`` (or returns zeros(nu) without one); pace it with ``realtime``."""

    def __init__(self, viewer: Viewer,
                 controller: Callable[[float, FloatArray], ArrayLike] | None = None,
                 nu: int = 0, every: int = 1, realtime: bool = False) -> None:
        self.viewer, self.controller, self.nu = viewer, controller, int(nu)
        self.every, self.realtime = max(1, int(every)), bool(realtime)
        self.rate = getattr(controller, "rate", None)
        self._k = 0
        self._t0 = None

    def reset(self) -> None:
        self._k = 0
        self._t0 = None
        if hasattr(self.controller, "reset"):
            self.controller.reset()

    def __call__(self, t: float, x: np.ndarray) -> np.ndarray:
        if self._k % self.every == 0:
            if self.realtime:
                now = time.perf_counter()
                if self._t0 is None:
                    self._t0 = now - t
                wait = t - (now - self._t0)
                if wait > 0:
                    time.sleep(wait)
            self.viewer.update(x, t=t)
        self._k += 1
        if self.controller is None:
            return np.zeros(self.nu)
        return self.controller(t, x)


# viser's client pops up browser notices (e.g. "Software WebGL rendering detected") over the
# top-left of the page; a replay opened from disk has no one to read them and they cover the
# robot, so the exported page hides Mantine's notification layer.
_HIDE_NOTICES = "<style>.mantine-Notifications-root{display:none !important}</style>"


def _without_notices(html: str) -> str:
    head_end = html.find("</head>")
    return html if head_end < 0 else html[:head_end] + _HIDE_NOTICES + html[head_end:]


def export_html(thing: Viewable, trajectory: Trajectory | FastTrajectory, path: str | os.PathLike,
                fps: float = 25.0,
                max_frames: int = 250, speed: float = 1.0, dark_mode: bool = False) -> Path:
    """Write a self-contained HTML page that replays ``trajectory`` of ``thing`` (a Scene,
    Model, RobotSystem, multicopter or aircraft) in a loop; it opens offline from disk.

    At most ``max_frames`` frames (evenly spaced; ``fps`` when fewer suffice).
    """
    if max_frames < 1:
        raise InputError(f"max_frames must be at least 1, got {max_frames}")
    path = Path(path)
    t = np.asarray(trajectory.t, dtype=float)
    if len(t) == 0:
        raise InputError("export_html needs a trajectory with at least one sample")
    v = Viewer(thing, port=0)
    try:
        v.frame_states(trajectory.x)
        v.update(trajectory.x[0])
        ser = v.server.get_scene_serializer()
        v.play(trajectory, speed=speed, fps=fps, serializer=ser, max_frames=max_frames)
        html = _without_notices(ser.as_html(dark_mode=dark_mode))
    finally:
        v.close()
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(html)
    return path
