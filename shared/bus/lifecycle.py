"""Service lifecycle: stop on SIGTERM / SIGINT within 2 s, liveliness tokens, waiting.

A Zenoh session left open at exit hangs the process forever (DESIGN), so every service
runs inside `run_service`, which closes the session however the body ends, and a
watchdog that ends the process if closing itself gets stuck.
"""

from __future__ import annotations

import logging
import os
import signal
import socket
import threading
import time
from collections.abc import Callable, Iterable
from types import FrameType

from shared.bus.session import Bus
from shared.bus.settings import BusSettings

log = logging.getLogger(__name__)

# After the first signal, the process has this long to close before it is ended hard.
EXIT_DEADLINE_S = 1.8


def _hard_exit_after(seconds: float, code: int) -> None:
    def _run() -> None:
        time.sleep(seconds)
        log.error("did not stop within %.1f s of the signal; exiting hard", seconds)
        logging.shutdown()
        os._exit(code)

    threading.Thread(target=_run, name="exit-watchdog", daemon=True).start()


def install_stop_handlers(deadline_s: float = EXIT_DEADLINE_S) -> threading.Event:
    """An event set on SIGTERM or SIGINT; a second signal, or the deadline, exits hard.

    Must be called from the main thread (Python delivers signals there). The main thread
    should wait on the event (`stop.wait(timeout)`), not on a Zenoh `recv()`, so that the
    handler gets to run.
    """
    stop = threading.Event()

    def handler(signum: int, _frame: FrameType | None) -> None:
        if stop.is_set():
            os._exit(128 + signum)
        log.info("received %s, stopping", signal.Signals(signum).name)
        stop.set()
        _hard_exit_after(deadline_s, 128 + signum)

    signal.signal(signal.SIGTERM, handler)
    signal.signal(signal.SIGINT, handler)
    return stop


def default_instance() -> str:
    return f"{socket.gethostname()}-{os.getpid()}".replace("/", "_")


def declare_alive(bus: Bus, service: str, instance: str | None = None) -> object:
    """Declare this process's liveliness token; it vanishes when the session closes."""
    key = bus.keys.alive(service, instance or default_instance())
    token = bus.session.liveliness().declare_token(key)
    log.info("alive as %s", key)
    return token


def alive_services(bus: Bus, timeout_s: float = 1.0) -> dict[str, list[str]]:
    """Service name -> live instances, as the liveliness tokens tell."""
    found: dict[str, list[str]] = {}
    prefix = bus.keys.key("alive/")
    for reply in bus.session.liveliness().get(bus.keys.key("alive/**"), timeout=timeout_s):
        if reply.ok is None:
            continue
        rest = str(reply.ok.key_expr).removeprefix(prefix)
        service, _, instance = rest.partition("/")
        found.setdefault(service, []).append(instance)
    return found


def wait_for_services(
    bus: Bus,
    services: Iterable[str],
    timeout_s: float = 10.0,
    stop: threading.Event | None = None,
) -> bool:
    """True once every named service has a live instance; False on timeout or stop."""
    wanted = set(services)
    deadline = time.monotonic() + timeout_s
    while True:
        missing = wanted - set(alive_services(bus, timeout_s=0.5))
        if not missing:
            return True
        if time.monotonic() >= deadline or (stop is not None and stop.is_set()):
            log.warning("services not alive after %.1f s: %s", timeout_s, sorted(missing))
            return False
        time.sleep(0.1)


def run_service(
    service: str,
    body: Callable[[Bus, threading.Event], None],
    settings: BusSettings | None = None,
    *,
    hub: str | None = None,
    instance: str | None = None,
) -> int:
    """Open the bus, declare liveliness, run `body(bus, stop)`, always close the session.

    `body` must return soon after `stop` is set. Returns the process exit code.
    """
    stop = install_stop_handlers()
    try:
        with Bus.open(settings, hub=hub) as bus:
            token = declare_alive(bus, service, instance)
            try:
                body(bus, stop)
            finally:
                del token  # undeclared with the session anyway; kept alive until here
    except Exception:
        log.exception("%s failed", service)
        return 1
    log.info("%s stopped", service)
    return 0
