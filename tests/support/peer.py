"""A helper service for the tests, run as `python -m tests.support.peer MODE ...`.

- `echo IN OUT`: republishes every message received on key IN onto key OUT;
- `publish KEY COUNT`: publishes COUNT joint states (position = [seq]) then lingers;
- `stuck`: a service whose body ignores the stop request (the watchdog must end it).
"""

from __future__ import annotations

import sys
import threading
import time

from shared.bus.lifecycle import declare_alive, run_service
from shared.bus.messages import JointState
from shared.bus.session import Bus
from shared.cli.bus_options import setup_logging


def echo(bus: Bus, stop: threading.Event, key_in: str, key_out: str) -> None:
    publisher = bus.publisher(key_out)
    inbox = bus.inbox(key_in)
    token = declare_alive(bus, "echo-ready")  # noqa: F841 - only now are we subscribed
    while not stop.is_set():
        message = inbox.get(timeout=0.1)
        if message is not None:
            publisher.put(message)


def publish(bus: Bus, stop: threading.Event, key: str, count: int) -> None:
    publisher = bus.publisher(key)
    for _ in range(count):
        header = publisher.header()
        publisher.put(JointState(header=header, names=["j"], position=[float(header.seq)]))
        time.sleep(0.001)
    token = declare_alive(bus, "publish-done")  # noqa: F841 - alive while kept
    stop.wait()


def main(argv: list[str]) -> int:
    setup_logging("INFO")
    mode, *rest = argv
    if mode == "echo":
        return run_service("echo", lambda ctx: echo(ctx.bus, ctx.stop, rest[0], rest[1]))
    if mode == "publish":
        return run_service("publish", lambda ctx: publish(ctx.bus, ctx.stop, rest[0], int(rest[1])))
    if mode == "stuck":
        return run_service("stuck", lambda ctx: time.sleep(3600))
    raise SystemExit(f"unknown mode {mode}")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
