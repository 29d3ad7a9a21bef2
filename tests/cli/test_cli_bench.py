"""robodyn bench: agreement with the peers, ratios printed, clear errors."""

from __future__ import annotations

import re

import pytest

from robodyn.cli.main import main


def _rows(out: str) -> list[tuple[str, float, float, float, str]]:
    pat = re.compile(r"^(.+?)\s{2,}(\w+)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)×\s+(yes|NO)$", re.M)
    return [(m[1], float(m[3]), float(m[4]), float(m[5]), m[6]) for m in pat.finditer(out)]


def test_rotations_against_scipy(capsys):
    assert main(["bench", "--quick", "--only", "rotations"]) == 0
    out = capsys.readouterr().out
    rows = _rows(out)
    assert len(rows) == 2
    for _name, ours, peer, ratio, agree in rows:
        assert agree == "yes"
        assert ours > 0 and peer > 0
        assert ratio == pytest.approx(peer / ours, rel=0.02, abs=0.01)   # the printed ratio
    assert "full benchmarks:" in out


def test_dynamics_against_pinocchio_or_skipped(capsys):
    assert main(["bench", "--quick", "--only", "dynamics"]) == 0
    out = capsys.readouterr().out
    try:
        import pinocchio  # noqa: F401
    except ImportError:
        assert "skipped dynamics: pinocchio" in out
        return
    rows = _rows(out)
    assert [r[0] for r in rows] == ["RNEA (Panda)", "CRBA M(q) (Panda)", "ABA (Panda)"]
    assert all(r[4] == "yes" for r in rows)


def test_unknown_group_is_a_one_line_error(capsys):
    assert main(["bench", "--only", "nope"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unknown benchmark 'nope'" in err[0] and "rotations" in err[0]


def test_list(capsys):
    assert main(["bench", "--list"]) == 0
    out = capsys.readouterr().out
    assert {ln.split()[0] for ln in out.splitlines()} == {"rotations", "kinematics", "dynamics"}
