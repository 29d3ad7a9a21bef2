r"""griffe extension for the API pages: docstring ``>>>`` examples become code blocks.

The docstrings carry doctests (run by pytest) outside any "Examples" section; on the
site they would render as prose (and ``x[0][1]`` as a broken Markdown reference), so
each run of ``>>>`` lines with its expected output is fenced as ``pycon``.

>>> fence("Text.\n\n>>> 1 + 1\n2\n\nMore.").splitlines()[2:6]
['```pycon', '>>> 1 + 1', '2', '```']
"""

from __future__ import annotations


def fence(text: str) -> str:
    """Wrap every doctest block (``>>>`` up to the next blank line) in a pycon fence."""
    out: list[str] = []
    inside = False
    fenced = False
    for line in text.splitlines():
        s = line.strip()
        if s.startswith("```"):
            fenced = not fenced
        if not fenced and not inside and s.startswith(">>>"):
            indent = line[: len(line) - len(line.lstrip())]
            out.append(f"{indent}```pycon")
            inside = True
        elif inside and not s:
            out.append(f"{indent}```")
            inside = False
        out.append(line)
    if inside:
        out.append(f"{indent}```")
    return "\n".join(out)


try:
    import griffe
except ImportError:  # only mkdocs needs it
    griffe = None

if griffe is not None:
    class DoctestBlocks(griffe.Extension):
        """Fence the doctest blocks of every docstring griffe loads."""

        def on_instance(self, *, obj, **kwargs) -> None:
            if obj.docstring is not None and ">>>" in obj.docstring.value:
                obj.docstring.value = fence(obj.docstring.value)
