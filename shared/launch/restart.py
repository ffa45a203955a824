"""When `attractor up --restart on-failure` starts a dead service again: after a non-zero
exit or a signal, with a back-off per service, 1 s doubling to 30 s, back to 1 s once the
service had stayed up 60 s.

Pure bookkeeping on the caller's clock (`time.monotonic()` seconds), testable without
processes: the launcher reports each death (`died`) and asks which restarts are due.
"""

from __future__ import annotations

from dataclasses import dataclass, field

RESTART_POLICIES = ("no", "on-failure")


@dataclass(frozen=True)
class Backoff:
    """The delay before the n-th restart in a row: first_s * factor**(n-1), at most max_s.
    A service that ran `healthy_s` or longer before it died starts the count again."""

    first_s: float = 1.0
    factor: float = 2.0
    max_s: float = 30.0
    healthy_s: float = 60.0

    def delay_s(self, failures: int) -> float:
        return min(self.max_s, self.first_s * self.factor ** max(failures - 1, 0))


@dataclass
class _Record:
    failures: int = 0  # deaths in a row (reset by a healthy run)
    restarts: int = 0  # restarts in all
    due_s: float | None = None


@dataclass
class RestartPlan:
    """Each dead service's next restart time."""

    backoff: Backoff = field(default_factory=Backoff)
    _records: dict[str, _Record] = field(default_factory=dict)

    @staticmethod
    def restarts_after(returncode: int | None) -> bool:
        """On failure: a non-zero exit or a signal; a service that ended itself with 0
        meant to."""
        return returncode != 0

    def died(self, name: str, started_s: float, now_s: float) -> float:
        """Schedule `name`'s restart; the delay in seconds."""
        record = self._records.setdefault(name, _Record())
        if now_s - started_s >= self.backoff.healthy_s:
            record.failures = 0
        record.failures += 1
        delay = self.backoff.delay_s(record.failures)
        record.due_s = now_s + delay
        return delay

    def due(self, now_s: float) -> list[str]:
        """The services whose restart time has come (each returned once per death)."""
        names = [n for n, r in self._records.items() if r.due_s is not None and r.due_s <= now_s]
        for name in names:
            record = self._records[name]
            record.due_s = None
            record.restarts += 1
        return names

    def pending(self) -> bool:
        return any(r.due_s is not None for r in self._records.values())

    def failures(self, name: str) -> int:
        record = self._records.get(name)
        return record.failures if record is not None else 0

    def restarts(self) -> dict[str, int]:
        """Service -> times restarted, for those restarted at least once."""
        return {n: r.restarts for n, r in self._records.items() if r.restarts}
