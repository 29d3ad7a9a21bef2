"""Seeded mutations of a real URDF (tests/fixtures/arm3.urdf): every mutant either loads
into a model with finite, physical-enough data or raises a robodyn error (issue 19)."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from robodyn.errors import ModelWarning, RobodynError
from robodyn.model.urdf import load_urdf

TEXT = (Path(__file__).parent.parent / "fixtures" / "arm3.urdf").read_text()
ATTRS = [m.span(1) for m in re.finditer(r'="([^"]*)"', TEXT)]
BAD = st.sampled_from(["nan", "inf", "-inf", "-1", "1e308", "-1e308", "1e-320", "", "abc",
                       "1 2", "0", "0 0 0", "1e400", "0x10", "nan nan nan", "1e308 1e308 0",
                       "&amp;", "world", "base", "floating", "continuous"])


@settings(max_examples=150, derandomize=True, deadline=None, database=None,
          suppress_health_check=list(HealthCheck))
@given(picks=st.lists(st.tuples(st.integers(0, len(ATTRS) - 1), BAD), min_size=1,
                      max_size=3))
def test_mutated_urdf_loads_cleanly_or_raises_a_robodyn_error(picks):
    text = TEXT
    for k, val in sorted(set(picks), key=lambda p: -ATTRS[p[0]][0]):
        a, b = ATTRS[k]
        text = text[:a] + val + text[b:]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ModelWarning)
        warnings.simplefilter("error", RuntimeWarning)
        try:
            m = load_urdf(text)
        except RobodynError:
            return
    for body in m.bodies:
        I = body.inertia
        assert np.isfinite(I.mass) and I.mass >= 0
        assert np.isfinite(I.com).all() and np.isfinite(I.inertia).all()
        assert np.linalg.eigvalsh(I.inertia).min() >= -1e-9 * max(1.0, np.abs(I.inertia).max())
        j = body.joint
        assert np.isfinite(j.placement).all()
        assert (j.velocity >= 0).all() and (j.effort >= 0).all() and (j.lower <= j.upper).all()
