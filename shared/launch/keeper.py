"""What `attractor up` does while the stack runs: notice deaths, and with
`--restart on-failure` start the dead service again after its back-off.

Each death is logged by the supervisor with the service's last lines; the keeper adds
what happens next (restarting in N s, or not restarted), then when the restarted
process is alive on the bus again and how long the service was down.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

from shared.launch.restart import RestartPlan
from shared.launch.services import ServiceSpec, restart_spec
from shared.launch.stack import Stack
from shared.launch.supervisor import Running

log = logging.getLogger("launch")


@dataclass
class _Down:
    died_s: float
    running: Running | None = None  # the restarted process, until it is alive


@dataclass
class Keeper:
    """`plan` None: deaths are reported, nothing is restarted (the default)."""

    stack: Stack
    specs: dict[str, ServiceSpec]  # as first started, by service name
    plan: RestartPlan | None = None
    deaths: int = 0
    _down: dict[str, _Down] = field(default_factory=dict)

    def poll(self) -> None:
        """One look: report new deaths, start the restarts that are due, and say which
        restarted services are alive again."""
        supervisor = self.stack.supervisor
        for dead in supervisor.newly_dead():
            self.deaths += 1
            self._died(dead)
        now = time.monotonic()
        for name in self.plan.due(now) if self.plan is not None else []:
            dead = supervisor.find(name)
            assert dead is not None  # it died, so it was started
            running = supervisor.restart(dead, restart_spec(self.specs[name]))
            self._down[name].running = running
            log.info("restarted %s (pid %d)", name, running.pid)
        for name, down in list(self._down.items()):
            running = down.running
            if (
                running is not None
                and not running.exited()
                and self.stack.started_is_alive(running)
            ):
                log.info(
                    "%s is alive again (pid %d), %.1f s after it died",
                    name,
                    running.pid,
                    time.monotonic() - down.died_s,
                )
                del self._down[name]

    def _died(self, dead: Running) -> None:
        now = time.monotonic()
        failed = RestartPlan.restarts_after(dead.returncode)
        if self.plan is None or dead.name not in self.specs:
            would = " (`attractor up --restart on-failure` would)" if failed else ""
            log.error("%s is not restarted%s", dead.name, would)
            return
        if not failed:
            log.warning("%s ended by itself with code 0: not restarted", dead.name)
            return
        delay = self.plan.died(dead.name, dead.started_s, now)
        self._down.setdefault(dead.name, _Down(now)).running = None
        log.warning(
            "restarting %s in %.1f s (failure %d in a row)",
            dead.name,
            delay,
            self.plan.failures(dead.name),
        )

    def all_gone(self) -> bool:
        """Every service exited and none is due to restart: nothing left to keep."""
        running = self.stack.supervisor.running
        pending = self.plan is not None and self.plan.pending()
        return bool(running) and all(r.exited() for r in running) and not pending

    def summary(self) -> str:
        restarts = self.plan.restarts() if self.plan is not None else {}
        return ", ".join(f"{name} {n}x" for name, n in sorted(restarts.items()))
