"""What the benches share: progress lines, where their outputs came from, and figures
small enough for the README."""

from __future__ import annotations

import os
import platform
import subprocess
import sys
import time
from pathlib import Path


def log(message: str) -> None:
    """A progress line on stderr (stdout holds the bench's table)."""
    print(message, file=sys.stderr, flush=True)


def compact_png(path: Path, colors: int = 64) -> None:
    """Re-save a figure with a palette of `colors`: a few times smaller, same look."""
    from PIL import Image

    with Image.open(path) as image:
        small = image.convert("RGB").quantize(colors=colors)
    small.save(path, optimize=True)


def save_png(fig, path: Path, dpi: int, colors: int = 64) -> None:
    """Write `fig` as a PNG (its folder created), close it, and shrink the file."""
    import matplotlib.pyplot as plt

    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    compact_png(path, colors)


def code_version() -> dict:
    """The commit the bench ran on, and whether the learning core had uncommitted changes."""

    def git(*args: str) -> str:
        try:
            out = subprocess.run(["git", *args], capture_output=True, text=True, timeout=10)
            return out.stdout.strip()
        except (OSError, subprocess.SubprocessError):
            return ""

    return {
        "commit": git("rev-parse", "HEAD"),
        "shared_ds_dirty": bool(git("status", "--porcelain", "shared/ds")),
    }


def cpu_model() -> str:
    """The CPU's model name (Linux), or "" where the system does not say."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return ""


def run_on() -> dict:
    """When and where a bench ran, for the results pages' provenance lines: the UTC date,
    and the machine (cores, CPU model, Python, load average at the start)."""
    cpu = cpu_model()
    return {
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "machine": {
            "cores": os.cpu_count(),
            "cpu": cpu or platform.machine(),
            "python": platform.python_version(),
            "load_average_before": [round(x, 2) for x in os.getloadavg()],
        },
    }
