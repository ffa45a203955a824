"""A process supervisor: start services, stream their logs, report deaths, stop by pid.

Each service is `python -m shared.cli <command> ...` (what `attractor <command>` runs) in a
process group of its own, so that a Ctrl-C in the terminal reaches only the supervisor,
which then stops the services in order: SIGTERM, a grace period, then SIGKILL (said so).
"""

from __future__ import annotations

import contextlib
import logging
import os
import re
import signal
import subprocess
import sys
import threading
import time
from collections import deque
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import IO

from shared.launch.processes import ProcessTree
from shared.launch.services import ServiceSpec

log = logging.getLogger("launch")

TAIL_LINES = 20
URL_PATTERN = re.compile(r"https?://[^\s'\"<>]+")


class ServiceStartError(RuntimeError):
    """A service exited or did not come alive; the message carries its last log lines."""


@dataclass
class Running:
    """One started service: its process, its process tree, and what its log said."""

    spec: ServiceSpec
    proc: subprocess.Popen[bytes]
    tree: ProcessTree
    tail: deque[str] = field(default_factory=lambda: deque(maxlen=TAIL_LINES))
    urls: list[str] = field(default_factory=list)
    reported: bool = False
    pump: threading.Thread | None = None

    @property
    def name(self) -> str:
        return self.spec.name

    def exited(self) -> bool:
        return self.proc.poll() is not None

    def last_lines(self) -> str:
        return "\n".join(f"    {line}" for line in self.tail) or "    (no output)"


@dataclass(frozen=True)
class StopReport:
    """How the stop went: who needed SIGKILL, and processes still alive afterwards."""

    killed: list[str]
    left_behind: list[int]


class Supervisor:
    """Starts services as child processes and always ends them, and their children.

    `env` is the environment of every child; `out` receives their prefixed log lines.
    """

    def __init__(
        self,
        env: Mapping[str, str],
        out: IO[str] | None = None,
        *,
        grace_s: float = 5.0,
        launcher: Sequence[str] = (sys.executable, "-m", "shared.cli"),
        cwd: str | None = None,
    ) -> None:
        self.env = dict(env)
        self.out = out or sys.stdout
        self.grace_s = grace_s
        self.launcher = list(launcher)
        self.cwd = cwd
        self.running: list[Running] = []
        self._out_lock = threading.Lock()
        self._width = 10

    def start(self, spec: ServiceSpec) -> Running:
        argv = [*self.launcher, spec.command, *spec.args]
        log.info("starting %s: attractor %s", spec.name, " ".join([spec.command, *spec.args]))
        proc = subprocess.Popen(
            argv,
            env=self.env,
            cwd=self.cwd,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            start_new_session=True,  # its own process group: the terminal's Ctrl-C is ours
        )
        running = Running(spec, proc, ProcessTree(proc.pid))
        running.tree.sample()
        self._width = max(self._width, len(spec.name))
        running.pump = threading.Thread(
            target=self._pump, args=(running,), name=f"log-{spec.name}", daemon=True
        )
        running.pump.start()
        self.running.append(running)
        return running

    def _pump(self, running: Running) -> None:
        assert running.proc.stdout is not None
        for raw in running.proc.stdout:
            line = raw.decode(errors="replace").rstrip()
            running.tail.append(line)
            running.urls.extend(URL_PATTERN.findall(line))
            with self._out_lock:
                self.out.write(f"{running.name:<{self._width}} | {line}\n")
                self.out.flush()

    def wait_ready(
        self,
        running: Running,
        is_alive: Callable[[Running], bool],
        stop: threading.Event,
    ) -> None:
        """Return once `is_alive(running)` holds; ServiceStartError if it exits or times out."""
        deadline = time.monotonic() + running.spec.ready_timeout_s
        while not is_alive(running):
            if running.exited():
                running.reported = True
                raise ServiceStartError(
                    f"{running.name} exited with code {running.proc.returncode} while "
                    f"starting; its last lines:\n{running.last_lines()}"
                )
            if stop.is_set():
                raise ServiceStartError(f"stopped while waiting for {running.name}")
            if time.monotonic() > deadline:
                raise ServiceStartError(
                    f"{running.name} not alive after {running.spec.ready_timeout_s:.0f} s; "
                    f"its last lines:\n{running.last_lines()}"
                )
            running.tree.sample()
            time.sleep(0.1)
        running.tree.sample()
        log.info("%s is alive (pid %d)", running.name, running.proc.pid)

    def newly_dead(self) -> list[Running]:
        """Services that exited since the last call; each is logged loudly, once."""
        dead = []
        for running in self.running:
            running.tree.sample()
            if running.exited() and not running.reported:
                running.reported = True
                if running.pump is not None:
                    running.pump.join(1.0)  # its last lines
                log.error(
                    "SERVICE DIED: %s (pid %d) exited with code %d; it is not restarted. "
                    "Its last lines:\n%s",
                    running.name,
                    running.proc.pid,
                    running.proc.returncode,
                    running.last_lines(),
                )
                dead.append(running)
        return dead

    def stop_all(self, hurry: threading.Event | None = None) -> StopReport:
        """SIGTERM every service (last started first), SIGKILL after the grace period.

        `hurry` set (a second Ctrl-C) skips the rest of the grace period.
        """
        for running in self.running:
            running.tree.sample()
        for running in reversed(self.running):
            if not running.exited():
                log.info("stopping %s (SIGTERM to pid %d)", running.name, running.proc.pid)
                _signal_group(running.proc.pid, signal.SIGTERM)
        deadline = time.monotonic() + self.grace_s
        orphans_told: set[int] = set()
        while any(r.tree.alive() for r in self.running) and time.monotonic() < deadline:
            if hurry is not None and hurry.is_set():
                break
            for running in self.running:
                if running.exited() and running.proc.pid not in orphans_told:
                    # Helpers in a session of their own outlive their parent: tell them too.
                    orphans_told.add(running.proc.pid)
                    running.tree.signal_all(signal.SIGTERM)
            time.sleep(0.05)
        killed = []
        for running in self.running:
            if running.tree.alive():
                pids = running.tree.signal_all(signal.SIGKILL)
                log.warning(
                    "%s did not stop within %.1f s of SIGTERM: sent SIGKILL to pid %s",
                    running.name,
                    self.grace_s,
                    ", ".join(map(str, pids)),
                )
                killed.append(running.name)
        for running in self.running:
            try:
                running.proc.wait(5)
            except subprocess.TimeoutExpired:
                log.error("%s (pid %d) is still running", running.name, running.proc.pid)
            if running.pump is not None:
                running.pump.join(1.0)
        time.sleep(0.05)
        left = sorted(p.pid for r in self.running for p in r.tree.alive())
        if left:
            log.error("processes left behind: %s", left)
        return StopReport(killed, left)


def _signal_group(pid: int, sig: signal.Signals) -> None:
    # Its process group is its pid (start_new_session); helpers that stayed in the group
    # get the signal too.
    with contextlib.suppress(ProcessLookupError):
        os.killpg(pid, sig)
