"""Shared by the viewer tests: decode the scene embedded in an exported page."""

from __future__ import annotations

import base64
import re


def embedded_payload(html: str) -> bytes:
    """The decompressed scene recording that an exported page carries (viser's format)."""
    import zstandard

    m = re.search(r'__VISER_EMBED_DATA__="([^"]+)"', html)
    assert m, "no embedded scene in the page"
    raw = base64.b64decode(m.group(1))
    return zstandard.ZstdDecompressor().decompressobj().decompress(raw[8:])
