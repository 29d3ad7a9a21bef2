"""`robodyn warmup` and the tour's cold start: compile first (said so, with progress), then
run with timings that exclude compilation."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import robodyn
from robodyn.cli.warmup import cold_chapters

SRC = str(Path(robodyn.__file__).resolve().parents[1])  # the children import these sources

CHAPTER = "fixedwing"  # the cheapest chapter that compiles kernels of its own


def _tour(tmp_path, cache, *extra):
    # NUMBA_DEBUG_CACHE: numba prints "[cache] data saved" to stdout for each kernel the tour
    # process itself compiles (the warm-up children's stdout is their own)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "MPLBACKEND": "Agg", "PYTHONPATH": SRC,
           "NUMBA_DEBUG_CACHE": "1"}
    res = subprocess.run([sys.executable, "-m", "robodyn.cli.main", "tour", "--quick",
                          "--chapter", CHAPTER, "--out", str(tmp_path / "out"), *extra],
                         capture_output=True, text=True, env=env, timeout=900)
    assert res.returncode == 0, res.stderr[-3000:]
    m = re.search(rf"\[{CHAPTER}\] \(([\d.]+) s\)", res.stdout)
    assert m, res.stdout[-2000:]
    return res, float(m.group(1))


def test_cold_tour_compiles_first_and_times_exclude_compilation(tmp_path):
    cache = tmp_path / "cache"
    cold, t_cold = _tour(tmp_path, cache)
    assert "compiling robodyn's kernels once" in cold.stderr
    assert f"compiled the kernels of {CHAPTER!r}" in cold.stderr
    m = re.search(rf"compiled the kernels of {CHAPTER!r} \((\d+) s CPU\)", cold.stderr)
    assert m and int(m.group(1)) >= 1  # it did compile, in the warm-up process
    assert "data saved" not in cold.stdout  # the tour itself compiled nothing: its times
    warm, t_warm = _tour(tmp_path, cache)  # exclude compilation
    assert "compiling" not in warm.stderr and "data saved" not in warm.stdout
    # wall times on a shared 2-core machine vary by tens of percent from run to run; the
    # compilation alone made the cold chapter ≥ 3× slower
    assert t_cold <= 2.0 * t_warm + 1.0, (t_cold, t_warm)


def test_warmup_skips_what_is_compiled_and_names_unknown_chapters(tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"), "PYTHONPATH": SRC}
    run = [sys.executable, "-m", "robodyn.cli.main", "warmup"]
    res = subprocess.run([*run, "--chapter", "spatial"], capture_output=True, text=True,
                         env=env, timeout=600)
    assert res.returncode == 0 and "compiled 1 chapter" in res.stdout, res.stderr[-2000:]
    again = subprocess.run([*run, "--chapter", "spatial"], capture_output=True, text=True,
                           env=env, timeout=600)
    assert again.returncode == 0 and "already compiled" in again.stdout
    bad = subprocess.run([*run, "--chapter", "nosuch"], capture_output=True, text=True,
                         env=env, timeout=600)
    assert bad.returncode != 0 and "nosuch" in bad.stderr and "Traceback" not in bad.stderr


def test_cold_chapters_lists_every_chapter_of_an_empty_cache(tmp_path, monkeypatch):
    from numba.core import config

    monkeypatch.setattr(config, "CACHE_DIR", str(tmp_path))
    from robodyn.cli.tour import CHAPTERS

    assert cold_chapters() == [c.name for c in CHAPTERS]
    with pytest.raises(Exception, match="nosuch"):
        from robodyn.cli.warmup import warm_up

        warm_up(["nosuch"])


def test_compile_clock_counts_a_compilation_once():
    import numba

    from robodyn.cli._clock import compile_clock

    @numba.njit
    def inner(x):
        return x + 1.0

    @numba.njit
    def outer(x):
        return inner(x) * 2.0

    with compile_clock() as c:
        assert outer(1.0) == 4.0
    first = c.seconds
    assert first > 0.0
    with compile_clock() as c:
        outer(2.0)  # compiled already: nothing to count
    assert c.seconds == 0.0
    assert c._depth == 0 and first < 60.0


def test_simulate_prints_rates_without_compilation(tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"), "PYTHONPATH": SRC,
           "MPLBACKEND": "Agg"}
    cmd = [sys.executable, "-m", "robodyn.cli.main", "simulate", "pendulum", "--duration", "1"]
    runs = []
    for _ in range(2):
        res = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
        assert res.returncode == 0, res.stderr[-2000:]
        m = re.search(r"samples, ([\d.]+) s wall \(([\d.]+)× real time(; plus ([\d.]+) s "
                      r"compiling)?", res.stdout)
        assert m, res.stdout
        runs.append((float(m.group(1)), m.group(4)))
    (cold, compiled), (warm, again) = runs
    assert compiled is not None and float(compiled) > 1.0  # the first run compiled, and says so
    assert again is None                                    # the second loaded the cache
    assert cold <= 2.0 * warm + 0.5, (cold, warm)           # its rate is the work's alone
