"""Real processes for the bus tests: free ports, spawning, cleanup by pid."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from shared.launch.environment import REPO, child_env
from shared.launch.ports import free_port

__all__ = ["REPO", "Procs", "bus_env", "free_port", "stop"]


def bus_env(endpoint: str, **extra: str) -> dict[str, str]:
    return child_env(endpoint, isolated=True, **extra)


class Procs:
    """Starts processes (fork+exec: a fresh interpreter) and ends each by its pid."""

    def __init__(self, log_dir: Path) -> None:
        self.log_dir = log_dir
        self.started: list[subprocess.Popen[bytes]] = []
        self._logs: list = []

    def start(self, args: list[str], env: dict[str, str], name: str) -> subprocess.Popen[bytes]:
        log = open(self.log_dir / f"{name}.log", "wb")  # noqa: SIM115 - closed in cleanup()
        self._logs.append(log)
        proc = subprocess.Popen(
            [sys.executable, *args], env=env, cwd=REPO, stdout=log, stderr=subprocess.STDOUT
        )
        self.started.append(proc)
        return proc

    def log(self, name: str) -> str:
        return (self.log_dir / f"{name}.log").read_text(errors="replace")

    def cleanup(self) -> None:
        for proc in self.started:
            if proc.poll() is None:
                os.kill(proc.pid, signal.SIGKILL)
                proc.wait(5)
        for log in self._logs:
            log.close()


def stop(proc: subprocess.Popen[bytes], sig: int = signal.SIGTERM, timeout: float = 10) -> float:
    """Send `sig` and wait for the exit; returns the seconds it took."""
    t0 = time.monotonic()
    os.kill(proc.pid, sig)
    proc.wait(timeout)
    return time.monotonic() - t0
