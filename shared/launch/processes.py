"""Process trees by pid: who descends from a service, and ending them for sure.

A service may start helpers in a session of their own (the Meshcat server does), which a
signal to the service's process group does not reach; so the tree is sampled while the
service runs and every process seen in it is ended by pid at the end. A pid is only
signalled while it still has the creation time it had when seen, never a reused pid.
"""

from __future__ import annotations

import signal
from dataclasses import dataclass, field

import psutil


@dataclass
class ProcessTree:
    """The processes seen under one root pid: pid -> creation time."""

    root: int
    seen: dict[int, float] = field(default_factory=dict)

    def sample(self) -> None:
        try:
            root = psutil.Process(self.root)
            members = [root, *root.children(recursive=True)]
        except psutil.NoSuchProcess:
            return
        for proc in members:
            try:
                self.seen.setdefault(proc.pid, proc.create_time())
            except psutil.NoSuchProcess:
                continue

    def alive(self) -> list[psutil.Process]:
        """Processes seen in this tree that still run (same pid, same creation time)."""
        found = []
        for pid, created in self.seen.items():
            try:
                proc = psutil.Process(pid)
                if proc.create_time() == created and proc.status() != psutil.STATUS_ZOMBIE:
                    found.append(proc)
            except psutil.NoSuchProcess:
                continue
        return found

    def signal_all(self, sig: signal.Signals) -> list[int]:
        """Send `sig` to every live process seen in the tree; the pids signalled."""
        sent = []
        for proc in self.alive():
            try:
                proc.send_signal(sig)
                sent.append(proc.pid)
            except psutil.NoSuchProcess:
                continue
        return sent


def service_pids(launcher_pid: int) -> dict[str, int]:
    """The live `attractor SERVICE` processes a launcher (`attractor up`) started, by name:
    its children run as `python -m shared.cli SERVICE ...` (the supervisor's launcher)."""
    found: dict[str, int] = {}
    try:
        children = psutil.Process(launcher_pid).children()
    except psutil.NoSuchProcess:
        return found
    for child in children:
        try:
            argv = child.cmdline()
            service = len(argv) > 3 and argv[1:3] == ["-m", "shared.cli"]
            if service and child.status() != psutil.STATUS_ZOMBIE:
                found[argv[3]] = child.pid
        except psutil.Error:
            continue
    return found


def tree_rss(pid: int, *, children: bool = True) -> int | None:
    """The resident memory (bytes) of a process and every descendant (shared pages counted
    once per process; `children` False: the process alone), or None when it is gone."""
    try:
        root = psutil.Process(pid)
        members = [root, *(root.children(recursive=True) if children else [])]
    except psutil.NoSuchProcess:
        return None
    total = 0
    for proc in members:
        try:
            total += proc.memory_info().rss
        except psutil.NoSuchProcess:
            if proc is root:
                return None
    return total
