"""The loop's health second by second: figures of one window, then a fresh one."""

from __future__ import annotations

import pytest

from shared.control.health import HealthWindow


def test_a_window_is_handed_over_once_a_second_and_starts_afresh():
    w = HealthWindow(robots=2)
    for i in range(50):
        w.record(start_s=i * 0.02, lateness_s=0.001 if i == 10 else 0.0001, compute_s=0.0002)
        w.stale(0, False)
        w.stale(1, 20 <= i < 25 or 30 <= i < 32)  # two stale periods, 7 ticks
    assert w.take(0.5, missed_total=0) is None  # not a second yet
    f = w.take(1.0, missed_total=2)
    assert (f.ticks, f.missed, f.rate_hz) == (50, 2, pytest.approx(50.0))
    assert f.lateness_s[2] == 0.001 and f.lateness_s[0] == pytest.approx(0.0001)
    assert f.stale_ticks == [0, 7] and f.stale_periods == [0, 2]
    w.record(1.0, 0.0, 0.0)
    again = w.take(2.0, missed_total=2)
    assert (again.ticks, again.missed, again.stale_ticks) == (1, 0, [0, 0])


def test_a_second_without_ticks_says_so():
    w = HealthWindow(robots=1)
    assert w.take(0.0, 0) is None
    f = w.take(1.5, 0)
    assert f.ticks == 0 and f.lateness_s == (None, None, None) and f.compute_p99_s is None
