"""Real storage faults for the tests: a small file system that fills up, a folder made
read-only under a running process. No mocks: the kernel refuses the writes.

As root (CI here), `chmod` does not stop writes, so a read-only folder is a read-only bind
mount over it, and a small disk is a tmpfs of its own; both need mount(2) (CAP_SYS_ADMIN).
Where that is missing the tests skip, saying so. As another user, `chmod a-w` does it.
"""

from __future__ import annotations

import contextlib
import os
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest


def _mount(*args: str) -> str | None:
    """Run mount(8); its one-line complaint, or None when it worked."""
    done = subprocess.run(["mount", *args], capture_output=True, text=True, timeout=20)
    return None if done.returncode == 0 else (done.stderr.strip() or f"exit {done.returncode}")


def _unmount(folder: Path) -> None:
    # Lazy: a process still holding a file there (one that failed a test) never blocks it.
    subprocess.run(["umount", "-l", str(folder)], capture_output=True, timeout=20)


@contextlib.contextmanager
def small_disk(folder: Path, size_kib: int) -> Iterator[Path]:
    """`folder` as a tmpfs of `size_kib` KiB of its own, for as long as the block runs."""
    if os.geteuid() != 0:
        pytest.skip("a small disk of its own needs root (mount -t tmpfs)")
    folder.mkdir(parents=True, exist_ok=True)
    refused = _mount("-t", "tmpfs", "-o", f"size={size_kib}k,mode=0755", "tmpfs", str(folder))
    if refused is not None:
        pytest.skip(f"cannot mount a tmpfs here: {refused}")
    try:
        yield folder
    finally:
        _unmount(folder)


def fill(folder: Path) -> Path:
    """Write a file in `folder` until its file system has no block left; the file."""
    filler = folder / "filler.bin"
    handle = os.open(filler, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    try:
        for block in (1 << 20, 1 << 12, 1):  # large blocks first, then down to the last byte
            with contextlib.suppress(OSError):
                while True:
                    os.write(handle, b"\0" * block)
    finally:
        os.close(handle)
    return filler


@contextlib.contextmanager
def read_only(folder: Path) -> Iterator[Path]:
    """`folder` (and what is in it) refuses new files and changes by path while the block
    runs; files a process opened before stay open, as after a `chmod a-w`."""
    if os.geteuid() != 0:
        modes = {path: path.stat().st_mode for path in [folder, *folder.rglob("*")]}
        for path, mode in modes.items():
            path.chmod(mode & ~0o222)
        try:
            yield folder
        finally:
            for path, mode in modes.items():
                path.chmod(mode)
        return
    # As root: a read-only bind mount over the folder (root ignores the write bits).
    refused = _mount("--bind", "-o", "ro", str(folder), str(folder))
    if refused is not None:
        pytest.skip(f"cannot bind-mount a folder read-only here: {refused}")
    try:
        probe = folder / ".probe"
        with contextlib.suppress(OSError):
            probe.write_bytes(b"")
            probe.unlink()
            pytest.fail(f"{folder} is still writable after the read-only bind mount")
        yield folder
    finally:
        _unmount(folder)
