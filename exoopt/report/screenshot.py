"""A picture of the HTML report as a browser renders it (headless Chromium, Debian's package)."""

from __future__ import annotations

import subprocess
import tempfile
from pathlib import Path

CHROMIUM = Path("/usr/bin/chromium")
# no background traffic: this machine's network is closed and Chromium would retry at every start
_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
          "--disable-background-networking", "--disable-component-update", "--disable-sync")


def screenshot(html: Path, png: Path, width: int = 1280, height: int = 2000) -> Path:
    """Render ``html`` in headless Chromium and save a ``width`` x ``height`` px screenshot.

    Raises
    ------
    FileNotFoundError
        If Chromium is not installed (``apt-get install chromium``).
    """
    if not CHROMIUM.exists():
        raise FileNotFoundError(f"{CHROMIUM} not installed (apt-get install chromium)")
    with tempfile.TemporaryDirectory() as profile:
        subprocess.run([str(CHROMIUM), *_FLAGS, f"--user-data-dir={profile}", f"--screenshot={png}",
                        f"--window-size={width},{height}", Path(html).resolve().as_uri()],
                       capture_output=True, timeout=120, check=True)
    return png
