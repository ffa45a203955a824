"""Replays an MCAP log on the bus with its original relative timing (or at full speed).

Payloads are republished byte for byte on their recorded keys, in log-time order.
"""

from __future__ import annotations

import logging
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import zenoh

from shared.bus.mcap_log import LogReader
from shared.bus.session import Bus, Publisher

log = logging.getLogger(__name__)


@dataclass
class ReplayReport:
    published: int = 0
    topics: int = 0
    duration_s: float = 0.0
    damaged: bool = False
    interrupted: bool = False


def _selected(topic: str, patterns: list[zenoh.KeyExpr] | None) -> bool:
    return patterns is None or any(p.intersects(zenoh.KeyExpr(topic)) for p in patterns)


def _wait_for_matches(publishers: list[Publisher], timeout_s: float, stop: threading.Event) -> None:
    # Samples put before a subscriber's declaration reaches us are simply not delivered:
    # give discovery a moment, until every topic has a subscriber or the timeout.
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and not stop.is_set():
        if all(p.matching for p in publishers):
            return
        stop.wait(0.02)


def replay(
    bus: Bus,
    path: Path | str,
    stop: threading.Event,
    *,
    rate: float | None = 1.0,
    topics: list[str] | None = None,
    settle_s: float = 2.0,
) -> ReplayReport:
    """Republish `path`; `rate` None means as fast as possible; `topics` are key exprs."""
    if rate is not None and rate <= 0:
        raise ValueError("rate must be positive")
    patterns = [zenoh.KeyExpr(t) for t in topics] if topics else None
    reader = LogReader(path, bus.registry)
    messages = [m for m in reader.messages() if _selected(m.topic, patterns)]
    report = ReplayReport(damaged=reader.report.damaged)
    publishers = {t: bus.raw_publisher(t) for t in dict.fromkeys(m.topic for m in messages)}
    report.topics = len(publishers)
    if not messages:
        log.warning("nothing to replay from %s", path)
        return report
    _wait_for_matches(list(publishers.values()), settle_s, stop)
    log.info(
        "replaying %d messages on %d topics from %s at %s",
        len(messages),
        len(publishers),
        path,
        "full speed" if rate is None else f"x{rate:g}",
    )
    first = messages[0].log_time_ns
    start = time.monotonic()
    for m in messages:
        if rate is not None:
            due = start + (m.log_time_ns - first) / 1e9 / rate
            delay = due - time.monotonic()
            if delay > 0 and stop.wait(delay):
                report.interrupted = True
                break
        if stop.is_set():
            report.interrupted = True
            break
        publishers[m.topic].put_raw(m.data)
        report.published += 1
    report.duration_s = time.monotonic() - start
    log.info("replayed %d messages in %.3f s", report.published, report.duration_s)
    return report
