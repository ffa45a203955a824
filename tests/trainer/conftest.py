"""Fixtures of the trainer tests: the bus ones are shared with tests/bus."""

from tests.bus.conftest import bus, endpoint, env, hub, procs  # noqa: F401 - pytest fixtures
