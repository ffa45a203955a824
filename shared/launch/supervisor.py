"""A process supervisor: start services, stream their logs, report deaths, stop by pid.

Each service is `python -m shared.cli <command> ...` (what `attractor <command>` runs) in a
process group of its own, so that a Ctrl-C in the terminal reaches only the supervisor,
which then stops the services in order: SIGTERM, a grace period, then SIGKILL (said so).

The same supervisor runs the tests' and the benches' processes: any `python ARGS` by name
(`spawn`), each one's log kept as text (a file per process in `log_dir`), one process
stopped with a signal and timed (`Running.stop`), and everything left killed by pid at
the end, children included (`kill_all`).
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
from pathlib import Path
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
    """One started process: its process tree, and what its log said.

    `name` names it in the logs; a service of the stack (`spec`) is alive on the bus as
    `spec.name`. `pid`, `poll()`, `wait()`, `returncode` and `send_signal()` are its
    process's.
    """

    name: str
    proc: subprocess.Popen[bytes]
    tree: ProcessTree
    spec: ServiceSpec | None = None
    log_path: Path | None = None  # the whole log, when the supervisor has a log_dir
    tail: deque[str] = field(default_factory=lambda: deque(maxlen=TAIL_LINES))
    urls: list[str] = field(default_factory=list)
    reported: bool = False
    pump: threading.Thread | None = None
    started_s: float = field(default_factory=time.monotonic)

    @property
    def alive_as(self) -> str:
        """The service name of its liveliness token."""
        return self.spec.name if self.spec is not None else self.name

    @property
    def ready_timeout_s(self) -> float:
        return self.spec.ready_timeout_s if self.spec is not None else 60.0

    @property
    def pid(self) -> int:
        return self.proc.pid

    @property
    def returncode(self) -> int | None:
        return self.proc.returncode

    def poll(self) -> int | None:
        return self.proc.poll()

    def send_signal(self, sig: int) -> None:
        self.proc.send_signal(sig)

    def exited(self) -> bool:
        return self.proc.poll() is not None

    def wait(self, timeout: float | None = None) -> int:
        """Its exit code, once it has exited and its last lines are in the log."""
        code = self.proc.wait(timeout)
        self._drain()
        return code

    def stop(
        self, sig: int = signal.SIGTERM, timeout: float | None = 10.0, *, group: bool = False
    ) -> float:
        """Send `sig` to the process (or its whole process group) and wait for its exit;
        the seconds that took. An exit asked for: not reported as a death."""
        self.tree.sample()
        self.reported = True
        t0 = time.monotonic()
        with contextlib.suppress(ProcessLookupError):
            if group:
                os.killpg(self.proc.pid, sig)
            else:
                os.kill(self.proc.pid, sig)
        self.proc.wait(timeout)
        took = time.monotonic() - t0
        self._drain()
        return took

    def log(self) -> str:
        """Its output so far: the whole log (with a log_dir), else its last lines."""
        if self.exited():
            self._drain()
        if self.log_path is None:
            return "\n".join(self.tail)
        try:
            return self.log_path.read_text(errors="replace")
        except FileNotFoundError:
            return ""

    def last_lines(self) -> str:
        return "\n".join(f"    {line}" for line in self.tail) or "    (no output)"

    def how_it_ended(self) -> str:
        """'exited with code 3', 'was killed by SIGKILL'."""
        code = self.proc.returncode
        if code is not None and code < 0:
            with contextlib.suppress(ValueError):
                return f"was killed by {signal.Signals(-code).name}"
        return f"exited with code {code}"

    def _drain(self) -> None:
        # Its output ends when the last process holding the pipe has closed it.
        if self.pump is not None:
            self.pump.join(2.0)


@dataclass(frozen=True)
class StopReport:
    """How the stop went: who needed SIGKILL, and processes still alive afterwards."""

    killed: list[str]
    left_behind: list[int]


class Supervisor:
    """Starts services as child processes and always ends them, and their children.

    `env` is the environment of every child (unless a start gives its own); `out`, if
    given, receives their prefixed log lines; `log_dir`, if given, a file per process
    with its whole log (`log(name)`).
    """

    def __init__(
        self,
        env: Mapping[str, str],
        out: IO[str] | None = None,
        *,
        grace_s: float = 5.0,
        launcher: Sequence[str] = (sys.executable, "-m", "shared.cli"),
        cwd: str | Path | None = None,
        log_dir: Path | None = None,
    ) -> None:
        self.env = dict(env)
        self.out = out
        self.grace_s = grace_s
        self.launcher = list(launcher)
        self.cwd = cwd
        self.log_dir = log_dir
        self.running: list[Running] = []
        self._out_lock = threading.Lock()
        self._width = 10

    def start(
        self,
        spec: ServiceSpec,
        *,
        env: Mapping[str, str] | None = None,
        name: str | None = None,
    ) -> Running:
        """`attractor <command> <args...>` of `spec`, named `name` (default the spec's)."""
        name = name or spec.name
        log.info("starting %s: attractor %s", name, " ".join([spec.command, *spec.args]))
        return self._launch([*self.launcher, spec.command, *spec.args], name, env, spec)

    def spawn(self, args: Sequence[str], env: Mapping[str, str] | None, name: str) -> Running:
        """`python ARGS` (a module, `-c CODE`), named `name`; `env` None: the supervisor's."""
        return self._launch([sys.executable, *args], name, env, None)

    def _launch(
        self,
        argv: list[str],
        name: str,
        env: Mapping[str, str] | None,
        spec: ServiceSpec | None,
    ) -> Running:
        log_path = self._log_path(name)
        proc = subprocess.Popen(
            argv,
            env=dict(self.env if env is None else env),
            cwd=self.cwd,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            start_new_session=True,  # its own process group: the terminal's Ctrl-C is ours
        )
        running = Running(name, proc, ProcessTree(proc.pid), spec, log_path)
        running.tree.sample()
        self._width = max(self._width, len(name))
        # The whole log, opened before the test can ask for it; the pump closes it.
        sink = open(log_path, "wb") if log_path is not None else None  # noqa: SIM115
        running.pump = threading.Thread(
            target=self._pump, args=(running, sink), name=f"log-{name}", daemon=True
        )
        running.pump.start()
        self.running.append(running)
        return running

    def _log_path(self, name: str) -> Path | None:
        """`log_dir/NAME.log`, or NAME-2.log, ... when that name was started before."""
        if self.log_dir is None:
            return None
        taken = {r.log_path for r in self.running}
        path, n = self.log_dir / f"{name}.log", 1
        while path in taken:
            n += 1
            path = self.log_dir / f"{name}-{n}.log"
        return path

    def _pump(self, running: Running, sink: IO[bytes] | None) -> None:
        assert running.proc.stdout is not None
        try:
            for raw in running.proc.stdout:
                if sink is not None:
                    sink.write(raw)
                    sink.flush()
                line = raw.decode(errors="replace").rstrip()
                running.tail.append(line)
                running.urls.extend(URL_PATTERN.findall(line))
                if self.out is not None:
                    with self._out_lock:
                        self.out.write(f"{running.name:<{self._width}} | {line}\n")
                        self.out.flush()
        finally:
            if sink is not None:
                sink.close()

    def find(self, name: str) -> Running | None:
        """The process last started under `name`."""
        return next((r for r in reversed(self.running) if r.name == name), None)

    def log(self, name: str) -> str:
        """The log of the process last started under `name` (see `Running.log`)."""
        running = self.find(name)
        if running is None:
            raise KeyError(f"no process named {name!r} was started")
        return running.log()

    def wait_ready(
        self,
        running: Running,
        is_alive: Callable[[Running], bool],
        stop: threading.Event,
    ) -> None:
        """Return once `is_alive(running)` holds; ServiceStartError if it exits or times out."""
        deadline = time.monotonic() + running.ready_timeout_s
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
                    f"{running.name} not alive after {running.ready_timeout_s:.0f} s; "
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
                    "SERVICE DIED: %s (pid %d) %s after %.1f s. Its last lines:\n%s",
                    running.name,
                    running.proc.pid,
                    running.how_it_ended(),
                    time.monotonic() - running.started_s,
                    running.last_lines(),
                )
                dead.append(running)
        return dead

    def restart(self, dead: Running, spec: ServiceSpec) -> Running:
        """Start `spec` again under the dead one's name, once what is left of the dead
        one's tree (a helper in a session of its own) is gone: it would hold the port."""
        leftovers = dead.tree.signal_all(signal.SIGKILL)
        if leftovers:
            log.info("%s: ended what its tree left behind: pid %s", dead.name, leftovers)
        return self.start(spec, name=dead.name)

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

    def kill_all(self) -> list[int]:
        """SIGKILL what is still running, and every process seen in their trees, at once
        (a test's or a bench's end: no grace period); the pids still alive afterwards."""
        for running in self.running:
            running.tree.sample()
        for running in self.running:
            if not running.exited():
                _signal_group(running.proc.pid, signal.SIGKILL)
            running.tree.signal_all(signal.SIGKILL)
        for running in self.running:
            with contextlib.suppress(subprocess.TimeoutExpired):
                running.proc.wait(5)
            running._drain()
        return sorted(p.pid for r in self.running for p in r.tree.alive())


def _signal_group(pid: int, sig: signal.Signals) -> None:
    # Its process group is its pid (start_new_session); helpers that stayed in the group
    # get the signal too.
    with contextlib.suppress(ProcessLookupError):
        os.killpg(pid, sig)
