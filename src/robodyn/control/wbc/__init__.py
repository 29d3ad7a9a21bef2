"""Whole-body control of floating-base robots as a hierarchical QP over x = (u̇, F_c, τ).

- :mod:`~robodyn.control.wbc.qp`: one interface to the dense QP solvers (DAQP default).
- :mod:`~robodyn.control.wbc.hqp`: the hierarchical least-squares / QP cascade.

See ``docs/wbc.md``.
"""

from __future__ import annotations
