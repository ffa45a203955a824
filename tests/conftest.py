"""Fixtures every test folder may use: processes started by the launcher's supervisor and
killed by pid at the end (`procs`, and `module_procs` for a module), a fresh bus endpoint
per test, its environment, the test's own session, and a hub on that endpoint."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from shared.bus.lifecycle import wait_for_services
from shared.bus.session import Bus
from shared.bus.settings import BusSettings
from shared.launch.environment import REPO, child_env
from shared.launch.ports import free_endpoint
from shared.launch.supervisor import Supervisor


def _supervisor(env: dict[str, str], log_dir: Path) -> Iterator[Supervisor]:
    """Each process's log in `log_dir` (`procs.log(name)`); what is left is killed."""
    supervisor = Supervisor(env, cwd=REPO, log_dir=log_dir)
    try:
        yield supervisor
    finally:
        supervisor.kill_all()


@pytest.fixture
def procs(tmp_path: Path, env: dict[str, str]) -> Iterator[Supervisor]:
    yield from _supervisor(env, tmp_path)


@pytest.fixture
def endpoint() -> str:
    return free_endpoint()


@pytest.fixture
def env(endpoint: str) -> dict[str, str]:
    return child_env(endpoint, isolated=True)


@pytest.fixture(scope="module")
def module_env() -> dict[str, str]:
    """A bus of its own for a module (no hub: the first service takes the endpoint)."""
    return child_env(free_endpoint(), isolated=True)


@pytest.fixture(scope="module")
def module_procs(tmp_path_factory, module_env: dict[str, str]) -> Iterator[Supervisor]:
    yield from _supervisor(module_env, tmp_path_factory.mktemp("procs"))


@pytest.fixture
def bus(endpoint: str) -> Iterator[Bus]:
    # The test's own session never takes the hub's port: the processes under test do.
    with Bus.open(BusSettings(connect=[endpoint], hub_fallback=False)) as b:
        yield b


@pytest.fixture
def hub(procs: Supervisor, env: dict[str, str], bus: Bus) -> None:
    """`attractor bus` on the test's endpoint, alive before the test starts."""
    procs.spawn(["-m", "shared.cli", "bus"], env, "hub")
    assert wait_for_services(bus, ["bus"], timeout_s=20), procs.log("hub")
