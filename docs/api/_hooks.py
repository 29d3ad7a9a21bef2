r"""mkdocs hook: links from docs/ into the source tree become code spans on the site.

The pages link to ``../src/robodyn/...`` so that they work on GitHub; the site holds only
docs/, so there each such link shows the path as ``code`` instead of a broken link.
"""

from __future__ import annotations

import re

_SRC_LINK = re.compile(r"\[([^\]]+)\]\((?:\.\./)+((?:src|benchmarks|examples|tests)/[^)\s]+)\)")


def on_page_markdown(markdown: str, **kwargs) -> str:
    """``[source](../src/robodyn/x.py)`` → ``source (`src/robodyn/x.py`)``.

    >>> on_page_markdown("see [source](../src/robodyn/a.py).")
    'see source (`src/robodyn/a.py`).'
    """
    return _SRC_LINK.sub(lambda m: f"{m.group(1)} (`{m.group(2)}`)", markdown)
