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
    from PIL import Image

    m = rd.models.irb120()
    q = np.array([0.0, 0.4, -0.2, 0.0, 0.5, 0.0])
    # no frame axes: only the robot's rods and balls carry these colours (checked: the same
    # page with the shapes removed has 0 such pixels; with them ~380 orange, ~750 blue)
    page = export_html(robot_scene(m, frames=[]), _still(m, q), tmp_path / "irb.html")
    shot = tmp_path / "shot.png"
    assert screenshot(_chromium(), page, shot, tmp_path / "profile"), \
        "chromium wrote no screenshot (two tries, 60 s each)"
    img = np.asarray(Image.open(shot).convert("RGB")).astype(int)
    h, w, _ = img.shape
    centre = img[h // 4: 3 * h // 4, w // 4: 3 * w // 4]       # the camera looks at the robot
    r, g, b = centre[..., 0], centre[..., 1], centre[..., 2]
    orange = (r > 180) & (g > 70) & (g < 170) & (b < 110)       # the rods (235, 120, 40)
    blue = (b > 150) & (r < 120) & (b - r > 60)                 # the CoM balls (60, 110, 200)
    assert orange.sum() > 200, f"only {orange.sum()} rod-coloured pixels near the centre"
    assert blue.sum() > 300, f"only {blue.sum()} ball-coloured pixels near the centre"
    # the background stays background: the corners hold none of the robot's colours
    corner = img[-h // 6:, :w // 6]
    assert ((corner[..., 0] > 180) & (corner[..., 2] < 110)).sum() == 0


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
