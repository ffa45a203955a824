"""Repeated timings summarised as a median and its spread (the machine is shared: one
timing alone says little), and percentiles of latency samples."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass

import numpy as np


@dataclass(frozen=True)
class Spread:
    """Median of repeated measurements with the lowest and highest of them."""

    median: float
    low: float
    high: float
    repeats: int

    @classmethod
    def of(cls, values: Sequence[float]) -> Spread:
        if len(values) == 0:
            raise ValueError("no values to summarise")
        v = np.asarray(values, dtype=float)
        return cls(float(np.median(v)), float(v.min()), float(v.max()), len(v))

    def as_dict(self) -> dict[str, float | int]:
        return asdict(self)


def time_call(fn: Callable[[], object], repeats: int, inner: int) -> Spread:
    """Seconds per call of `fn`: `repeats` timings of `inner` calls each."""
    fn()  # first call outside the timing (imports, caches)
    return Spread.of(timings(fn, repeats, inner))


def timings(fn: Callable[[], object], repeats: int, inner: int = 1) -> list[float]:
    """Seconds per call of `fn`, `repeats` times: each the mean over `inner` calls."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(inner):
            fn()
        times.append((time.perf_counter() - start) / inner)
    return times


def percentiles(samples: Sequence[float], scale: float = 1.0) -> dict[str, float | int]:
    """p50, p99 and max of `samples` times `scale`, and how many there were."""
    if len(samples) == 0:
        return {"count": 0}
    v = np.asarray(samples, dtype=float) * scale
    return {
        "count": len(v),
        "p50": float(np.percentile(v, 50)),
        "p99": float(np.percentile(v, 99)),
        "max": float(v.max()),
    }
