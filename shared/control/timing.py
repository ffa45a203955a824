"""Loop timing: absolute deadlines (no drift) and per-tick statistics.

Deadlines are t0 + k * period, never "now + period", so small delays do not add up.
A tick that starts more than a whole period late skips the deadlines it missed (they are
counted) rather than running a burst of catch-up ticks on stale data.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class Deadlines:
    period_s: float
    start_s: float
    index: int = 0
    missed: int = 0

    @property
    def next_s(self) -> float:
        return self.start_s + self.index * self.period_s

    def advance(self, now_s: float) -> float:
        """Move past the current deadline; skips (and counts) any already passed by `now_s`."""
        self.index += 1
        behind = int((now_s - self.next_s) // self.period_s) + 1 if now_s > self.next_s else 0
        if behind > 0:
            self.index += behind
            self.missed += behind
        return self.next_s


@dataclass
class TickRecorder:
    """Period, lateness and compute time of the last `window` ticks, and running totals."""

    window: int = 3000  # one minute at 50 Hz
    ticks: int = 0
    missed: int = 0
    _lateness: np.ndarray = field(init=False)
    _compute: np.ndarray = field(init=False)
    _starts: np.ndarray = field(init=False)
    _max_lateness: float = 0.0
    _max_compute: float = 0.0

    def __post_init__(self) -> None:
        self._lateness = np.zeros(self.window)
        self._compute = np.zeros(self.window)
        self._starts = np.zeros(self.window)

    def record(self, start_s: float, lateness_s: float, compute_s: float) -> None:
        i = self.ticks % self.window
        self._starts[i], self._lateness[i], self._compute[i] = start_s, lateness_s, compute_s
        self._max_lateness = max(self._max_lateness, lateness_s)
        self._max_compute = max(self._max_compute, compute_s)
        self.ticks += 1

    def summary(self) -> dict[str, float | int | None]:
        """The fields of `TickStatistics`; percentiles over the window, maxima since start."""
        n = min(self.ticks, self.window)
        out: dict[str, float | int | None] = {
            "ticks": self.ticks,
            "missed": self.missed,
            "window": n,
        }
        if n == 0:
            return out
        lateness, compute = self._lateness[:n], self._compute[:n]
        starts = np.sort(self._starts[:n])
        out.update(
            period_mean_s=float(np.diff(starts).mean()) if n > 1 else None,
            lateness_p50_s=float(np.percentile(lateness, 50)),
            lateness_p99_s=float(np.percentile(lateness, 99)),
            lateness_max_s=self._max_lateness,
            compute_p50_s=float(np.percentile(compute, 50)),
            compute_p99_s=float(np.percentile(compute, 99)),
            compute_max_s=self._max_compute,
        )
        return out
