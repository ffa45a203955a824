"""`attractor up` run as a user runs it, on a bus of its own, for the fault tests: its
services found by pid (`kill9`), the katana's topics watched with arrival times (`Watch`),
the launcher's log lines read with their times (`logged_at`).
"""

from __future__ import annotations

import os
import re
import signal
import time
from dataclasses import dataclass, field
from datetime import datetime
from itertools import pairwise
from pathlib import Path

import psutil

from shared.bus.session import Bus
from shared.bus.settings import BusSettings
from shared.launch.environment import child_env
from shared.launch.ports import free_endpoint, free_port
from shared.launch.processes import ProcessTree, service_pids
from shared.launch.supervisor import Running, Supervisor

ROBOT = "katana"
MODEL = "katana_brick"  # what `up`'s controller follows for the katana: NAME@production
STAMP = re.compile(r"^(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d,\d{3}) ")
WAIT_S = 90.0  # a deadline against hangs only


@dataclass(frozen=True)
class Seen:
    at_ns: int  # wall clock on arrival (the services stamp with the wall clock too)
    message: object


@dataclass
class Watch:
    """The robot's joint states, hand poses, commands and statuses and the target, as
    this process receives them."""

    states: list[Seen] = field(default_factory=list)
    poses: list[Seen] = field(default_factory=list)
    commands: list[Seen] = field(default_factory=list)
    statuses: list[Seen] = field(default_factory=list)
    targets: list[Seen] = field(default_factory=list)

    def attach(self, bus: Bus) -> list:
        keys = bus.keys
        return [
            bus.subscribe(keys.target_pose("target"), lambda m: self._add(self.targets, m)),
            bus.subscribe(keys.joint_state(ROBOT), lambda m: self._add(self.states, m)),
            bus.subscribe(keys.ee_pose(ROBOT), lambda m: self._add(self.poses, m)),
            bus.subscribe(keys.command(ROBOT), lambda m: self._add(self.commands, m)),
            bus.subscribe(keys.controller_status(ROBOT), lambda m: self._add(self.statuses, m)),
        ]

    @staticmethod
    def _add(into: list[Seen], message: object) -> None:
        into.append(Seen(time.time_ns(), message))

    def after(self, seen: list[Seen], t_ns: int) -> list:
        return [s.message for s in list(seen) if s.at_ns > t_ns]

    def first(self, seen: list[Seen], t_ns: int, predicate) -> Seen | None:
        return next((s for s in list(seen) if s.at_ns > t_ns and predicate(s.message)), None)


def wait_for(predicate, what: str, log: callable, timeout_s: float = WAIT_S):
    """predicate()'s first true value; AssertionError naming `what` (with the log) on
    the deadline, which is there against hangs only."""
    deadline = time.monotonic() + timeout_s
    while not (value := predicate()):
        assert time.monotonic() < deadline, f"never: {what}\n{log()[-4000:]}"
        time.sleep(0.05)
    return value


def logged_at(log: str, text: str, after_ns: int) -> int | None:
    """The wall time (ns) of the first launcher line holding `text` logged after `after_ns`."""
    for line in log.splitlines():
        match = STAMP.match(line)
        if match and text in line:
            at = datetime.strptime(match.group(1), "%Y-%m-%d %H:%M:%S,%f").timestamp()
            if round(at * 1e9) >= after_ns - 1_000_000:  # the log's millisecond resolution
                return round(at * 1e9)
    return None


class UpRun:
    """`attractor up ARGS` with the katana, a private hub, trainer port and data folder."""

    def __init__(self, procs: Supervisor, tmp: Path, *args: str) -> None:
        self.procs = procs
        self.tmp = tmp
        self.endpoint = free_endpoint()
        self.trainer_url = f"http://127.0.0.1:{free_port()}"
        self.recording = tmp / "up.mcap"
        argv = ["-m", "shared.cli", "up", "--robot", ROBOT, "--record", str(self.recording)]
        argv += ["--trainer-port", self.trainer_url.rsplit(":", 1)[1]]
        argv += ["--data-dir", str(tmp / "trainer"), *args]
        self.up: Running = procs.spawn(argv, child_env(self.endpoint, isolated=True), "up")
        self.watch = Watch()
        self.label = ""  # the model the controller follows, once trained
        self.tree = ProcessTree(self.up.pid)  # everything it started, sampled as we go
        self.bus: Bus | None = None
        self._subscribers: list = []
        wait_for(self._is_up, "attractor is up", self.log)
        self.bus = Bus.open(BusSettings(connect=[self.endpoint], hub_fallback=False))
        self._subscribers = self.watch.attach(self.bus)

    def _is_up(self) -> bool:
        assert self.up.poll() is None, self.log()
        return "attractor is up" in self.log()

    def log(self) -> str:
        return self.procs.log("up")

    def pid_of(self, service: str) -> int:
        """The pid of the live `attractor SERVICE` process the launcher started."""
        pid = service_pids(self.up.pid).get(service)
        if pid is not None:
            return pid
        raise AssertionError(f"no live {service} under up\n{self.log()[-3000:]}")

    def kill9(self, service: str) -> int:
        """SIGKILL the service's process; the wall time (ns) just before."""
        pid = self.pid_of(service)
        killed_ns = time.time_ns()
        os.kill(pid, signal.SIGKILL)
        return killed_ns

    def wait_logged(self, text: str, after_ns: int) -> int:
        return wait_for(lambda: logged_at(self.log(), text, after_ns), text, self.log)

    def helpers_of(self, service: str) -> list[int]:
        """The pids the service's process started (the viewer's Meshcat server)."""
        return [p.pid for p in psutil.Process(self.pid_of(service)).children(recursive=True)]

    def stop(self) -> int:
        """Ctrl-C, as a user stops it (once); its exit code."""
        if self.up.exited():
            return self.up.returncode
        for subscriber in self._subscribers:
            subscriber.undeclare()
        self._subscribers = []
        if self.bus is not None:
            self.bus.close()
        self.up.send_signal(signal.SIGINT)
        return self.up.wait(60)


def since(t_ns: int, then_ns: int | None) -> float | None:
    """Seconds from t_ns to then_ns (None stays None), for the figures printed."""
    return None if then_ns is None else round((then_ns - t_ns) / 1e9, 3)


def gaps(seen: list[Seen], start_ns: int, end_ns: int, *, longer_than_s: float) -> list[float]:
    """Pauses longer than `longer_than_s` between arrivals in [start_ns, end_ns], s."""
    times = [s.at_ns for s in list(seen) if start_ns <= s.at_ns <= end_ns]
    return [(b - a) / 1e9 for a, b in pairwise(times) if (b - a) / 1e9 > longer_than_s]


def seq_lost(seen: list[Seen], start_ns: int, end_ns: int) -> int:
    """Sequence numbers missing between consecutive arrivals of one publisher in the
    window (a new publisher starts again from 0: not counted as lost)."""
    seqs = [s.message.header.seq for s in list(seen) if start_ns <= s.at_ns <= end_ns]
    return sum(b - a - 1 for a, b in pairwise(seqs) if b > a)
