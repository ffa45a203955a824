"""Medians with their spread, percentiles, and the bench plan's --robots parsing."""

import pytest

from shared.bench.runtime.plan import Plan
from shared.bench.spread import Spread, percentiles, time_call


def test_spread_is_the_median_with_the_extremes():
    s = Spread.of([3.0, 1.0, 2.0, 10.0])
    assert (s.median, s.low, s.high, s.repeats) == (2.5, 1.0, 10.0, 4)
    with pytest.raises(ValueError):
        Spread.of([])


def test_percentiles_scale_and_count():
    p = percentiles(list(range(101)), scale=1e-3)
    assert p["count"] == 101 and p["p50"] == pytest.approx(0.05) and p["max"] == 0.1
    assert p["p99"] == pytest.approx(0.099)
    assert percentiles([]) == {"count": 0}


def test_time_call_times_every_repeat():
    calls = []
    s = time_call(lambda: calls.append(1), repeats=3, inner=5)
    assert len(calls) == 1 + 15 and s.repeats == 3 and 0 < s.low <= s.median <= s.high


def test_plan_robot_counts():
    assert Plan.of(False).robots == (1, 10, 50, 100, 200)
    assert Plan.of(True, "2,4").robots == (2, 4)
    for bad in ("a,b", "0,5"):
        with pytest.raises(ValueError, match="--robots"):
            Plan.of(False, bad)
