"""The viewer's scene without a browser: meshes and transforms against Pinocchio and physics."""

from __future__ import annotations

import numpy as np
import pytest

import robodyn as rd

pytest.importorskip("trimesh", reason="the viz extra (trimesh) is not installed")
from robodyn.viz import aircraft_scene, multicopter_scene, robot_scene


def test_ur5_meshes_sit_where_pinocchio_puts_its_visual_geometries():
    pin = pytest.importorskip("pinocchio", reason="Pinocchio (test extra) is not installed")
    from robodyn.model.robots import example_robot_data_dir

    m = rd.models.ur5()
    scene = robot_scene(m)
    meshes = [s for s in scene.shapes if s.source.endswith((".dae", ".stl", ".obj", ".DAE",
                                                              ".STL"))]
    assert len(meshes) == len(m.visuals) >= 6
    erd = example_robot_data_dir()
    urdf = erd / "robots/ur_description/urdf/ur5_robot.urdf"
    pm = pin.buildModelFromUrdf(str(urdf))
    gm = pin.buildGeomFromUrdf(pm, str(urdf), pin.GeometryType.VISUAL,
                               package_dirs=[str(p) for p in (erd.parents[1], erd.parent, erd)])
    q = np.array([0.3, -1.1, 1.4, -0.6, 0.8, 0.2])
    pd, gd = pm.createData(), gm.createData()
    pin.forwardKinematics(pm, pd, q)
    pin.updateGeometryPlacements(pm, pd, gm, gd)
    ours = {s.source.rsplit("/", 1)[-1]: s for s in meshes}
    poses = scene.poses(np.r_[q, np.zeros(6)])
    checked = 0
    for g, oMg in zip(gm.geometryObjects, gd.oMg):
        s = ours.get(g.meshPath.rsplit("/", 1)[-1])
        if s is None:
            continue
        np.testing.assert_allclose(poses[s.body] @ s.T, oMg.homogeneous, atol=1e-9)
        assert s.vertices.shape[0] > 50 and s.faces.max() < s.vertices.shape[0]
        checked += 1
    assert checked == len(meshes)


def test_simple_shapes_follow_forward_kinematics_of_the_irb120():
    m = rd.models.irb120()
    scene = robot_scene(m)
    assert m.visuals == () and scene.shapes
    q = np.array([0.4, 0.5, -0.3, 0.2, 0.6, -0.1])
    P = scene.poses(np.r_[q, np.zeros(6)])
    # a rod of link k ends at joint k+1's origin: compare with the course's FK of that joint
    for k in range(5):
        rod = next(s for s in scene.shapes if s.name.endswith(f"/link{k + 1}/rod0"))
        ends = rod.world_vertices(P[rod.body])
        j = rd.frame_pose(m, q, f"joint{k + 2}")[:3, 3]
        assert np.min(np.linalg.norm(ends - j, axis=1)) < 0.05
    # the tool: the ee frame's axes node sits at the course's end effector
    np.testing.assert_allclose(P["/irb120_course/frames/ee"][:3, 3],
                               rd.frame_pose(m, q, "ee")[:3, 3], atol=1e-12)


def test_contact_arrow_is_the_wall_force():
    from robodyn.sim.contacts import Plane, SoftContact
    from robodyn.viz.scene import FORCE_SCALE

    m = rd.models.irb120()
    q = np.array([0.0, 0.5, 0.2, 0.0, -0.7, 0.0])
    x_ee = rd.frame_pose(m, q, "ee")[0, 3]
    k = 180000.0
    wall = SoftContact("ee", Plane.wall(x_ee - 10.0 / k), stiffness=k, damping=0.0)
    a = robot_scene(m, contacts=[wall]).arrows(np.r_[q, np.zeros(6)])
    assert a.shape == (1, 2, 3)
    # penetration 10 N / k pushes back with 10 N along −x
    np.testing.assert_allclose((a[0, 1] - a[0, 0]) * FORCE_SCALE, [-10.0, 0, 0], atol=1e-6)


