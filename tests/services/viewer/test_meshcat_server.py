"""The Meshcat server process: bound to the host asked for, its URL read, gone with us."""

from __future__ import annotations

import os
import re
import signal
import time
import urllib.request
from pathlib import Path

import pytest

from shared.launch.environment import child_env
from shared.launch.supervisor import Supervisor
from shared.viewer.meshcat_server import MeshcatServer


def listening_addresses(port: int) -> set[str]:
    """Local addresses (hex, as /proc/net/tcp has them) listening on `port`."""
    found = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            local, state = line.split()[1], line.split()[3]
            address, hex_port = local.split(":")
            if int(hex_port, 16) == port and state == "0A":  # LISTEN
                found.add(address)
    return found


def test_web_port_on_loopback_only_and_url_reported() -> None:
    server = MeshcatServer.start()
    try:
        port = int(re.fullmatch(r"http://127\.0\.0\.1:(\d+)/static/", server.web_url).group(1))
        assert listening_addresses(port) == {"0100007F"}  # 127.0.0.1, not 0.0.0.0
        with urllib.request.urlopen(server.web_url, timeout=10) as page:
            assert b"meshcat" in page.read().lower()
        second = MeshcatServer.start()  # the port is taken: the next one, and it says so
        try:
            assert second.web_url != server.web_url
        finally:
            second.stop()
    finally:
        server.stop()
    assert server.process.poll() is not None


def test_server_ends_when_its_parent_is_killed(procs: Supervisor, tmp_path: Path) -> None:
    script = (
        "import time\n"
        "from shared.viewer.meshcat_server import MeshcatServer\n"
        "print(MeshcatServer.start().pid, flush=True)\n"
        "time.sleep(60)\n"
    )
    parent = procs.spawn(["-c", script], child_env("tcp/127.0.0.1:1", isolated=True), "parent")
    deadline = time.monotonic() + 30
    while not procs.log("parent").strip():
        assert time.monotonic() < deadline and parent.poll() is None, procs.log("parent")
        time.sleep(0.1)
    server_pid = int(procs.log("parent").split()[0])
    os.kill(parent.pid, signal.SIGKILL)  # no chance to stop its server itself
    parent.wait(5)
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline:
        try:
            os.kill(server_pid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.1)
    os.kill(server_pid, signal.SIGKILL)
    pytest.fail("the Meshcat server outlived its killed parent")
