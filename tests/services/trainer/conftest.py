"""Fixtures of the trainer service tests (the bus ones are in tests/conftest.py)."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from shared.bench.procs import Procs, bus_env, free_port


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
