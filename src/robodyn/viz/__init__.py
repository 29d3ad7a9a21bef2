"""Seeing it in 3D: scenes of robots and vehicles, a browser viewer, offline HTML export.

Needs the ``viz`` extra (``pip install "robodyn[viz]"``: viser, trimesh, pycollada).
Nothing in the library imports this package except :mod:`robodyn.cli`.

- :mod:`robodyn.viz.scene` — :class:`Scene` (plain numpy, no browser):
  :func:`robot_scene`, :func:`multicopter_scene`, :func:`aircraft_scene`, :func:`scene_for`;
- :mod:`robodyn.viz.viewer` — :class:`Viewer` (a live viser server),
  :func:`export_html` (a self-contained page replaying a Trajectory, opens offline),
  :class:`LiveController` (updates a viewer during a simulation).
"""

from __future__ import annotations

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
           "load_mesh", "multicopter_scene", "robot_scene", "scene_for"]
