"""tests/cli: every figure the tour and ``robodyn simulate`` save has labeled axes.

While a test here runs, ``Figure.savefig`` first asks :func:`robodyn.viz.plots.label_problems`
and fails the test on any answer; the paths it checked are in the ``checked_figures``
fixture (issue 21, finding 5).
"""

from __future__ import annotations

from pathlib import Path

import pytest


@pytest.fixture
def checked_figures() -> list[Path]:
    return []


@pytest.fixture(autouse=True)
def _figures_have_labeled_axes(monkeypatch, checked_figures):
    try:
        from matplotlib.figure import Figure
    except ImportError:
        return
    from robodyn.viz.plots import label_problems

    savefig = Figure.savefig

    def checked_savefig(self, fname, *args, **kwargs):
        problems = label_problems(self)
        assert not problems, f"{fname}: " + "; ".join(problems)
        if isinstance(fname, str | Path):
            checked_figures.append(Path(fname))
        return savefig(self, fname, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", checked_savefig)