def test_multicopter_rotors_are_at_r_plus_C_r_i():
    from robodyn import rotorcraft as rc
    from robodyn.spatial import euler_to_rotmat, rotmat_to_quat

    hexa = rc.hexacopter()
    s = multicopter_scene(hexa)
    C = euler_to_rotmat([0.3, 0.2, -0.1], "zyx")
    x = np.r_[1.0, 2.0, 3.0, rotmat_to_quat(C), np.zeros(6)]
    P = s.poses(x)
    for i, ri in enumerate(hexa.params.rotor_positions):
        disc = next(sh for sh in s.shapes if sh.name.endswith(f"rotor{i}"))
        centre = disc.world_vertices(P[disc.body]).mean(axis=0)
        axis_off = 0.05 * np.linalg.norm(hexa.params.rotor_positions, axis=1).max()
        disc_centre = ri + np.array([0.0, 0.0, axis_off])
        np.testing.assert_allclose(centre, [1, 2, 3] + C @ disc_centre, atol=1e-9)
    np.testing.assert_allclose(s.trail([x]), [[1.0, 2.0, 3.0]])


def test_aircraft_banked_wing_and_z_up_altitude():
    from robodyn import fixedwing as fw

    ac = fw.techpod()
    s = aircraft_scene(ac)
    phi = 0.3
    x = np.zeros(12)
    x[6], x[11] = phi, -100.0          # roll right 0.3 rad at 100 m altitude (d = −100)
    wing = next(sh for sh in s.shapes if sh.name.endswith("/wing"))
    v = wing.world_vertices(s.poses(x)[wing.body])
    order = np.argsort(v[:, 1])         # z-up world: y points west, the right wing is at −y
    right, left = v[order[:4]].mean(axis=0), v[order[-4:]].mean(axis=0)   # the tips' centres
    # a right roll lowers the right wingtip by about b sin φ relative to the left one
    assert left[2] - right[2] == pytest.approx(ac.span * np.sin(phi), rel=0.05)
    assert v[:, 2].mean() == pytest.approx(100.0, abs=0.5)


def test_bad_state_is_a_clear_error():
    from robodyn import rotorcraft as rc
    from robodyn.errors import InputError

    s = multicopter_scene(rc.hexacopter())
    with pytest.raises(InputError, match="13 entries"):
        s.poses(np.zeros(5))
    with pytest.raises(InputError, match="NaN"):
        s.poses(np.full(13, np.nan))


def test_unreadable_mesh_falls_back_to_simple_shapes_with_a_warning(tmp_path):
    (tmp_path / "junk.stl").write_bytes(b"not a mesh at all")
    urdf = tmp_path / "two.urdf"
    urdf.write_text("""<robot name="two">
  <link name="base"><visual><geometry><box size="0.2 0.2 0.1"/></geometry></visual></link>
  <link name="arm">
    <inertial><mass value="1"/><origin xyz="0 0 0.25"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><geometry><mesh filename="junk.stl"/></geometry></visual>
  </link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>""")
    m = rd.load(urdf)
    with pytest.warns(UserWarning, match="could not be read"):
        s = robot_scene(m)
    assert len(s.skipped) == 1 and "junk.stl" in s.skipped[0]
    kinds = {sh.source for sh in s.shapes}
    assert "box" in kinds and "com" in kinds          # the base's box; the arm's CoM ball
    ball = next(sh for sh in s.shapes if sh.source == "com")
    P = s.poses(np.array([0.7, 0.0]))
    centre = ball.world_vertices(P[ball.body]).mean(axis=0)
    # the CoM 0.25 m along the arm, rotated 0.7 rad about +y
    np.testing.assert_allclose(centre, 0.25 * np.array([np.sin(0.7), 0, np.cos(0.7)]),
                               atol=1e-9)
