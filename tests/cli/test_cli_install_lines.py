"""Install lines that match what they promise (issue 21, finding 2)."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from robodyn.cli.main import main

ROOT = Path(__file__).resolve().parents[2]


def _extras(line: str) -> set[str]:
    m = re.search(r'pip install "?\.\[([\w,]+)\]"?', line)
    assert m, line
    return set(m[1].split(","))


def test_getting_started_installs_what_the_readme_installs():
    readme = (ROOT / "README.md").read_text()
    block = readme.split("<!-- commands -->")[1].split("<!-- /commands -->")[0]
    first_readme = next(ln for ln in block.splitlines() if "pip install" in ln)
    gs = (ROOT / "docs" / "getting-started.md").read_text()
    first_gs = next(ln for ln in gs.splitlines() if "pip install" in ln)
    assert _extras(first_gs) == _extras(first_readme)


def test_every_page_that_shows_mujoco_plant_names_the_mjcf_extra():
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")),
             ROOT / "src" / "robodyn" / "sim" / "mujoco_plant.py"]
    shown = [p for p in pages if "MujocoPlant" in p.read_text()]
    assert len(shown) >= 3
    for p in shown:
        assert "[mjcf]" in p.read_text(), f"{p.relative_to(ROOT)} shows MujocoPlant, not [mjcf]"


def test_every_extra_named_in_getting_started_exists():
    import tomllib

    extras = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
                 ["optional-dependencies"])
    gs = (ROOT / "docs" / "getting-started.md").read_text()
    named = set(re.findall(r"`\[(\w+)\]`", gs))
    for line in gs.splitlines():
        if "pip install" in line:
            named |= _extras(line)
    assert named and named <= extras, named - extras


@pytest.mark.parametrize("option", [["--view"], ["--serve", "8123"]])
def test_view_without_viser_fails_before_simulating(monkeypatch, capsys, tmp_path, option):
    monkeypatch.setitem(sys.modules, "viser", None)       # as if viser were not installed
    monkeypatch.chdir(tmp_path)
    assert main(["simulate", "pendulum", "--out", "sim", *option]) == 2
    cap = capsys.readouterr()
    assert "pip install 'robodyn[viz]'" in cap.err and option[0] in cap.err
    assert cap.out == ""                                   # not even the scenario's header
    assert list(tmp_path.iterdir()) == []                  # nothing simulated, nothing written


def test_run_scenario_with_view_checks_for_viser_first(monkeypatch, tmp_path):
    from robodyn.cli.simulate import run_scenario
    from robodyn.errors import InputError

    monkeypatch.setitem(sys.modules, "viser", None)
    lines: list[str] = []
    with pytest.raises(InputError, match=r"robodyn\[viz\]"):
        run_scenario("pendulum", out=tmp_path, view=True, echo=lines.append)
    assert lines == [] and list(tmp_path.iterdir()) == []


def test_default_output_folders_are_git_ignored():
    from robodyn.cli import simulate, tour

    git = shutil.which("git")
    if git is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    import argparse

    sub = argparse.ArgumentParser().add_subparsers()
    tour.add_parser(sub)
    tour_out = sub.choices["tour"].get_default("out")
    readme = (ROOT / "README.md").read_text() + (ROOT / "docs" / "getting-started.md").read_text()
    shown = set(re.findall(r"--out (\w[\w-]*)/", readme))
    assert {"sim", "out"} <= shown
    for folder in {tour_out, simulate.DEFAULT_VIEW_OUT, *shown}:
        r = subprocess.run([git, "check-ignore", "-q", f"{folder}/x.npz"], cwd=ROOT)
        assert r.returncode == 0, f"{folder}/ is not git-ignored"
    # the package's own sim/ folder stays tracked
    r = subprocess.run([git, "check-ignore", "-q", "src/robodyn/sim/loop.py"], cwd=ROOT)
    assert r.returncode == 1
