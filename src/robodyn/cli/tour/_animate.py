"""3D animations for the tour: a self-contained HTML replay when the viewer is installed."""

from __future__ import annotations

import importlib.util


def animate(ctx, thing, trajectory, name: str, max_frames: int = 150) -> str | None:
    """Write ``ctx.out / name`` replaying ``trajectory`` of ``thing`` (robodyn.viz.export_html);
    None when the ``viz`` extra (viser) is not installed."""
    if importlib.util.find_spec("viser") is None:
        return None
    from robodyn.viz import export_html

    return str(export_html(thing, trajectory, ctx.out / name, max_frames=max_frames))
