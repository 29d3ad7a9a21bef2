"""Models shared by the bad-input and fuzz tests."""

from __future__ import annotations

import pytest

import robodyn as rd


@pytest.fixture(scope="module")
def irb():
    return rd.models.irb120()


@pytest.fixture(scope="module")
def floating():
    b = rd.ModelBuilder("box")
    b.add_body("base", joint="free", inertia=rd.Inertia.cuboid(2.0, (0.3, 0.2, 0.1)))
    b.add_body("arm", parent="base", joint="revolute", axis="y", xyz=(0.2, 0, 0),
               inertia=rd.Inertia.from_diag(0.5, com=(0.1, 0, 0), diag=(1e-3, 1e-3, 1e-3)))
    return b.build()
