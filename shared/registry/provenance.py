"""Which code made a model: recorded with every version."""

from __future__ import annotations

import subprocess
from importlib import metadata
from pathlib import Path

SOURCE = Path(__file__).resolve().parents[2]


def code_version() -> str:
    """`attractor VERSION`, plus the commit (and `-dirty`) when run from a git checkout."""
    try:
        version = f"attractor {metadata.version('attractor')}"
    except metadata.PackageNotFoundError:
        version = "attractor (not installed)"
    try:
        commit = subprocess.run(
            ["git", "-C", str(SOURCE), "describe", "--always", "--dirty", "--abbrev=12"],
            capture_output=True,
            text=True,
            timeout=5,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        commit = ""
    return f"{version} ({commit})" if commit else version
