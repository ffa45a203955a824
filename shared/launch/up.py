"""`attractor up`: the whole stack until Ctrl-C, with its logs in one terminal."""

from __future__ import annotations

import logging
import sys
from typing import IO

from shared.bus.settings import BusSettings
from shared.launch.environment import child_env
from shared.launch.keeper import Keeper
from shared.launch.restart import RestartPlan
from shared.launch.services import StackOptions, stack_services
from shared.launch.stack import (
    Stack,
    available,
    install_launcher_signals,
    launcher_settings,
    open_launcher_bus,
)
from shared.launch.supervisor import ServiceStartError, Supervisor

log = logging.getLogger("launch")

POLL_S = 0.2  # how often deaths are looked for: at most this late to notice one


def run_up(
    options: StackOptions,
    settings: BusSettings,
    commands: set[str],
    *,
    grace_s: float = 5.0,
    restart: str = "no",
    out: IO[str] | None = None,
) -> int:
    """Start every available service, stream logs until SIGINT/SIGTERM, stop them all.

    `restart` "on-failure": a service that dies is started again (`shared.launch.restart`).
    Returns 0 after a clean stop, 1 when a service failed to start, or died on the way
    and was not restarted.
    """
    out = out or sys.stdout
    stop, hurry = install_launcher_signals()
    specs = available(stack_services(options), commands)
    supervisor = Supervisor(child_env(launcher_settings(settings)), out, grace_s=grace_s)
    code = 0
    keeper: Keeper | None = None
    with open_launcher_bus(settings) as bus:
        stack = Stack(supervisor, bus, stop)
        try:
            stack.bring_up(specs)
            _print_banner(out, stack, options)
            plan = RestartPlan() if restart == "on-failure" else None
            keeper = Keeper(stack, {s.name: s for s in specs}, plan)
            while not stop.wait(POLL_S):
                keeper.poll()
                if keeper.deaths and plan is None:
                    code = 1
                if keeper.all_gone():
                    log.error("every service has exited; stopping")
                    break
        except ServiceStartError as exc:
            log.error("%s", exc)
            code = 1
        finally:
            report = supervisor.stop_all(hurry)
    if report.left_behind:
        code = 1
    notes = [f"SIGKILL: {', '.join(report.killed)}"] if report.killed else []
    notes += [f"restarted: {keeper.summary()}"] if keeper and keeper.summary() else []
    log.info("stack stopped%s", f" ({'; '.join(notes)})" if notes else "")
    return code


def _print_banner(out: IO[str], stack: Stack, options: StackOptions) -> None:
    lines = ["", "attractor is up. Ctrl-C stops every service."]
    viewer = stack.url_of("viewer")
    if viewer or "viewer" in stack.reused:
        lines.append(f"  viewer:  {viewer or '(already running; see its own log)'}")
    if stack.find("trainer") or "trainer" in stack.reused:
        lines.append(f"  trainer: {options.trainer_url}  (API docs at /docs)")
    if options.record:
        lines.append(f"  recording to {options.record}")
    out.write("\n".join(lines) + "\n\n")
    out.flush()
