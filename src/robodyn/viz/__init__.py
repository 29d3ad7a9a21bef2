"""Seeing it: plots of runs and modes; scenes of robots and vehicles, a browser viewer,
offline HTML export.

Plots need the ``plot`` extra (``pip install "robodyn[plot]"``: matplotlib), the 3D
viewer the ``viz`` extra (viser, trimesh, pycollada); both are imported only when used.
Nothing in the library imports this package except :mod:`robodyn.cli`.

- :mod:`robodyn.viz.plots` — :func:`plot_trajectory`, :func:`plot_tracking`,
  :func:`plot_contact_forces`, :func:`plot_rotor_speeds`, :func:`plot_performance`,
  :func:`plot_poles` (matplotlib Figures in one :func:`style`), :func:`save` (PNG/SVG);

- :mod:`robodyn.viz.scene` — :class:`Scene` (plain numpy, no browser):
  :func:`robot_scene`, :func:`multicopter_scene`, :func:`aircraft_scene`, :func:`scene_for`;
- :mod:`robodyn.viz.viewer` — :class:`Viewer` (a live viser server),
  :func:`export_html` (a self-contained page replaying a Trajectory, opens offline),
  :class:`LiveController` (updates a viewer during a simulation).
"""

from __future__ import annotations

from robodyn.viz.plots import (
    label_problems,
    min_span,
    plot_contact_forces,
    plot_performance,
    plot_poles,
    plot_rotor_speeds,
    plot_tracking,
    plot_trajectory,
    save,
    style,
)
from robodyn.viz.scene import (
    Scene,
    Shape,
    aircraft_scene,
    load_mesh,
    multicopter_scene,
    robot_scene,
    scene_for,
)
from robodyn.viz.viewer import LiveController, Viewer, export_html

__all__ = ["LiveController", "Scene", "Shape", "Viewer", "aircraft_scene", "export_html",
           "label_problems", "load_mesh", "min_span", "multicopter_scene",
           "plot_contact_forces", "plot_performance",
           "plot_poles", "plot_rotor_speeds", "plot_tracking", "plot_trajectory", "robot_scene",
           "save", "scene_for", "style"]
