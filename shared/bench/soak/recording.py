"""A long recording read back to its end and checked complete, in little memory.

`attractor inspect`'s reader (`shared.bus.mcap_log.LogReader`) scanned in file order
(`scan`, without decoding), so that a recording of any size is read: messages per topic,
whether the file reads to its end (a clean close: no damage), its last message against
the time the stack was stopped, and the gaps of the state stream and the simulator's
clock within the soak's window. The controller's per-second health is summarised as
`attractor inspect` does (`shared.bus.inspection._health`).
"""

from __future__ import annotations

from pathlib import Path

from shared.bus.inspection import _health
from shared.bus.mcap_log import LogReader
from shared.bus.messages import LoopHealth, SimClock

# The bounds the recording is judged by.
STATE_GAP_S = 0.1  # between consecutive joint states' stamps (5 periods at 50 Hz)
CLOCK_MISSING_STEPS = 0  # `sim/clock` is lossless: not one step may be missing
LAST_MESSAGE_S = 5.0  # the file's last message no longer than this before the stop


def check_recording(
    path: Path, robot: str, window_ns: tuple[int, int], stopped_ns: int | None
) -> dict:
    """The recording's figures and verdict; `window_ns` the soak's wall-clock span (log
    times), `stopped_ns` when the stack was asked to stop."""
    if not path.is_file():
        return {"path": str(path), "readable": False, "error": "no file", "pass": False}
    reader = LogReader(path)
    state_topic = f"/robots/{robot}/joint_state"
    first = last = None
    state = _Gaps()
    state_wall = _Gaps()
    clock = _Clock()
    health: list[tuple[float, LoopHealth]] = []
    lo, hi = window_ns
    for m in reader.scan(decode=False):
        first = m.log_time_ns if first is None else first
        last = m.log_time_ns if last is None else max(last, m.log_time_ns)
        inside = lo <= m.log_time_ns <= hi
        if m.topic.endswith(state_topic):
            if inside:
                state.add(m.publish_time_ns)
                state_wall.add(m.log_time_ns)
        elif m.topic.endswith("/sim/clock"):
            if inside:
                clock.add(SimClock.model_validate_json(m.data))
        elif m.topic.endswith(f"/controllers/{robot}/health") and inside:
            health.append(((m.log_time_ns - lo) / 1e9, LoopHealth.model_validate_json(m.data)))
    report = reader.report
    size = path.stat().st_size
    span_s = (last - first) / 1e9 if first is not None and last is not None else 0.0
    summary = _health(health, [])
    out = {
        "path": path.name,
        "bytes": size,
        "mb": round(size / 1e6, 2),
        "mb_per_minute": round(size / 1e6 / (span_s / 60), 2) if span_s > 0 else None,
        "messages": report.messages,
        "topics": len(report.per_topic),
        "per_topic": dict(sorted(report.per_topic.items())),
        "duration_s": round(span_s, 1),
        "readable": not report.damaged,
        "error": report.error,
        # negative: before the stop was asked for; the recorder stops last, so about 0 or more
        "last_message_from_stop_s": (
            round((last - stopped_ns) / 1e9, 3) if stopped_ns and last else None
        ),
        "state": state.figures(STATE_GAP_S) | {"wall_max_gap_s": state_wall.max_gap_s()},
        "clock": clock.figures(),
        "health": summary.model_dump() if summary else None,
    }
    checks = [
        out["readable"],
        out["last_message_from_stop_s"] is not None
        and out["last_message_from_stop_s"] >= -LAST_MESSAGE_S,
        out["state"]["count"] > 0 and out["state"]["gaps_over_bound"] == 0,
        out["clock"]["count"] == 0 or out["clock"]["missing_steps"] <= CLOCK_MISSING_STEPS,
    ]
    return out | {"pass": all(checks)}


class _Gaps:
    """The largest step between consecutive stamps, and how many exceed a bound."""

    def __init__(self) -> None:
        self.count = 0
        self.last: int | None = None
        self.steps: list[int] = []

    def add(self, stamp_ns: int) -> None:
        if self.last is not None:
            self.steps.append(stamp_ns - self.last)
        self.last = stamp_ns
        self.count += 1

    def max_gap_s(self) -> float | None:
        return round(max(self.steps) / 1e9, 4) if self.steps else None

    def figures(self, bound_s: float) -> dict:
        over = sum(1 for s in self.steps if s > bound_s * 1e9)
        backwards = sum(1 for s in self.steps if s < 0)
        return {
            "count": self.count,
            "max_gap_s": self.max_gap_s(),
            "gaps_over_bound": over,
            "backwards": backwards,
        }


class _Clock:
    """The simulator's clock: steps counted, steps missing, simulated seconds covered."""

    def __init__(self) -> None:
        self.count = 0
        self.first: SimClock | None = None
        self.last: SimClock | None = None
        self.missing = 0

    def add(self, tick: SimClock) -> None:
        if self.last is not None and tick.step > self.last.step + 1:
            self.missing += tick.step - self.last.step - 1
        if self.first is None:
            self.first = tick
        self.last = tick
        self.count += 1

    def figures(self) -> dict:
        if self.first is None or self.last is None:
            return {"count": 0, "missing_steps": None, "sim_s": None}
        return {
            "count": self.count,
            "missing_steps": self.missing,
            "sim_s": round((self.last.sim_time_ns - self.first.sim_time_ns) / 1e9, 1),
        }
