"""Screenshots of a page in headless Chromium (Debian's `chromium`), with the flags that
render WebGL here (DESIGN; `--use-gl=swiftshader` gives a white page)."""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--enable-unsafe-swiftshader",
    "--hide-scrollbars",
]


class BrowserError(RuntimeError):
    """No Chromium, or it did not write the screenshot; the message says which."""


def find_chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def screenshot(
    url: str,
    out: Path | str,
    size: tuple[int, int] = (960, 640),
    wait_ms: int = 3000,
    timeout_s: float = 60.0,
) -> Path:
    """Load `url`, let it run `wait_ms` of (virtual) time, and save the page as a PNG."""
    chromium = find_chromium()
    if chromium is None:
        raise BrowserError("no chromium on PATH (Debian: apt-get install chromium)")
    out = Path(out)
    out.unlink(missing_ok=True)
    with tempfile.TemporaryDirectory(prefix="attractor-chromium-") as profile:
        command = [
            chromium,
            *CHROMIUM_FLAGS,
            f"--user-data-dir={profile}",
            f"--window-size={size[0]},{size[1]}",
            f"--virtual-time-budget={wait_ms}",
            f"--screenshot={out.resolve()}",
            url,
        ]
        # Its own session so that a timeout ends the renderer and GPU children too.
        process = subprocess.Popen(
            command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True
        )
        try:
            _, stderr = process.communicate(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            import os
            import signal

            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
            raise BrowserError(f"chromium took over {timeout_s:.0f} s on {url}") from None
    if not out.is_file():
        tail = stderr.decode(errors="replace").strip().splitlines()[-1:] or ["no output"]
        raise BrowserError(f"chromium wrote no screenshot of {url}: {tail[0]}")
    return out
