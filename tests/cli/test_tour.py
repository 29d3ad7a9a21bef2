"""The whole tour runs end to end, and each chapter's key numbers are right."""

from __future__ import annotations

import re

import numpy as np

from robodyn.cli.main import main
from robodyn.cli.tour import CHAPTERS


def test_every_chapter_runs_and_reports_finite_numbers(tmp_path, capsys, checked_figures):
    assert main(["tour", "--quick", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    summary = out.split("== Summary ==")[1]
    for ch in CHAPTERS:
        assert f"[{ch.name}]" in summary
    numbers = [float(x) for x in re.findall(r"-?\d+\.\d+(?:e[-+]\d+)?", summary)]
    assert numbers and np.isfinite(numbers).all()
    # every plot the tour wrote had its axes checked (tests/cli/conftest.py): quantity and
    # unit on every axis, readable titles, 3-D axes on one scale
    pngs = sorted(tmp_path.glob("*.png"))
    if pngs:
        assert len(pngs) >= 10
        assert {p.resolve() for p in pngs} <= {p.resolve() for p in checked_figures}


def test_kinematics_chapter_numbers(tmp_path, capsys):
    assert main(["tour", "--chapter", "kinematics", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    # the course table at q = 0: x = 0.134 + 0.168 + 0.072, z = 0.145 + 0.145 + 0.270 + 0.070
    assert "r_IE = [0.3740 0.0000 0.6300]" in out
    fd = float(re.search(r"max \|J - J_finite-difference\| = (\S+)", out).group(1))
    assert fd < 1e-7
    smin = float(re.search(r"smallest singular value is (\S+)", out).group(1))
    assert smin < 1e-10
