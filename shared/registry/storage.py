"""Writes the data folder cannot take (a full disk, a read-only folder), named as such.

An `OSError` from a file write or an SQLite error from a transaction becomes one
`StorageError` whose message names the folder and the reason, e.g. `data folder
/srv/trainer is not writable: no space left on device`. Every write of the registry
fails whole (temporary file then rename; one transaction), so after one nothing stored
has changed.
"""

from __future__ import annotations

import errno
import os
import sqlite3
from pathlib import Path

from shared.registry.errors import RegistryError

_REASONS = {
    errno.ENOSPC: "no space left on device",
    errno.EDQUOT: "disk quota exceeded",
    errno.EROFS: "read-only file system",
    errno.EACCES: "permission denied",
    errno.EPERM: "operation not permitted",
}
# SQLite's result codes for the same faults (its message alone, e.g. "attempt to write a
# readonly database", names no folder).
_SQLITE_REASONS = {
    "SQLITE_FULL": "no space left on device",
    "SQLITE_READONLY": "read-only (the database cannot be written)",
    "SQLITE_IOERR": "disk I/O error",
    "SQLITE_CANTOPEN": "a file of the database cannot be opened",
}


class StorageError(RegistryError):
    """The data folder refused a write; nothing stored changed."""

    def __init__(self, folder: Path, reason: str) -> None:
        super().__init__(f"data folder {folder} is not writable: {reason}")
        self.folder = folder
        self.reason = reason


def storage_error(error: BaseException, folder: Path) -> StorageError | None:
    """The StorageError that `error` amounts to, or None when it is another kind of fault."""
    if isinstance(error, OSError) and error.errno is not None:
        reason = _REASONS.get(error.errno) or os.strerror(error.errno).lower()
        return StorageError(folder.absolute(), reason)
    if isinstance(error, sqlite3.OperationalError):
        name = getattr(error, "sqlite_errorname", "")
        reason = next((r for code, r in _SQLITE_REASONS.items() if name.startswith(code)), None)
        if reason is not None:
            return StorageError(folder.absolute(), _folder_state(folder) or reason)
    return None


def _folder_state(folder: Path) -> str | None:
    """What the file system says is wrong, when SQLite's code is vague (a full disk can
    come back as SQLITE_IOERR)."""
    try:
        info = os.statvfs(folder)
    except OSError:
        return None
    if info.f_flag & os.ST_RDONLY:
        return "read-only file system"
    if info.f_bavail == 0:
        return "no space left on device"
    return None
