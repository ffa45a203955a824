"""Fixtures every test folder may use: processes ended by pid, a fresh bus endpoint per
test, its environment, the test's own session, and a hub on that endpoint."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from shared.bench.procs import Procs, bus_env, free_port
from shared.bus.lifecycle import wait_for_services
from shared.bus.session import Bus
from shared.bus.settings import BusSettings


@pytest.fixture
def procs(tmp_path: Path) -> Iterator[Procs]:
    p = Procs(tmp_path)
    try:
        yield p
    finally:
        p.cleanup()


@pytest.fixture
def endpoint() -> str:
    return f"tcp/127.0.0.1:{free_port()}"


@pytest.fixture
def env(endpoint: str) -> dict[str, str]:
    return bus_env(endpoint)


@pytest.fixture
def bus(endpoint: str) -> Iterator[Bus]:
    # The test's own session never takes the hub's port: the processes under test do.
    with Bus.open(BusSettings(connect=[endpoint], hub_fallback=False)) as b:
        yield b


@pytest.fixture
def hub(procs: Procs, env: dict[str, str], bus: Bus) -> None:
    """`attractor bus` on the test's endpoint, alive before the test starts."""
    procs.start(["-m", "shared.cli", "bus"], env, "hub")
    assert wait_for_services(bus, ["bus"], timeout_s=20), procs.log("hub")
