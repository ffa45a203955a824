"""`attractor up` starts every service of this build and Ctrl-C leaves no process behind."""

from __future__ import annotations

import signal
import time
from pathlib import Path

from shared.launch.environment import child_env
from shared.launch.ports import free_endpoint, free_port
from shared.launch.processes import ProcessTree
from shared.launch.supervisor import Supervisor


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
