"""Docs examples print exactly what they show (issue 21, finding 6).

pytest runs docs/*.md with the NUMBER option, which accepts 0.88 for 0.882; a reader who
pastes an example, or runs plain ``python -m doctest``, gets the digits verbatim. These
pages had examples that only passed under NUMBER (or, for the ``...`` in an exception
message, under pytest's ELLIPSIS); they now pass plain doctest.
"""

from __future__ import annotations

import doctest
from pathlib import Path

import pytest

DOCS = Path(__file__).resolve().parents[2] / "docs"


@pytest.mark.parametrize("page", ["control.md", "rotorcraft.md", "model.md", "spatial.md"])
def test_page_passes_plain_doctest(page):
    res = doctest.testfile(str(DOCS / page), module_relative=False, optionflags=0,
                           raise_on_error=False, verbose=False, report=True)
    assert res.attempted > 10
    assert res.failed == 0
