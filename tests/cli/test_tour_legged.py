"""The legged chapter of ``robodyn tour``: exercise 3 and ANYmal via the CLI, physical numbers."""

from __future__ import annotations

from _tour_helpers import summary_rows

from robodyn.cli.main import main
from robodyn.cli.tour import CHAPTERS


def test_legged_chapter_follows_arm_control():
    names = [c.name for c in CHAPTERS]
    assert names.index("legged") == names.index("control") + 1


def test_tour_legged_numbers(tmp_path, capsys):
    assert main(["tour", "--chapter", "legged", "--quick", "--out", str(tmp_path)]) == 0
    rows = {k: float(v) for k, v in summary_rows(capsys.readouterr().out).items()}
    assert rows["ex3 circle base error max [mm]"] < 3.0
    assert rows["ex3 circle hand error max [mm]"] < 3.0
    assert rows["ex3 cone margin min [N]"] > -1e-3
    assert abs(rows["ex3 wall force [N]"] - 0.7) < 0.035           # within 5 %
    assert rows["ANYmal circle base error max [mm]"] < 10.0
    assert rows["ANYmal cone margin min [N]"] > -1e-3
    assert 0.0 < rows["ANYmal torque ratio max"] <= 1.0
    assert rows["ANYmal foot slip max [m/s]"] < 1e-3
    for png in ("legged_exercise3.png", "legged_anymal.png"):
        p = tmp_path / png
        assert not p.exists() or p.stat().st_size > 1000
    try:
        import robodyn.viz  # noqa: F401
    except ImportError:
        return
    import base64
    import re

    import zstandard

    for page, body in (("legged_exercise3.html", b"hand_link"),
                       ("legged_anymal.html", b"LF_SHANK")):
        html = (tmp_path / page).read_text()                     # 3D replays that open offline
        m = re.search(r'__VISER_EMBED_DATA__="([^"]+)"', html)
        raw = base64.b64decode(m.group(1))
        assert body in zstandard.ZstdDecompressor().decompressobj().decompress(raw[8:])


def test_tour_replays_are_skipped_without_the_viewer(tmp_path, monkeypatch):
    """The README's install has no viz extra: the tour must run on without viser."""
    import importlib.util

    from robodyn.cli.tour import Context
    from robodyn.cli.tour._animate import animate

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "viser" else real(name, *a))
    assert animate(Context(out=tmp_path), object(), None, "x.html") is None
    assert not (tmp_path / "x.html").exists()


def test_legged_chapter_without_example_robot_data(tmp_path, capsys, monkeypatch):
    """Without example-robot-data the chapter still runs exercise 3 and says how to get ANYmal."""
    import robodyn.model.robots as robots
    from robodyn.errors import ModelFileError

    def missing():
        raise ModelFileError("example-robot-data is not installed")

    monkeypatch.setattr(robots, "anymal_c", missing)
    assert main(["tour", "--chapter", "legged", "--quick", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "skipped: example-robot-data is not installed" in out and "robodyn[robots]" in out
    assert "ex3 wall force [N]" in summary_rows(out)
