"""Model loading is linear in the number of links (issue 19: 5,000 links took 16–21 s)."""

from __future__ import annotations

import time

import pytest

import robodyn as rd
from robodyn.errors import ModelFileError
from robodyn.model.urdf import _check_acyclic


def _chain(n: int) -> str:
    parts = ['<robot name="chain"><link name="l0"/>']
    for i in range(1, n + 1):
        parts.append(
            f'<link name="l{i}"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" '
            f'izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link><joint name="j{i}" '
            f'type="revolute"><parent link="l{i - 1}"/><child link="l{i}"/>'
            f'<origin xyz="0 0 0.1"/><axis xyz="0 0 1"/></joint>')
    return "".join(parts) + "</robot>"


def test_cycle_check_is_linear_on_a_deep_chain():
    n = 200_000  # quadratic walking would take n²/2 = 2·10¹⁰ steps
    links = [f"l{i}" for i in range(n)]
    parent_of = {f"l{i}": (f"l{i - 1}", None) for i in range(1, n)}
    t = time.perf_counter()
    _check_acyclic(links, parent_of)
    assert time.perf_counter() - t < 5.0


def test_cycle_check_still_finds_cycles():
    parent_of = {"a": ("b", None), "b": ("c", None), "c": ("a", None), "d": ("a", None)}
    with pytest.raises(ModelFileError, match="cycle"):
        _check_acyclic(["d", "a", "b", "c"], parent_of)


def test_builder_duplicate_check_is_linear():
    b = rd.ModelBuilder("chain")
    parent = None
    for i in range(3000):
        b.add_body(f"b{i}", parent, "revolute", axis="z")
        parent = f"b{i}"
    t = time.perf_counter()
    m = b.build()
    assert m.nv == 3000 and time.perf_counter() - t < 30.0


def test_long_urdf_chain_loads_in_linear_time():
    small, big = _chain(250), _chain(2000)
    rd.model.urdf.load_urdf(small)  # warm up
    t_small = min(_timed(small) for _ in range(2))
    t_big = _timed(big)
    # linear: about 8x; the former quadratic parts made it grow with n²
    assert t_big / t_small < 24, (t_small, t_big)


def _timed(text: str) -> float:
    t = time.perf_counter()
    m = rd.model.urdf.load_urdf(text)
    assert m.nv > 0
    return time.perf_counter() - t
