"""The documentation site builds without a warning (mkdocs --strict)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_mkdocs_build_strict(tmp_path):
    pytest.importorskip("mkdocs", reason="mkdocs (docs/test extra) is not installed")
    pytest.importorskip("material", reason="mkdocs-material (docs/test extra) is not installed")
    pytest.importorskip("mkdocstrings_handlers.python",
                        reason="mkdocstrings-python (docs/test extra) is not installed")
    if not (ROOT / "mkdocs.yml").is_file():
        pytest.skip("no mkdocs.yml: not a source checkout")
    site = tmp_path / "site"
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    r = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "-q",
                        "-f", str(ROOT / "mkdocs.yml"), "-d", str(site)],
                       capture_output=True, text=True, cwd=ROOT, env=env, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert "WARNING" not in r.stderr
    # every chapter of the nav and the API reference became a page
    for page in ("getting-started", "conventions", "kinematics", "dynamics", "rotorcraft",
                 "fixedwing", "viewer", "benchmarks", "api/dynamics", "api/viz"):
        assert (site / page / "index.html").is_file(), page
    api = (site / "api" / "dynamics" / "index.html").read_text()
    assert "rnea" in api and "aba" in api          # generated from the docstrings
    shutil.rmtree(site)
