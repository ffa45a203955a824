"""`attractor up` starts every service of this build and Ctrl-C leaves no process behind;
without `--restart` a service that dies is reported and left dead."""

from __future__ import annotations

import signal
import time
from pathlib import Path

from shared.launch.environment import child_env
from shared.launch.ports import free_endpoint, free_port
from shared.launch.processes import ProcessTree
from shared.launch.supervisor import Supervisor
from tests.support.up_run import UpRun, wait_for


def test_ctrl_c_on_up_leaves_no_process_behind(procs: Supervisor, tmp_path: Path):
    endpoint = free_endpoint()
    up = procs.spawn(
        [
            "-m",
            "shared.cli",
            "up",
            "--record",
            str(tmp_path / "up.mcap"),
            "--trainer-port",
            str(free_port()),
            "--data-dir",
            str(tmp_path / "trainer"),
        ],
        child_env(endpoint, isolated=True),
        "up",
    )
    deadline = time.monotonic() + 120
    while "attractor is up" not in procs.log("up"):
        assert up.poll() is None, procs.log("up")
        assert time.monotonic() < deadline, procs.log("up")
        time.sleep(0.2)
    tree = ProcessTree(up.pid)
    for _ in range(10):  # helpers a service starts a little later (a Meshcat server)
        tree.sample()
        time.sleep(0.1)
    assert len(tree.seen) >= 3, procs.log("up")  # the launcher, the hub, the recorder at least
    up.send_signal(signal.SIGINT)
    up.wait(60)
    log = procs.log("up")
    assert up.returncode == 0, log
    assert [p.pid for p in tree.alive()] == [], log
    assert "stack stopped" in log
    assert (tmp_path / "up.mcap").stat().st_size > 0


def test_without_restart_a_dead_simulator_is_reported_and_stays_dead(procs, tmp_path: Path):
    run = UpRun(procs, tmp_path, "--without", "trainer,tracker,viewer")
    w = run.watch
    wait_for(lambda: w.first(w.statuses, 0, lambda s: s.state == "idle"), "a status", run.log)
    killed = run.kill9("simulator")
    run.wait_logged("SERVICE DIED: simulator ", killed)
    run.wait_logged("simulator is not restarted", killed)
    # The controller holds on, stale, for as long as the simulator is gone: its own
    # account of the state's age passes 2 s with nothing restarted meanwhile.
    wait_for(lambda: _stale_for(w.after(w.statuses, killed), 2.0), "stale for 2 s", run.log)
    stale = w.first(w.statuses, killed, lambda s: s.state == "stale")
    held = w.after(w.commands, stale.at_ns)
    assert held and all(v == 0.0 for c in held for v in c.velocities)
    assert "restarted simulator" not in run.log()
    assert run.stop() == 1  # a service died on the way
    assert "stack stopped" in run.log()


def _stale_for(statuses: list, seconds: float) -> bool:
    """Whether a stale status says no joint state came for more than `seconds`."""
    ages = [
        float(s.detail.split("for ")[1].split(" ms")[0]) for s in statuses if s.state == "stale"
    ]
    return bool(ages) and max(ages) > seconds * 1e3
