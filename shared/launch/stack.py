"""Bringing the stack up on one bus: start what is not alive yet, wait for each in turn."""

from __future__ import annotations

import logging
import os
import signal
import threading
import time
from collections.abc import Iterable, Mapping
from types import FrameType

from shared.bus.lifecycle import alive_services
from shared.bus.session import Bus
from shared.bus.settings import BusSettings
from shared.launch.services import ServiceSpec
from shared.launch.supervisor import Running, Supervisor

log = logging.getLogger("launch")


def install_launcher_signals() -> tuple[threading.Event, threading.Event]:
    """(stop, hurry): the first SIGINT/SIGTERM sets `stop`, the second sets `hurry`.

    Unlike a service's handlers there is no hard-exit deadline: the launcher must live
    until its children are gone.
    """
    stop, hurry = threading.Event(), threading.Event()

    def handler(signum: int, _frame: FrameType | None) -> None:
        if stop.is_set():
            log.warning("second %s: not waiting any longer", signal.Signals(signum).name)
            hurry.set()
            return
        log.info("received %s, stopping the stack", signal.Signals(signum).name)
        stop.set()

    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)
    return stop, hurry


def child_env(settings: BusSettings, base: Mapping[str, str] | None = None) -> dict[str, str]:
    """The environment of every service: the launcher's, joined to the same bus.

    Every flag reads its ATTRACTOR_<FLAG> (shared.cli.parser), so the children see the
    launcher's choices; not ATTRACTOR_JSON, the launcher's own summary (`demo --json`),
    which every child writing its counts there would overwrite."""
    env = dict(os.environ if base is None else base)
    env.pop("ATTRACTOR_JSON", None)
    env["ATTRACTOR_ZENOH_CONNECT"] = ",".join(settings.connect)
    env["ATTRACTOR_PREFIX"] = settings.prefix
    if settings.config_file is not None:
        env["ATTRACTOR_ZENOH_CONFIG"] = str(settings.config_file)
    # The hub is started (or found) first: nobody else should try to take its port.
    env["ATTRACTOR_HUB_FALLBACK"] = "0"
    env.setdefault("PYTHONUNBUFFERED", "1")
    return env


def hub_endpoint(settings: BusSettings) -> str:
    endpoint = next((e for e in settings.connect if e.startswith("tcp/")), None)
    if endpoint is None:
        raise ValueError("the bus needs a tcp/HOST:PORT endpoint to connect to")
    return endpoint


def open_launcher_bus(settings: BusSettings) -> Bus:
    """The launcher's own session: it connects to the hub and never takes its port."""
    return Bus.open(settings.model_copy(update={"hub_fallback": False}))


def available(specs: Iterable[ServiceSpec], commands: set[str]) -> list[ServiceSpec]:
    """The specs whose command this build of the CLI has; the others are named once."""
    specs = list(specs)
    missing = [s.command for s in specs if s.command not in commands]
    if missing:
        log.warning("not started (not in this build, or left out): %s", ", ".join(missing))
    return [s for s in specs if s.command in commands]


class Stack:
    """The services of one bus: those this launcher started, and those it found running."""

    def __init__(self, supervisor: Supervisor, bus: Bus, stop: threading.Event) -> None:
        self.supervisor = supervisor
        self.bus = bus
        self.stop = stop
        self.reused: list[str] = []

    def is_alive(self, name: str) -> bool:
        return name in alive_services(self.bus, timeout_s=0.3)

    def started_is_alive(self, running: Running) -> bool:
        """Whether this very process has its token (instances are named HOST-PID)."""
        instances = alive_services(self.bus, timeout_s=0.3).get(running.name, [])
        return any(i.endswith(f"-{running.proc.pid}") for i in instances)

    def bring_up(self, specs: Iterable[ServiceSpec]) -> None:
        """Start each spec not already alive on the bus, stage by stage.

        Raises ServiceStartError when one exits or does not come alive in time.
        """
        stages: dict[int, list[ServiceSpec]] = {}
        for spec in specs:
            stages.setdefault(spec.stage, []).append(spec)
        for stage in sorted(stages):
            self.wait_ready(self.launch(stages[stage]))

    def launch(self, specs: Iterable[ServiceSpec]) -> list[Running]:
        """Start the specs not already alive, without waiting for them."""
        started = []
        for spec in specs:
            if spec.reuse and self.is_alive(spec.name):
                log.info("%s is already running on this bus: using it", spec.name)
                self.reused.append(spec.name)
                continue
            started.append(self.supervisor.start(spec))
        return started

    def wait_ready(self, started: Iterable[Running]) -> None:
        """Each of `started` alive, or ServiceStartError."""
        for running in started:
            self.supervisor.wait_ready(running, self.started_is_alive, self.stop)

    def find(self, name: str) -> Running | None:
        return next((r for r in self.supervisor.running if r.name == name), None)

    def url_of(self, name: str, timeout_s: float = 5.0) -> str | None:
        """The first http(s) URL a started service printed, waiting a little for it."""
        running = self.find(name)
        deadline = time.monotonic() + timeout_s
        while running is not None and not running.urls and time.monotonic() < deadline:
            if running.exited() or self.stop.is_set():
                break
            time.sleep(0.05)
        return running.urls[0] if running is not None and running.urls else None
