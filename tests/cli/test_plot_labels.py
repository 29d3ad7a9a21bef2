"""Plots that read on their own (issue 21, finding 5): the checks every saved figure passes.

tests/cli/conftest.py applies :func:`robodyn.viz.plots.label_problems` to every figure a
test here saves, so the tour tests (``test_tour.py`` runs every chapter) and the
``robodyn simulate`` tests check the labels of every plot they write; these tests check
the checker itself and the plots ``robodyn simulate`` writes.
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from matplotlib.figure import Figure

from robodyn.cli.main import main
from robodyn.viz.plots import label_problems, min_span


def _fig(ylabel: str, xlabel: str = "t [s]", title: str = "", title_size: float = 12.0):
    fig = Figure()
    ax = fig.subplots()
    ax.plot([0.0, 1.0], [0.0, 1.0])
    ax.set(xlabel=xlabel, ylabel=ylabel)
    if title:
        ax.set_title(title, fontsize=title_size)
    return fig


@pytest.mark.parametrize("label", ["deg", "m/s", "-", "[J]", "[mm]", "[N]", "", "r1"])
def test_a_unit_alone_or_a_name_alone_is_not_a_label(label):
    assert len(label_problems(_fig(label))) == 1


@pytest.mark.parametrize("label", ["roll φ [deg]", "energy [J]", "‖F_t‖ / F_n [-]",
                                   "tracking error ‖e‖ [mm]", "Im λ [rad/s]"])
def test_quantity_and_unit(label):
    assert label_problems(_fig(label)) == []


def test_time_axis_and_titles():
    assert "no x label" in label_problems(_fig("h [m]", xlabel=""))[0]
    assert "9 pt" in label_problems(_fig("h [m]", title="TECS", title_size=9))[0]
    assert label_problems(_fig("h [m]", title="TECS")) == []


def test_panels_above_a_shared_time_axis_need_no_x_label():
    fig = Figure()
    a0, a1 = fig.subplots(2, 1, sharex=True)
    a0.plot([0, 1], [0, 1])
    a1.plot([0, 1], [1, 0])
    a0.set_ylabel("altitude h [m]")
    a1.set(ylabel="airspeed V [m/s]")
    assert len(label_problems(fig)) == 2          # nobody labels the shared time axis
    a1.set_xlabel("t [s]")
    assert label_problems(fig) == []


def test_a_centimetre_on_a_3d_axis_is_not_drawn_as_a_metre():
    fig = Figure()
    ax = fig.add_subplot(projection="3d")
    s = np.linspace(0, 2 * np.pi, 50)
    ax.plot(np.cos(s), np.sin(s), 1.0 + 0.006 * np.sin(3 * s))   # a 1.2 cm wobble in z
    ax.set(xlabel="x [m]", ylabel="y [m]", zlabel="z [m]")
    problems = label_problems(fig)
    assert len(problems) == 1 and "the z axis spans" in problems[0]
    min_span(ax, 2.0, "z")
    assert label_problems(fig) == []
    lo, hi = ax.get_zlim()
    assert hi - lo == pytest.approx(2.0) and lo < 1.0 < hi


def test_the_hook_refuses_an_unlabeled_figure(tmp_path):
    with pytest.raises(AssertionError, match="needs a quantity and a unit"):
        _fig("deg").savefig(tmp_path / "bad.png")
    assert not (tmp_path / "bad.png").exists()


def test_simulate_plot_names_its_lines(tmp_path, capsys, checked_figures):
    assert main(["simulate", "hexacopter-step", "--duration", "1", "--out", str(tmp_path)]) == 0
    capsys.readouterr()
    assert (tmp_path / "hexacopter-step.png") in checked_figures
    # the labels the checked figure carried: x, y, z (not r1, r2, r3)
    from robodyn.cli.simulate import _hexacopter_step

    res = _hexacopter_step(0.05, 0.005)
    quantity, names, _, unit = res.plot[0]
    assert (quantity, tuple(names), unit) == ("position", ("x", "y", "z"), "m")
