"""Entry point of the ``robodyn`` command."""

from __future__ import annotations

import argparse
import os
import re
import sys
from collections.abc import Sequence

from robodyn._version import __version__
from robodyn.errors import RobodynError

EPILOG = """examples:
  robodyn tour                      run every chapter of the course tour
  robodyn tour --list               list the chapters
  robodyn tour --chapter spatial    run one chapter
  robodyn tour --quick --out out/   shorter runs, plots into out/
  robodyn warmup                    compile the tour's kernels once, in parallel
  robodyn info irb120               the tree, joints and masses of a built-in robot
  robodyn info robot.urdf --frames  the same for a URDF or MJCF file
  robodyn fk irb120 --q "0 0.5 -0.3 0 0.2 0"
  robodyn jacobian panda --reference local
  robodyn ik irb120 --xyz "0.45 0.15 0.4" --rpy "0 1.5708 0"
  robodyn trim techpod --airspeed 13 --turn-radius 80
  robodyn modes techpod --airspeed 13
  robodyn simulate --list           the simulation scenarios
  robodyn simulate pendulum --duration 3 --out sim/
  robodyn simulate hexacopter-step --out sim/ --view   also sim/hexacopter-step.html (3D)
  robodyn simulate irb120-wall --serve 8080            replay in a live browser viewer
  robodyn bench --quick             robodyn vs the installed peers, as time ratios
  robodyn bench --only dynamics
"""


def _build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="robodyn",
        description="Robot dynamics for Python: the Robot Dynamics course as software.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--version", action="version", version=f"robodyn {__version__}")
    p.add_argument("--debug", action="store_true", help="show full tracebacks on errors")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")

    from robodyn.cli import bench, info, simulate, tools, tour, warmup

    tour.add_parser(sub)
    warmup.add_parser(sub)
    info.add_parser(sub)
    tools.add_parsers(sub)
    simulate.add_parser(sub)
    bench.add_parser(sub)
    return p


NUMBER_OPTIONS = ("--q", "--xyz", "--rpy")
"""Options whose value is a list of numbers and may start with a minus sign."""

_NUMBERS = re.compile(r"-\.?\d")


def _join_negative_values(argv: Sequence[str]) -> list[str]:
    """``--q -0.3,0,0`` → ``--q=-0.3,0,0``: argparse would take ``-0.3,0,0`` for an option."""
    out = list(argv)
    for i in range(len(out) - 1, 0, -1):
        if out[i - 1] in NUMBER_OPTIONS and _NUMBERS.match(out[i]):
            out[i - 1 : i + 1] = [f"{out[i - 1]}={out[i]}"]
    return out


def _quiet_broken_pipe() -> int:
    """The reader of our output (``| head``) has gone: stop without a traceback."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # so that the exit-time flush cannot fail again
    except (OSError, ValueError, AttributeError):
        pass
    return 141  # 128 + SIGPIPE, as a shell reports a command killed by a broken pipe


def main(argv: Sequence[str] | None = None) -> int:
    try:
        return _main(argv)
    except BrokenPipeError:  # also while argparse prints --help into a closed pipe
        return _quiet_broken_pipe()


def _main(argv: Sequence[str] | None) -> int:
    parser = _build_parser()
    args = parser.parse_args(_join_negative_values(sys.argv[1:] if argv is None else argv))
    if args.command is None:
        parser.print_help()
        sys.stdout.flush()
        return 0
    try:
        code = int(args.func(args) or 0)
        sys.stdout.flush()
        return code
    except RobodynError as exc:
        if args.debug:
            raise
        print(f"robodyn: error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
