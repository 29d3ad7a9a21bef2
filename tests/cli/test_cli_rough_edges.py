"""The CLI's rough edges of issue 21 (finding 4), each run as a user would type it."""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from robodyn.cli.main import main

SRC = Path(__file__).resolve().parents[2] / "src"


def test_bad_rpy_is_a_one_line_error_not_a_traceback(capsys):
    assert main(["ik", "irb120", "--xyz", "0.4 0.1 0.5", "--rpy", "0 x 0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "Traceback" not in err[0]
    assert "--rpy" in err[0] and "'0 x 0'" in err[0]


def test_wrong_count_names_the_option(capsys):
    assert main(["ik", "irb120", "--xyz", "0.4 0.1"]) == 2
    err = capsys.readouterr().err
    assert "--xyz needs 3 numbers, got 2" in err


def test_comma_form_with_a_leading_minus(capsys):
    # the comma form the help offers, starting with a minus sign
    assert main(["fk", "irb120", "--q", "-0.3,0,0,0,0,0"]) == 0
    out = capsys.readouterr().out
    assert main(["fk", "irb120", "--q=-0.3 0 0 0 0 0"]) == 0
    assert capsys.readouterr().out == out
    # joint 1 turns about z: the tool point at x = 0.374 m at zero turns by −0.3 rad
    pos = [float(x) for x in re.findall(r"-?\d+\.\d*", out.split("position [m]:")[1])[:3]]
    assert pos == pytest.approx([0.374 * math.cos(-0.3), 0.374 * math.sin(-0.3), 0.63],
                                abs=1e-6)
    assert main(["ik", "irb120", "--xyz", "0.4,-0.1,0.5", "--rpy", "-0.1,1.5,0"]) in (0, 1)
    assert "success:" in capsys.readouterr().out


def test_unknown_frame_lists_every_frame_and_ee_first(capsys):
    import robodyn as rd

    assert main(["fk", "panda", "--frame", "tool"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1                    # still a one-line error
    assert "…" not in err and "..." not in err
    assert "operational frames: ee;" in err
    for name in rd.models.panda().frame_names:
        assert name in err


def test_bench_unknown_group_errors_before_the_header(capsys):
    assert main(["bench", "--only", "nosuch"]) == 2
    cap = capsys.readouterr()
    assert cap.out == ""
    assert "unknown benchmark 'nosuch'" in cap.err and "rotations" in cap.err


def test_trim_says_inputs_are_normalized_and_which_way_it_turns(capsys):
    import robodyn as rd

    assert main(["trim", "techpod", "--airspeed", "13", "--turn-radius", "80"]) == 0
    out = capsys.readouterr().out
    assert "turning right" in out and "clockwise seen from above" in out
    assert "normalized" in out
    # the printed elevator deflection is the normalized input times the maximum deflection
    ac = rd.fixedwing.techpod()
    e = re.search(r"elevator\s+(-?\d+\.\d+)\s+=\s+(-?\d+\.\d+)° deflection", out)
    assert e is not None
    assert float(e[2]) == pytest.approx(math.degrees(float(e[1]) * ac.max_deflection[1]),
                                        abs=2e-4)
    assert main(["trim", "techpod", "--airspeed", "13", "--turn-radius", "-80"]) == 0
    out = capsys.readouterr().out
    assert "turning left" in out and "counter-clockwise" in out
    phi = float(re.search(r"φ = (-?\d+\.\d+)°", out)[1])
    assert phi < 0  # a left turn banks left


class _ClosedPipe:
    """A stdout whose reader has gone (``robodyn info panda | head -3``)."""

    def write(self, s: str) -> int:
        raise BrokenPipeError(32, "Broken pipe")

    def flush(self) -> None:
        raise BrokenPipeError(32, "Broken pipe")

    def fileno(self) -> int:
        raise OSError("no file descriptor")


def test_broken_pipe_in_process(monkeypatch):
    monkeypatch.setattr(sys, "stdout", _ClosedPipe())
    assert main(["info", "irb120"]) == 141
    assert main([]) == 141                                   # the help text, too


def test_broken_pipe_as_a_command():
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    p = subprocess.Popen([sys.executable, "-m", "robodyn.cli.main", "info", "irb120", "--frames"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    p.stdout.close()  # the reader leaves before the first line is written
    err = p.stderr.read().decode()
    p.wait(timeout=120)
    assert "Traceback" not in err and "BrokenPipeError" not in err, err
    assert p.returncode == 141


def test_number_lists_are_parsed_as_numbers():
    from robodyn.cli.tools import _numbers

    np.testing.assert_array_equal(_numbers("-1,2 3", "--x", 3), [-1.0, 2.0, 3.0])
