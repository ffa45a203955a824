"""The supervisor ends whole process trees by pid, SIGKILL after the grace period, and says so."""

from __future__ import annotations

import io
import logging
import os
import signal
import sys
import threading
import time
from pathlib import Path

import psutil

from shared.launch.environment import REPO, child_env
from shared.launch.services import ServiceSpec
from shared.launch.supervisor import ServiceStartError, Supervisor


def _supervisor(out: io.StringIO, grace_s: float = 0.5, log_dir: Path | None = None) -> Supervisor:
    return Supervisor(
        child_env("tcp/127.0.0.1:1", isolated=True),
        out,
        grace_s=grace_s,
        launcher=(sys.executable, "-m", "tests.support.stubborn"),
        cwd=str(REPO),
        log_dir=log_dir,
    )


def _wait_for(predicate, timeout_s: float = 10.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not predicate():
        assert time.monotonic() < deadline, "timed out"
        time.sleep(0.05)


def test_stubborn_tree_is_killed_and_reported(caplog):
    out = io.StringIO()
    sup = _supervisor(out)
    running = sup.start(ServiceSpec("stubborn"))
    _wait_for(lambda: "helper pid" in out.getvalue())
    helper_pid = int(out.getvalue().split("helper pid")[1].split()[0])
    running.tree.sample()
    pids = set(running.tree.seen)
    assert {running.proc.pid, helper_pid} <= pids
    with caplog.at_level(logging.WARNING, logger="launch"):
        report = sup.stop_all()
    assert report.killed == ["stubborn"] and report.left_behind == []
    assert "sent SIGKILL" in caplog.text
    assert not [p for p in pids if psutil.pid_exists(p) and _not_zombie(p)]
    assert out.getvalue().startswith("stubborn   | helper pid")


def test_a_service_that_dies_is_reported_with_its_last_lines(caplog):
    sup = _supervisor(io.StringIO())
    running = sup.start(ServiceSpec("broken", ("exit",)))
    _wait_for(running.exited)
    with caplog.at_level(logging.ERROR, logger="launch"):
        assert sup.newly_dead() == [running]
        assert sup.newly_dead() == []  # once
    assert "SERVICE DIED: broken" in caplog.text and "exited with code 3" in caplog.text
    assert "something went wrong here" in caplog.text
    assert sup.stop_all().left_behind == []


def test_a_service_that_exits_while_starting_fails_the_start():
    sup = _supervisor(io.StringIO())
    running = sup.start(ServiceSpec("broken", ("exit",), ready_timeout_s=20))
    try:
        sup.wait_ready(running, lambda _name: False, threading.Event())
    except ServiceStartError as exc:
        assert "broken exited with code 3" in str(exc)
        assert "something went wrong here" in str(exc)
    else:
        raise AssertionError("no ServiceStartError")
    finally:
        sup.stop_all()


def _not_zombie(pid: int) -> bool:
    try:
        return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


def test_a_restart_ends_what_the_dead_tree_left_and_starts_it_again(tmp_path):
    out = io.StringIO()
    sup = _supervisor(out, log_dir=tmp_path)
    first = sup.start(ServiceSpec("stubborn"))
    _wait_for(lambda: "helper pid" in out.getvalue())
    helper_pid = int(out.getvalue().split("helper pid")[1].split()[0])
    first.tree.sample()
    os.kill(first.pid, signal.SIGKILL)  # the helper, in a session of its own, lives on
    _wait_for(first.exited)
    assert sup.newly_dead() == [first] and "was killed by SIGKILL" in first.how_it_ended()
    assert _not_zombie(helper_pid)
    second = sup.restart(first, ServiceSpec("stubborn"))
    _wait_for(lambda: not _not_zombie(helper_pid))
    assert sup.find("stubborn") is second and second.pid != first.pid
    assert second.log_path == tmp_path / "stubborn-2.log"
    assert sup.stop_all().left_behind == []
