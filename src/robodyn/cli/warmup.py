"""``robodyn warmup``: compile the kernels that the tour uses, once, in parallel processes.

robodyn's kernels are compiled by numba on their first call and cached on disk
(``robodyn._numba_cache``). From an empty cache the tour would wait minutes on
single steps; the warm-up instead runs each tour chapter once, quickly and
silently, in its own process (as many at a time as there are cores), so that
the kernels compile side by side and the tour's own timings exclude compilation.

A chapter that has been warmed up for the current sources leaves a marker in
the cache directory; ``robodyn warmup`` and the tour skip it next time. Any
edit of a compiled module (or a new version) makes the markers stale.
"""

from __future__ import annotations

import argparse
import hashlib
import io
import os
import sys
import tempfile
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

__all__ = ["add_parser", "cold_chapters", "warm_up"]

# CPU seconds each chapter's first run compiled for, measured from an empty cache on
# the 2-core CI machine (used only to say "about N s" before warming up)
COLD_CPU_S = {"spatial": 10, "kinematics": 50, "ik": 25, "dynamics": 120, "control": 40,
              "legged": 60, "rotorcraft": 35, "fixedwing": 15}


def _sources_stamp() -> str:
    """Hash of every robodyn module with compiled code (and the version)."""
    from robodyn import _numba_cache

    root = _numba_cache.PACKAGE_DIR
    digest = hashlib.sha256(_numba_cache._version().encode())
    for f in sorted(root.rglob("*.py")):
        data = f.read_bytes()
        if b"numba" in data:
            digest.update(str(f.relative_to(root)).encode())
            digest.update(hashlib.sha256(data).digest())
    return digest.hexdigest()[:16]


def _marker_dir() -> Path:
    from robodyn import _numba_cache

    return _numba_cache.cache_root() / f"robodyn-{_numba_cache._version()}" / "warmup"


def _marker(chapter: str, stamp: str) -> Path:
    return _marker_dir() / f"{chapter}-{stamp}.done"


def cold_chapters(chapters: Sequence[str] | None = None) -> list[str]:
    """The chapters (all by default) not yet warmed up for the current sources."""
    import numba  # noqa: F401  (the cache root may come from numba's config)

    from robodyn.cli.tour import CHAPTERS

    names = list(chapters) if chapters else [c.name for c in CHAPTERS]
    stamp = _sources_stamp()
    return [n for n in names if not _marker(n, stamp).is_file()]


def _warm_one(chapter: str) -> tuple[str, float, str]:
    """Run one chapter quickly into a temporary folder, output discarded (in a child)."""
    import contextlib

    os.environ.setdefault("MPLBACKEND", "Agg")
    t0 = time.process_time()
    from robodyn.cli.tour import run_tour

    sink = io.StringIO()
    with tempfile.TemporaryDirectory(prefix="robodyn-warmup-") as tmp, \
            contextlib.redirect_stderr(io.StringIO()), contextlib.redirect_stdout(sink):
        run_tour([chapter], Path(tmp), quick=True, stream=sink)
    return chapter, time.process_time() - t0, _sources_stamp()


def warm_up(chapters: Sequence[str] | None = None, jobs: int | None = None,
            force: bool = False, stream=None) -> list[tuple[str, float]]:
    """Compile what the chosen tour chapters use, in ``jobs`` processes (default: the cores).

    Returns ``[(chapter, CPU seconds)]`` of the chapters it ran; prints progress (a bar
    naming each chapter as it finishes) to ``stream`` (stderr by default).
    """
    import multiprocessing as mp

    from tqdm import tqdm

    from robodyn.cli.tour import CHAPTERS, _find

    stream = stream or sys.stderr
    for n in chapters or ():
        _find(n)  # an unknown name fails here, not in a child process
    if force:
        todo = list(chapters) if chapters else [c.name for c in CHAPTERS]
    else:
        todo = cold_chapters(chapters)
    if not todo:
        return []
    # longest first, so the slow chapters do not start last
    todo.sort(key=lambda n: -COLD_CPU_S.get(n, 30))
    jobs = max(1, min(jobs or os.cpu_count() or 1, len(todo)))
    done: list[tuple[str, float]] = []
    _marker_dir().mkdir(parents=True, exist_ok=True)
    bar = tqdm(total=len(todo), desc="compiling", unit="chapter", file=stream, leave=False,
               disable=None)
    ctx = mp.get_context("spawn")  # fresh interpreters: nothing compiled is inherited
    with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx) as pool:
        futures = {pool.submit(_warm_one, n): n for n in todo}
        bar.set_postfix_str(", ".join(todo[:jobs]))
        for fut in as_completed(futures):
            name, cpu, stamp = fut.result()
            _marker(name, stamp).touch()
            done.append((name, cpu))
            bar.update(1)
            waiting = [n for f, n in futures.items() if not f.done()]
            bar.set_postfix_str(", ".join(waiting[:jobs]) or name)
            print(f"  compiled the kernels of {name!r} ({cpu:.0f} s CPU)", file=stream)
    bar.close()
    return done


def announce(chapters: Sequence[str] | None, stream=None) -> list[str]:
    """Before a tour: warm up the cold chapters, saying so; returns the chapters it warmed."""
    stream = stream or sys.stderr
    cold = cold_chapters(chapters)
    if not cold:
        return []
    jobs = max(1, min(os.cpu_count() or 1, len(cold)))
    est = sum(COLD_CPU_S.get(n, 30) for n in cold) / jobs
    print(f"compiling robodyn's kernels once (about {est:.0f} s on {jobs} "
          f"core{'s' if jobs > 1 else ''}; cached for later runs): {', '.join(cold)}",
          file=stream, flush=True)
    t0 = time.perf_counter()
    warm_up(cold, stream=stream)
    print(f"compiled in {time.perf_counter() - t0:.0f} s", file=stream, flush=True)
    return cold


def _cmd(args: argparse.Namespace) -> int:
    t0 = time.perf_counter()
    done = warm_up(args.chapter, jobs=args.jobs, force=args.force)
    if not done:
        print("robodyn's kernels are already compiled for these sources "
              "(--force compiles again)")
        return 0
    cpu = sum(c for _, c in done)
    print(f"compiled {len(done)} chapter(s) in {time.perf_counter() - t0:.0f} s wall, "
          f"{cpu:.0f} s CPU")
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser(
        "warmup",
        help="compile the tour's kernels once, in parallel (the tour does it when needed)",
        description="Compile the kernels that robodyn tour uses, one chapter per process, "
                    "and cache them for later runs.",
    )
    p.add_argument("--chapter", action="append", metavar="NAME",
                   help="only this tour chapter (repeatable)")
    p.add_argument("--jobs", type=int, default=None, help="processes (default: the cores)")
    p.add_argument("--force", action="store_true", help="run even if already warmed up")
    p.set_defaults(func=_cmd)
