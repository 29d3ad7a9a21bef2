"""``robodyn tour``: the course's chapters in order, each printing its key numbers.

A chapter is a function ``run(ctx) -> list[(label, value)]``: it prints its
worked examples through ``ctx.echo``, writes any files into ``ctx.out`` and
returns the key numbers that go into the final summary table.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from robodyn.errors import InputError

__all__ = ["CHAPTERS", "Chapter", "Context", "add_parser", "run_tour"]


@dataclass(frozen=True)
class Chapter:
    name: str
    title: str
    module: str  # module under robodyn.cli.tour holding ``run(ctx)``

    def load(self) -> Callable[[Context], list[tuple[str, str]]]:
        return importlib.import_module(f"robodyn.cli.tour.{self.module}").run


@dataclass
class Context:
    out: Path
    quick: bool = False
    lines: list[str] = field(default_factory=list)
    stream: object = sys.stdout

    def echo(self, text: str = "") -> None:
        self.lines.append(text)
        print(text, file=self.stream)


CHAPTERS: tuple[Chapter, ...] = (
    Chapter("spatial", "Rotations, quaternions and transforms (lecture 1-2)", "spatial"),
    Chapter("kinematics", "IRB 120 forward and differential kinematics (exercises 1a, 1b)",
            "kinematics"),
    Chapter("ik", "IRB 120 inverse kinematics and kinematic motion control (exercise 1c)", "ik"),
    Chapter("dynamics", "IRB 120 dynamics by every route, energy (exercise 2a)", "dynamics"),
    Chapter("control", "IRB 120 model-based control: PD+g, inverse dynamics, hybrid force (2b)",
            "control"),
    Chapter("legged", "Legged robots: whole-body control as a hierarchical QP (exercise 3, ANYmal)",
            "legged"),
    Chapter("rotorcraft", "Hexacopter: hover, allocation, cascade, geometric control (exercise 4)",
            "rotorcraft"),
    Chapter("fixedwing", "Techpod fixed-wing UAV: trim, modes, autopilot (exercise 5)",
            "fixedwing"),
)


def _find(name: str) -> Chapter:
    for ch in CHAPTERS:
        if ch.name == name:
            return ch
    names = ", ".join(c.name for c in CHAPTERS)
    raise InputError(f"unknown chapter {name!r}; choose one of: {names}")


def run_tour(chapters: list[str] | None, out: Path, quick: bool = False, stream=None) -> list:
    """Run the chosen chapters (all by default); return [(chapter, [(label, value)])]."""
    from tqdm import tqdm

    stream = stream or sys.stdout
    todo = [_find(n) for n in chapters] if chapters else list(CHAPTERS)
    out.mkdir(parents=True, exist_ok=True)
    ctx = Context(out=out, quick=quick, stream=stream)
    results = []
    bar = tqdm(todo, desc="tour", unit="chapter", file=sys.stderr, disable=None, leave=False)
    for ch in bar:
        bar.set_postfix_str(ch.name)
        ctx.echo(f"\n== {ch.title} ==")
        t0 = time.perf_counter()
        numbers = ch.load()(ctx)
        results.append((ch, numbers, time.perf_counter() - t0))
    ctx.echo("\n== Summary ==")
    width = max([len(lbl) for _, nums, _ in results for lbl, _ in nums] + [10])
    for ch, nums, dt in results:
        ctx.echo(f"[{ch.name}] ({dt:.2f} s)")
        for label, value in nums:
            ctx.echo(f"  {label:<{width}}  {value}")
    ctx.echo(f"\noutput folder: {out}")
    return [(ch.name, nums) for ch, nums, _ in results]


def _cmd(args: argparse.Namespace) -> int:
    if args.list:
        for ch in CHAPTERS:
            print(f"{ch.name:<12} {ch.title}")
        return 0
    for name in args.chapter or ():
        _find(name)
    if not args.no_warmup:
        from robodyn.cli.warmup import announce

        announce(args.chapter)  # compile first, in parallel: timings exclude compilation
    run_tour(args.chapter, Path(args.out), quick=args.quick)
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser(
        "tour",
        help="run the course's exercises chapter by chapter",
        description="The Robot Dynamics course in order; each chapter prints its key numbers.",
    )
    p.add_argument("--chapter", action="append", metavar="NAME", help="run only this chapter")
    p.add_argument("--list", action="store_true", help="list the chapters and exit")
    p.add_argument("--out", default="robodyn-tour", help="output folder (default: robodyn-tour)")
    p.add_argument("--quick", action="store_true", help="shorter simulations")
    p.add_argument("--no-warmup", action="store_true",
                   help="do not compile the kernels first in parallel (they compile on first use)")
    p.set_defaults(func=_cmd)
