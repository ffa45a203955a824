"""The registry's files: written atomically and durably (`shared.files`), and the temporary
files a crash left behind removed when the registry opens."""

from __future__ import annotations

from pathlib import Path

from shared import files


def write_atomically(path: Path, data: bytes) -> None:
    """Via a temporary file in the same folder, fsynced, renamed, the folder fsynced; mode
    0600 (the registry's files are its own)."""
    files.write_bytes(path, data, durable=True, mode=0o600)


def remove_stale_temporaries(folder: Path) -> int:
    """Delete temporary files a crash left behind (`shared.files` names them `.NAME.*.tmp`);
    returns how many."""
    removed = 0
    for stale in folder.glob("**/.*.tmp"):
        stale.unlink(missing_ok=True)
        removed += 1
    return removed
