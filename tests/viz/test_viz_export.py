"""The exported page: self-contained, the scene's meshes and poses inside; and in Chromium."""

from __future__ import annotations

import re
import shutil

import numpy as np
import pytest

import robodyn as rd
from robodyn.sim import Trajectory

pytest.importorskip("viser", reason="the viz extra (viser) is not installed")
from _viz_helpers import embedded_payload, screenshot

from robodyn.viz import Viewer, export_html, robot_scene


def _still(model, q):
    return Trajectory([0.0], np.r_[q, np.zeros(model.nv)][None], np.zeros((1, 1)))


def test_export_is_self_contained_and_holds_every_shape(tmp_path):
    m = rd.models.irb120()
    q = np.array([0.4, 0.5, -0.3, 0.2, 0.6, -0.1])
    path = export_html(m, _still(m, q), tmp_path / "irb.html")
    html = path.read_text()
    assert "<script src=" not in html and "<link rel=\"stylesheet\" href=" not in html
    # nothing fetched from the network: no URL but the SVG namespace
    assert re.findall(r"https?://(?!www\.w3\.org/)[\w.-]+", html) == []
    payload = embedded_payload(html)
    for s in robot_scene(m).shapes:
        assert s.name.encode() in payload, s.name


def test_viewer_state_matches_forward_kinematics():
    m = rd.models.irb120()
    q = np.array([0.4, 0.5, -0.3, 0.2, 0.6, -0.1])
    with Viewer(m, port=0) as v:
        v.update(np.r_[q, np.zeros(6)])
        for k in range(1, 7):
            h = v._handles[f"/irb120_course/link{k}"]
            np.testing.assert_allclose(h.position, rd.frame_pose(m, q, f"link{k}")[:3, 3],
                                       atol=1e-6)
            R = rd.spatial.quat_to_rotmat(np.asarray(h.wxyz))
            np.testing.assert_allclose(R, rd.frame_pose(m, q, f"link{k}")[:3, :3], atol=1e-6)


def _chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.mark.skipif(_chromium() is None, reason="no chromium on this machine (.ci/run installs "
                                                "Debian's chromium when apt-get works)")
def test_robot_is_rendered_in_headless_chromium(tmp_path):
    from dataclasses import replace

    from PIL import Image

    m = rd.models.irb120()
    q = np.array([0.0, 0.4, -0.2, 0.0, 0.5, 0.0])
    # no frame axes: only the robot's rods and balls carry these colours
    scene = robot_scene(m, frames=[])
    pages = {name: export_html(sc, _still(m, q), tmp_path / f"{name}.html")
             for name, sc in (("robot", scene), ("empty", replace(scene, shapes=[])))}

    def shoot(name, budget):
        out = tmp_path / f"{name}-{budget}.png"
        assert screenshot(_chromium(), pages[name], out, tmp_path / f"profile-{name}",
                          budgets=(budget, 2 * budget)), \
            f"chromium wrote no screenshot of the {name} page"
        return np.asarray(Image.open(out).convert("RGB")).astype(int)

    # a busy machine may not have drawn the scene within a short virtual-time budget: the
    # pages are shot again with longer budgets until the robot's colours show
    for budget in (2500, 10000, 30000):
        img, empty = shoot("robot", budget), shoot("empty", budget)
        assert img.shape == empty.shape
        # the robot is what the two pages differ in, wherever a browser notice or the grid falls
        drawn = np.abs(img - empty).max(axis=-1) > 40
        r, g, b = img[..., 0], img[..., 1], img[..., 2]
        orange = drawn & (r > 180) & (g > 70) & (g < 170) & (b < 110)  # the rods (235, 120, 40)
        blue = drawn & (b > 150) & (r < 120) & (b - r > 60)            # the balls (60, 110, 200)
        if orange.sum() > 200 and blue.sum() > 300:
            break
    assert orange.sum() > 200, f"only {orange.sum()} rod-coloured pixels drawn"
    assert blue.sum() > 300, f"only {blue.sum()} ball-coloured pixels drawn"
    # the robot sits where the camera looks: most of it in the central half of the picture
    h, w = drawn.shape
    ys, xs = np.nonzero(orange | blue)
    centred = (ys > h // 8) & (ys < 7 * h // 8) & (xs > w // 8) & (xs < 7 * w // 8)
    assert centred.mean() > 0.9, f"only {centred.mean():.0%} of the robot's pixels near the centre"
    # the empty page holds none of the robot's colours anywhere
    er, eg, eb = empty[..., 0], empty[..., 1], empty[..., 2]
    assert ((er > 180) & (eg > 70) & (eg < 170) & (eb < 110)).sum() < 20


def test_live_controller_moves_the_viewer_during_a_simulation():
    from robodyn.sim import JointPD, RobotSystem, simulate
    from robodyn.viz import LiveController

    m = rd.models.pendulum()
    seen = []
    with Viewer(m, port=0) as v:
        system = RobotSystem(m)
        inner = JointPD(system, kp=20.0, kd=4.0, q_des=[0.5])
        live = LiveController(v, inner, every=10)
        orig = v.update
        v.update = lambda x, t=None: (seen.append(float(t)), orig(x, t))[1]
        tr = simulate(system, [0.0, 0.0], 0.5, 1e-3, controller=live, progress=False)
        h = v._handles["/pendulum/rod"]
        # the viewer shows the last state it was sent: the hinge angle about +y
        R = rd.spatial.quat_to_rotmat(np.asarray(h.wxyz))
        q_shown = np.arctan2(R[0, 2], R[0, 0])
    assert len(seen) >= 40 and seen == sorted(seen)
    assert abs(q_shown - tr.x[-1, 0]) < 0.05          # within the last 10 steps' motion
    assert abs(tr.x[-1, 0]) > 0.1                       # and the PD did drive the pendulum
