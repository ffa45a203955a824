"""Real processes on a fresh bus endpoint per test: the bus tests' fixtures."""

from tests.bus.conftest import bus, endpoint, env, hub, procs  # noqa: F401
