"""URDF inertias and limits that are impossible or overflow (issue 19, findings 11–13)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import robodyn as rd
from robodyn.errors import ModelError, ModelFileError, ModelWarning
from robodyn.model.urdf import load_urdf


def _urdf(inertia: str = 'ixx="0.1" iyy="0.1" izz="0.1"', mass: str = "1",
          limit: str = 'lower="-1" upper="1" effort="10" velocity="2"') -> str:
    return f"""<robot name="r">
  <link name="base"/>
  <link name="arm"><inertial><mass value="{mass}"/>
    <inertia {inertia} ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit {limit}/></joint>
</robot>"""


def test_triangle_inequality_violation_warns_naming_the_link():
    with pytest.warns(ModelWarning, match=r"'arm'.*triangle"):
        m = load_urdf(_urdf('ixx="1" iyy="1" izz="5"'))
    assert m.nv == 1  # loaded anyway


def test_triangle_inequality_violation_refused_when_strict():
    with pytest.raises(ModelFileError, match=r"'arm'.*triangle"):
        load_urdf(_urdf('ixx="1" iyy="1" izz="5"'), strict=True)


def test_triangle_inequality_through_rd_load(tmp_path):
    p = tmp_path / "bad.urdf"
    p.write_text(_urdf('ixx="1" iyy="1" izz="5"'))
    with pytest.raises(ModelFileError, match="triangle"):
        rd.load(p, strict=True)
    with pytest.warns(ModelWarning):
        rd.load(p)


def test_physical_and_rank_deficient_inertias_load_silently():
    for inertia in ('ixx="0.1" iyy="0.2" izz="0.3"', 'ixx="1" iyy="1" izz="2"',
                    'ixx="0" iyy="0" izz="0"'):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            load_urdf(_urdf(inertia), strict=True)


@pytest.mark.parametrize("mass", ["-1", "nan", "inf", "1e308", "heavy"])
def test_bad_masses_refused(mass):
    with pytest.raises(ModelFileError, match="arm"):
        load_urdf(_urdf(mass=mass))


def test_non_psd_inertia_refused():
    with pytest.raises(ModelFileError, match="positive semi-definite"):
        load_urdf(_urdf('ixx="-1" iyy="1" izz="1"'))


@pytest.mark.parametrize("inertia", ['ixx="1e308" iyy="1e308" izz="1e308"',
                                     'ixx="1" iyy="1" izz="1e308"'])
def test_overflowing_inertias_refused(inertia):
    with pytest.raises(ModelFileError, match="at most"):
        load_urdf(_urdf(inertia))


def test_inertia_class_scales_before_eigenvalues():
    big = rd.Inertia(1.0, np.zeros(3), np.diag([1e29, 1e29, 1e29]))
    assert np.isfinite(big.inertia).all() and big.is_physical()
    assert not rd.Inertia(1.0, np.zeros(3), np.diag([1.0, 1.0, 5.0])).is_physical()
    with pytest.raises(ModelError):
        rd.Inertia(1.0, np.zeros(3), np.diag([1e308, 1e308, 1e308]))
    with pytest.raises(ModelError):
        rd.Inertia(1.0, [np.nan, 0, 0], np.eye(3))


@pytest.mark.parametrize("limit, what", [
    ('lower="-1" upper="1" effort="10" velocity="-2"', "velocity"),
    ('lower="-1" upper="1" effort="-10" velocity="2"', "effort"),
])
def test_negative_limits_refused(limit, what):
    with pytest.raises(ModelFileError, match=f"negative {what}"):
        load_urdf(_urdf(limit=limit))


def test_negative_limits_refused_by_the_builder():
    b = rd.ModelBuilder("b")
    with pytest.raises(ModelError, match="effort"):
        b.add_body("l", joint="revolute", axis="z", effort=-1.0)


def test_anymal_c_keeps_loading():
    try:
        path = rd.models.example_robot_data_dir() / \
            "robots/anymal_c_simple_description/urdf/anymal.urdf"
    except ModelFileError:
        pytest.skip("example-robot-data is not installed")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = rd.models.anymal_c()  # built-in: known camera inertias, no warning
    assert m.nv == 18
    with pytest.warns(ModelWarning, match="depth_camera_front_camera"):
        m2 = rd.load(path, floating_base=True)
    assert m2.nv == 18
    assert np.isclose(sum(b.inertia.mass for b in m2.bodies),
                      sum(b.inertia.mass for b in m.bodies))


def test_mjcf_triangle_violation_is_refused_and_strict_is_accepted():
    pytest.importorskip("mujoco")
    from robodyn.model.mjcf import load_mjcf

    xml = ('<mujoco><worldbody><body name="a"><joint name="j" type="hinge"/>'
           '<inertial pos="0 0 0" mass="1" diaginertia="{}"/></body></worldbody></mujoco>')
    with pytest.raises(ModelFileError, match="A \\+ B >= C"):
        load_mjcf(xml.format("1 1 5"), strict=True)
    with pytest.raises(ModelFileError):
        load_mjcf(xml.format("1 1 5"))
    assert load_mjcf(xml.format("1 1 1.5"), strict=True).nv == 1
