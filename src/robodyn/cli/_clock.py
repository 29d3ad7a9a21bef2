"""How much of a timed stretch numba spent compiling (or loading) kernels.

Rates that the CLI prints should be those of the work, not of a first call's
compilation: :func:`compile_clock` sums the time of numba's outermost ``numba:compile``
events inside its block (a nested compilation counts once; loading a cached kernel
counts too, in milliseconds).

>>> with compile_clock() as c:
...     pass
>>> c.seconds
0.0
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["CompileClock", "compile_clock"]


class CompileClock:
    """Seconds spent inside outermost ``numba:compile`` events (a numba event listener)."""

    def __init__(self) -> None:
        self.seconds = 0.0
        self._depth = 0
        self._t0 = 0.0

    def on_start(self, event) -> None:
        if self._depth == 0:
            self._t0 = time.perf_counter()
        self._depth += 1

    def on_end(self, event) -> None:
        self._depth -= 1
        if self._depth == 0:
            self.seconds += time.perf_counter() - self._t0


@contextmanager
def compile_clock() -> Iterator[CompileClock]:
    """Measure the compile time of the block: ``with compile_clock() as c: …; c.seconds``."""
    clock = CompileClock()
    try:
        from numba.core import event
    except ImportError:  # pragma: no cover - numba is a dependency
        yield clock
        return
    listener = type("_Listener", (event.Listener,), {
        "on_start": lambda self, ev: clock.on_start(ev),
        "on_end": lambda self, ev: clock.on_end(ev)})()
    with event.install_listener("numba:compile", listener):
        yield clock
