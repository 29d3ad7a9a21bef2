"""``load``: read a robot model file, choosing the format by its suffix."""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

from robodyn.errors import ModelFileError
from robodyn.model.model import Model

if TYPE_CHECKING:
    from robodyn.model.urdf import PackageDirs

__all__ = ["load"]

_URDF = (".urdf",)
_MJCF = (".xml", ".mjcf")


def load(path: str | os.PathLike, floating_base: bool = False, merge_fixed: bool = True,
         package_dirs: PackageDirs | None = None, **kw: Any) -> Model:
    """Load a model file: ``.urdf`` through :func:`~robodyn.model.urdf.load_urdf`,
    ``.xml`` / ``.mjcf`` through :func:`~robodyn.model.mjcf.load_mjcf` (needs MuJoCo).

    ``floating_base``: the root body gets a free joint, q = (r, ξ(w,x,y,z), q_j).
    ``merge_fixed``: bodies on fixed joints are merged into their parents and
    kept as frames. ``package_dirs`` resolves URDF ``package://`` mesh paths;
    other keywords go to the loader. Raises :class:`ModelFileError` for a
    missing file or an unknown suffix.

    >>> import robodyn as rd
    >>> rd.load("robot.step")
    Traceback (most recent call last):
    ...
    robodyn.errors.ModelFileError: unknown model file suffix '.step' in 'robot.step'; use ...
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in _URDF + _MJCF:
        raise ModelFileError(f"unknown model file suffix {p.suffix!r} in {str(p)!r}; "
                             f"use .urdf, .xml or .mjcf")
    if not p.is_file():
        raise ModelFileError(f"model file not found: {str(p)!r}")
    if suffix in _URDF:
        from robodyn.model.urdf import load_urdf

        return load_urdf(p, floating_base, merge_fixed, package_dirs, **kw)
    if package_dirs is not None:
        raise ModelFileError("package_dirs applies to URDF files only; MuJoCo resolves MJCF "
                             "asset paths itself (meshdir/assetdir)")
    from robodyn.model.mjcf import load_mjcf

    return load_mjcf(p, floating_base, merge_fixed, **kw)
