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


def screenshot(chromium: str, page, out, profile, size=(480, 360), timeout: float = 60.0,
               budgets=(2500, 5000)):
    """Screenshot ``page`` (a Path) with headless Chromium into ``out``; True on success.

    Chromium runs in its own session with its own profile, under a time limit; on a hang
    the whole process group is killed and the next (longer) virtual-time budget is tried.
    """
    import os
    import signal
    import subprocess

    for budget in budgets:
        out.unlink(missing_ok=True)
        cmd = [chromium, "--headless=new", "--no-sandbox", "--use-angle=swiftshader",
               "--enable-unsafe-swiftshader", f"--window-size={size[0]},{size[1]}",
               "--hide-scrollbars", "--no-first-run", "--disable-extensions",
               f"--user-data-dir={profile}", f"--virtual-time-budget={budget}",
               f"--screenshot={out}", page.as_uri()]
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                start_new_session=True)
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
            continue
        if out.is_file() and out.stat().st_size > 0:
            return True
    return False
