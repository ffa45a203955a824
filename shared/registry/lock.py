"""One trainer per data folder: an OS lock (`flock`) on `trainer.lock` in the folder.

The kernel releases the lock when its holder dies, even by `kill -9`, so a lock file left
behind by a dead trainer never blocks a restart: only a live holder does. The file holds
the holder's pid, for the one line that names it.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
from dataclasses import dataclass, field
from pathlib import Path

LOCK_FILE = "trainer.lock"


class FolderInUseError(RuntimeError):
    """Another live process holds the data folder's lock."""

    def __init__(self, folder: Path, lock: Path, holder: int | None) -> None:
        who = f"pid {holder}" if holder is not None else "another process"
        super().__init__(
            f"data folder {folder} is in use by another trainer: {lock} is locked by {who}"
        )
        self.lock = lock
        self.holder = holder


@dataclass
class FolderLock:
    """The data folder's lock, held from `acquire` until `release` (or the process's end)."""

    folder: Path
    _fd: int | None = field(default=None, repr=False)

    @property
    def path(self) -> Path:
        return self.folder / LOCK_FILE

    def acquire(self) -> FolderLock:
        """Take the lock (creating the folder if need be); FolderInUseError if it is held."""
        self.folder.mkdir(parents=True, exist_ok=True)
        # No O_TRUNC: the holder's pid must still be there to be read when we are refused.
        # Python's descriptors are not inherited: the pool's workers never hold the lock.
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o600)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _read_pid(fd)
            os.close(fd)
            raise FolderInUseError(self.folder.absolute(), self.path.absolute(), holder) from None
        except BaseException:
            os.close(fd)
            raise
        try:
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        except OSError as error:  # a full disk: the one line names the file
            os.close(fd)
            raise OSError(error.errno, error.strerror, str(self.path)) from None
        self._fd = fd
        return self

    def release(self) -> None:
        """Unlock; the file stays (removing it would race with a trainer taking it)."""
        if self._fd is not None:
            with contextlib.suppress(OSError):
                os.close(self._fd)  # closing the last descriptor releases the flock
            self._fd = None

    def __enter__(self) -> FolderLock:
        return self.acquire()

    def __exit__(self, *_exc: object) -> None:
        self.release()


def _read_pid(fd: int) -> int | None:
    """The holder's pid as it wrote it; None while it has not yet (or wrote no number)."""
    try:
        text = os.pread(fd, 32, 0).decode("ascii", "replace").strip()
    except OSError:
        return None
    return int(text) if text.isdigit() else None
