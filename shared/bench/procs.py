"""Real processes for the bus tests: free ports, spawning, cleanup by pid."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def free_port() -> int:
    # Bind port 0 and release it: the kernel does not hand the same port out again soon.
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def bus_env(endpoint: str, **extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith("ATTRACTOR_")}
    env.update(ATTRACTOR_ZENOH_CONNECT=endpoint, ATTRACTOR_LOG_LEVEL="INFO", **extra)
    env["PYTHONPATH"] = str(REPO)
    return env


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
