"""The loop's health second by second: what a recording shows of how well the loop ran.

`TickRecorder` keeps a minute of ticks for the status; this keeps only the current
second, and hands its figures over (`take`) once the second is up, then starts afresh.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

WINDOW_S = 1.0


@dataclass(frozen=True)
class SecondFigures:
    """One window's figures: the process's ticks, and each robot's stale ticks and periods."""

    window_s: float
    ticks: int
    missed: int
    lateness_s: tuple[float | None, float | None, float | None]  # p50, p99, max
    compute_p99_s: float | None
    stale_ticks: list[int]
    stale_periods: list[int]

    @property
    def rate_hz(self) -> float | None:
        return self.ticks / self.window_s if self.window_s > 0 else None


@dataclass
class HealthWindow:
    """Accumulates ticks for `robots` robots; `take(now)` once per `window_s`."""

    robots: int
    window_s: float = WINDOW_S
    started_s: float | None = None
    _lateness: list[float] = field(default_factory=list)
    _compute: list[float] = field(default_factory=list)
    _missed_at_start: int = 0
    _stale_ticks: np.ndarray = field(init=False)
    _stale_periods: np.ndarray = field(init=False)
    _was_stale: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        self._stale_ticks = np.zeros(self.robots, dtype=int)
        self._stale_periods = np.zeros(self.robots, dtype=int)
        self._was_stale = np.zeros(self.robots, dtype=bool)

    def record(self, start_s: float, lateness_s: float, compute_s: float) -> None:
        if self.started_s is None:
            self.started_s = start_s
        self._lateness.append(lateness_s)
        self._compute.append(compute_s)

    def stale(self, robot: int, is_stale: bool) -> None:
        """Whether `robot` held for want of state at this tick."""
        if is_stale:
            self._stale_ticks[robot] += 1
            if not self._was_stale[robot]:
                self._stale_periods[robot] += 1
        self._was_stale[robot] = is_stale

    def take(self, now_s: float, missed_total: int) -> SecondFigures | None:
        """The window's figures once it is `window_s` old (else None), and a new window."""
        if self.started_s is None:
            self.started_s = now_s
        elapsed = now_s - self.started_s
        if elapsed < self.window_s:
            return None
        lateness, compute = np.array(self._lateness), np.array(self._compute)
        figures = SecondFigures(
            window_s=elapsed,
            ticks=len(lateness),
            missed=missed_total - self._missed_at_start,
            lateness_s=(
                (
                    float(np.percentile(lateness, 50)),
                    float(np.percentile(lateness, 99)),
                    float(lateness.max()),
                )
                if len(lateness)
                else (None, None, None)
            ),
            compute_p99_s=float(np.percentile(compute, 99)) if len(compute) else None,
            stale_ticks=self._stale_ticks.tolist(),
            stale_periods=self._stale_periods.tolist(),
        )
        self.started_s = now_s
        self._lateness, self._compute = [], []
        self._missed_at_start = missed_total
        self._stale_ticks[:] = 0
        self._stale_periods[:] = 0
        return figures
