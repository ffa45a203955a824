"""Service lifecycle: stop on SIGTERM / SIGINT within 2 s, liveliness tokens, waiting.

A Zenoh session left open at exit hangs the process forever (DESIGN), so every service
runs inside `run_service`, which closes the session however the body ends, and a
watchdog that ends the process if closing itself gets stuck.
"""

from __future__ import annotations

import gc
import logging
import os
import signal
import socket
import threading
import time
from collections.abc import Callable, Iterable
from types import FrameType

import zenoh

from shared.bus.session import Bus, describe_error
from shared.bus.settings import BusSettings
from shared.foxglove.log_handler import attach as attach_log
from shared.foxglove.log_handler import detach as detach_log
from shared.switches import debugging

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
        # The watchdog thread needs the GIL; if a stuck native call holds it, the kernel's
        # default SIGALRM action still ends the process just after the deadline.
        signal.signal(signal.SIGALRM, signal.SIG_DFL)
        signal.setitimer(signal.ITIMER_REAL, deadline_s + 0.1)

    signal.signal(signal.SIGTERM, handler)
    signal.signal(signal.SIGINT, handler)
    return stop


def default_instance() -> str:
    return f"{socket.gethostname()}-{os.getpid()}".replace("/", "_")


def declare_alive(bus: Bus, service: str, instance: str | None = None) -> zenoh.LivelinessToken:
    """Declare this process's liveliness token; keep the result: dropping it undeclares.

    The token also vanishes when the session closes or the process dies.
    """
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


class ServiceContext:
    """What a service body gets: the bus, the stop event, and `ready()` to announce itself."""

    def __init__(self, bus: Bus, stop: threading.Event, service: str, instance: str | None):
        self.bus = bus
        self.stop = stop
        self.service = service
        self.instance = instance
        self._token: zenoh.LivelinessToken | None = None

    def ready(self) -> None:
        """Declare the liveliness token (once): others waiting for us may start now."""
        if self._token is None:
            self._token = declare_alive(self.bus, self.service, self.instance)


CLOSE_DEADLINE_S = 3.0  # within the launcher's 5 s grace before SIGKILL


def _exit_if_close_hangs(service: str, seconds: float = CLOSE_DEADLINE_S) -> threading.Timer:
    """Arm a watchdog for the session's close: once the body has returned nothing is left
    to save, and Zenoh's close has been seen to hang (the hub, as its peers drop at once),
    which would keep the process past its stop deadline until it is killed."""

    def give_up() -> None:
        log.warning(
            "%s: Zenoh session close took over %.0f s; exiting without it", service, seconds
        )
        logging.shutdown()
        os._exit(0)

    timer = threading.Timer(seconds, give_up)
    timer.daemon = True
    timer.start()
    return timer  # cancelled once the close returns


def run_service(
    service: str,
    body: Callable[[ServiceContext], None],
    settings: BusSettings | None = None,
    *,
    hub: str | None = None,
    instance: str | None = None,
    ready_at_start: bool = True,
) -> int:
    """Open the bus, run `body(ctx)`, always close the session; returns the exit code.

    `body` must return soon after `ctx.stop` is set. The liveliness token is declared
    before `body` runs, or, with `ready_at_start=False`, when the body calls `ctx.ready()`
    (after subscribing, say, so that whoever waits for it misses nothing).
    """
    stop = install_stop_handlers()
    try:
        bus = Bus.open(settings, hub=hub)
    except zenoh.ZError as exc:  # a taken port, a bad endpoint or config: one clear line
        reason = " ".join(str(exc).split(" at /")[0].split())  # one line (JSON5 errors span many)
        log.error("%s could not open its Zenoh session: %s", service, reason)
        return 2  # the environment (docs/cli.md: exit 2), not a failure while running
    watchdog: threading.Timer | None = None
    try:
        with bus:
            logs = attach_log(bus, service)  # the service's log lines, on the bus too
            ctx = ServiceContext(bus, stop, service, instance)
            if ready_at_start:
                ctx.ready()
            try:
                body(ctx)
            finally:
                detach_log(logs)
                watchdog = _exit_if_close_hangs(service)
    except Exception as exc:
        # A failure while running: exit 1 with one line; ATTRACTOR_DEBUG=1 shows where.
        if debugging():
            log.exception("%s failed", service)
        else:
            log.error("%s failed: %s: %s", service, type(exc).__name__, describe_error(exc))
        return 1
    finally:
        if watchdog is not None:
            watchdog.cancel()
        # The session is closed. The interpreter's teardown garbage-collects everything that
        # PyBullet, pinocchio, meshcat or trimesh loaded: seconds on a loaded machine, past
        # the exit deadline. Frozen objects are left out of those collections.
        gc.freeze()
    log.info("%s stopped", service)
    return 0
