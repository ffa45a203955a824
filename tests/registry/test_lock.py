"""The data folder's lock: one holder at a time, named when refused, and released by the
kernel when its holder dies, even by kill -9."""

from __future__ import annotations

import os
import signal
import subprocess
import sys

import pytest

from shared.launch.environment import REPO
from shared.registry.lock import LOCK_FILE, FolderInUseError, FolderLock

HOLD = (
    "import sys, time; from pathlib import Path;"
    "from shared.registry.lock import FolderLock;"
    "FolderLock(Path(sys.argv[1])).acquire(); print('held', flush=True); time.sleep(60)"
)


def test_a_held_lock_refuses_naming_the_file_and_the_holder(tmp_path):
    with FolderLock(tmp_path / "data") as held:
        with pytest.raises(FolderInUseError) as refused:
            FolderLock(tmp_path / "data").acquire()
        lock = tmp_path / "data" / LOCK_FILE
        assert str(refused.value) == (
            f"data folder {tmp_path / 'data'} is in use by another trainer:"
            f" {lock} is locked by pid {os.getpid()}"
        )
        assert held.path == lock
    FolderLock(tmp_path / "data").acquire().release()  # released: free again


def test_a_holder_killed_by_sigkill_leaves_a_stale_file_that_blocks_nothing(tmp_path):
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLD, str(tmp_path)],
        cwd=REPO,
        env={**os.environ, "PYTHONPATH": str(REPO)},
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout.readline().strip() == "held"
        with pytest.raises(FolderInUseError, match=f"locked by pid {holder.pid}$"):
            FolderLock(tmp_path).acquire()
    finally:
        os.kill(holder.pid, signal.SIGKILL)
        holder.wait(10)
        holder.stdout.close()
    assert (tmp_path / LOCK_FILE).read_text().strip() == str(holder.pid)  # stale: left
    lock = FolderLock(tmp_path).acquire()  # the kernel dropped the lock with the process
    assert (tmp_path / LOCK_FILE).read_text().strip() == str(os.getpid())
    lock.release()
