"""robodyn simulate: scenarios, files, exit codes, one-line errors."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from robodyn.cli.main import main
from robodyn.sim import Trajectory


def test_list_names_every_scenario(capsys):
    assert main(["simulate", "--list"]) == 0
    out = capsys.readouterr().out
    for name in ("pendulum", "irb120-pd", "irb120-wall", "hexacopter-step", "techpod-loiter"):
        assert re.search(rf"^{name}\s", out, re.M), name


def test_pendulum_period_energy_and_files(capsys, tmp_path):
    pytest.importorskip("matplotlib", reason="matplotlib (plot extra) is not installed")
    from scipy.special import ellipk

    assert main(["simulate", "pendulum", "--duration", "4.5", "--dt", "0.002",
                 "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    period = float(re.search(r"^  period \[s\]\s+([\d.]+)", out, re.M).group(1))
    # large-amplitude period from 1 rad: T = 4 √(L/g) K(sin²(q0/2)), L = 1 m
    assert period == pytest.approx(4 * math.sqrt(1 / 9.81) * ellipk(math.sin(0.5) ** 2),
                                   abs=5e-3)
    tr = Trajectory.load(tmp_path / "pendulum.npz")
    assert tr.t[-1] == pytest.approx(4.5) and tr.x.shape[1] == 2
    E = 0.5 * tr.x[:, 1] ** 2 - 9.81 * np.cos(tr.x[:, 0])      # m = L = 1
    assert np.ptp(E) < 1e-6 * abs(E[0])
    png = (tmp_path / "pendulum.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5000


def test_hexacopter_step_reaches_the_target_and_writes_the_viewer(capsys, tmp_path):
    pytest.importorskip("viser", reason="the viz extra (viser) is not installed")
    assert main(["simulate", "hexacopter-step", "--out", str(tmp_path), "--view"]) == 0
    tr = Trajectory.load(tmp_path / "hexacopter-step.npz")
    assert np.linalg.norm(tr.x[-1, :3] - [1.0, 0.0, 1.5]) < 0.01     # the step's target
    np.testing.assert_allclose(np.linalg.norm(tr.x[:, 3:7], axis=1), 1.0, atol=1e-9)
    html = (tmp_path / "hexacopter-step.html").read_text()
    assert "__VISER_EMBED_DATA__" in html and "viewer:" in capsys.readouterr().out


@pytest.mark.parametrize("argv, needle", [
    (["simulate", "nope"], "unknown scenario 'nope'"),
    (["simulate", "pendulum", "--dt", "-1"], "--dt must be positive"),
    (["simulate", "pendulum", "--duration", "0"], "--duration must be a positive"),
    (["simulate", "pendulum", "--duration", "nan"], "--duration must be a positive"),
    (["simulate", "pendulum", "--dt", "2", "--duration", "1"], "at most the duration"),
    (["simulate"], "name a scenario"),
])
def test_bad_arguments_are_one_line_errors(capsys, argv, needle):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0], err


def test_help_lists_the_new_commands_with_examples(capsys):
    assert main([]) == 0
    out = capsys.readouterr().out
    assert "simulate" in out and "bench" in out
    assert "robodyn simulate pendulum" in out and "robodyn bench --quick" in out
