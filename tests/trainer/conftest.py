"""Fixtures of the trainer tests: the bus ones are shared with tests/bus."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from bench.harness.procs import Procs, bus_env, free_port
from tests.bus.conftest import bus, endpoint, env, hub, procs  # noqa: F401 - pytest fixtures


@pytest.fixture(scope="module")
def module_procs(tmp_path_factory) -> Iterator[Procs]:
    p = Procs(tmp_path_factory.mktemp("procs"))
    try:
        yield p
    finally:
        p.cleanup()


@pytest.fixture(scope="module")
def module_env() -> dict[str, str]:
    """A bus of its own (no hub: the trainer takes the endpoint itself)."""
    return bus_env(f"tcp/127.0.0.1:{free_port()}")
