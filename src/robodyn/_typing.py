"""Type aliases for robodyn's public annotations: ``ArrayLike`` in, ``FloatArray`` out.

Inputs (q, v, a, tau, ...) take anything ``np.asarray`` takes; outputs are float64 arrays.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, TypeAlias

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]
"""A float64 array: what robodyn's numerical functions return."""

FrameRefs = str | int | Sequence[str | int]
"""One frame (name or index) or several."""

if TYPE_CHECKING:
    Seed: TypeAlias = int | np.random.Generator | None
    """What ``np.random.default_rng`` takes: a seed, a Generator or None."""
else:  # spelled as text at run time: touching np.random would import it (and hashlib, secrets)
    Seed = "int | numpy.random.Generator | None"

Shape = int | tuple[int, ...]
"""A batch shape."""

__all__ = ["ArrayLike", "FloatArray", "FrameRefs", "NDArray", "Seed", "Shape"]
