"""Records the bus into an MCAP log: the logic behind `attractor record` and the recorder.

Zenoh's callback only timestamps and enqueues each sample; one writer thread validates,
writes and closes a chunk at least every `flush_interval_s`, so a crash (kill -9) loses
about that much. Malformed payloads are counted and dropped; keys without a registered
type are still recorded, schemaless, with one warning per key.
"""

from __future__ import annotations

import json
import logging
import queue
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import zenoh

from shared.bus.defaults import DEFAULT_CHUNK_BYTES, DEFAULT_FLUSH_INTERVAL_S
from shared.bus.mcap_log import LogWriter
from shared.bus.session import Bus, describe_error

log = logging.getLogger(__name__)


@dataclass
class RecorderStats:
    received: int = 0
    written: int = 0
    malformed: int = 0
    deletes: int = 0
    unregistered: dict[str, int] = field(default_factory=dict)


@dataclass(frozen=True)
class _Received:
    key: str
    payload: bytes
    log_time_ns: int
    encoding: str
    is_put: bool


_STOP = None  # queue sentinel


def _worth_logging(count: int) -> bool:
    # A publisher gone wrong sends thousands of bad payloads: log the first few, then
    # every thousandth, with the running count.
    return count <= 10 or count % 1000 == 0


class Recorder:
    """Subscribes to `topics` (default: the whole prefix) and writes them to `path`."""

    def __init__(
        self,
        bus: Bus,
        path: Path | str,
        *,
        topics: list[str] | None = None,
        chunk_bytes: int = DEFAULT_CHUNK_BYTES,
        flush_interval_s: float = DEFAULT_FLUSH_INTERVAL_S,
    ) -> None:
        self.bus = bus
        self.path = Path(path)
        self.topics = topics or [bus.keys.everything()]
        self.flush_interval_s = flush_interval_s
        self.stats = RecorderStats()
        self._queue: queue.SimpleQueue[_Received | None] = queue.SimpleQueue()
        self._writer = LogWriter(
            self.path,
            bus.registry,
            chunk_bytes=chunk_bytes,
            metadata={"prefix": bus.keys.prefix, "topics": ",".join(self.topics)},
        )
        self._subscribers: list[zenoh.Subscriber] = []
        self.failure: Exception | None = None  # set when the writer thread had to give up
        self._thread = threading.Thread(target=self._write_loop, name="recorder-writer")

    def _on_sample(self, sample: zenoh.Sample) -> None:
        # On Zenoh's thread: stamp and hand over, nothing else.
        self._queue.put(
            _Received(
                key=str(sample.key_expr),
                payload=sample.payload.to_bytes(),
                log_time_ns=time.time_ns(),
                encoding=str(sample.encoding),
                is_put=sample.kind == zenoh.SampleKind.PUT,
            )
        )

    def start(self) -> None:
        self._thread.start()
        for topic in self.topics:
            self._subscribers.append(self.bus.subscribe_raw(topic, self._on_sample))
        log.info("recording %s to %s", ",".join(self.topics), self.path)

    def stop(self) -> RecorderStats:
        """Stop receiving, write what is queued, finish the file (its summary and index)."""
        for subscriber in self._subscribers:
            subscriber.undeclare()
        self._subscribers.clear()
        self._queue.put(_STOP)
        if self._thread.is_alive():
            self._thread.join()
        if self.failure is None:
            self._writer.finish()
        else:
            self._writer.abandon()
        s = self.stats
        log.info(
            "recorded %d messages to %s (%d received, %d malformed dropped, %d unregistered keys)",
            s.written,
            self.path,
            s.received,
            s.malformed,
            len(s.unregistered),
        )
        return s

    def _write_loop(self) -> None:
        last_flush = time.monotonic()
        pending = 0
        while True:
            try:
                item = self._queue.get(timeout=self.flush_interval_s)
            except queue.Empty:
                item = ...  # nothing new: fall through to the flush check
            if item is _STOP:
                return
            try:
                if isinstance(item, _Received):
                    pending += self._write(item)
                if pending and time.monotonic() - last_flush >= self.flush_interval_s:
                    self._writer.flush()
                    pending = 0
                    last_flush = time.monotonic()
            except Exception as exc:  # disk full, file gone: recording cannot go on
                # Any error: a writer thread that died silently would record nothing.
                log.error("writing %s failed: %s", self.path, exc)
                self.failure = exc
                return

    def _write(self, item: _Received) -> int:
        self.stats.received += 1
        if not item.is_put:
            self.stats.deletes += 1
            return 0
        relative = self.bus.keys.relative(item.key)
        route = self.bus.registry.route(relative) if relative is not None else None
        if route is None:
            return self._write_unregistered(item)
        try:
            message = route.message_type.model_validate_json(item.payload)
        except ValueError as exc:
            self.stats.malformed += 1
            if not _worth_logging(self.stats.malformed):
                return 0
            log.warning(
                "dropped malformed %s on %s (%d so far): %s",
                route.message_type.__name__,
                item.key,
                self.stats.malformed,
                describe_error(exc),
            )
            return 0
        self._writer.write(
            item.key,
            item.payload,
            log_time_ns=item.log_time_ns,
            publish_time_ns=message.header.stamp_ns,
            message_type=route.message_type,
            sequence=message.header.seq,
        )
        self.stats.written += 1
        return 1

    def _write_unregistered(self, item: _Received) -> int:
        count = self.stats.unregistered.get(item.key, 0)
        if count == 0:
            log.warning("no message type registered for %s: recording it schemaless", item.key)
        self.stats.unregistered[item.key] = count + 1
        publish_time, encoding = item.log_time_ns, "json"
        try:
            stamp = json.loads(item.payload).get("header", {}).get("stamp_ns")
            if isinstance(stamp, int) and stamp >= 0:
                publish_time = stamp
        except (ValueError, AttributeError):
            # Not a JSON object: keep the bytes, labelled with Zenoh's encoding.
            encoding = item.encoding
        self._writer.write(
            item.key,
            item.payload,
            log_time_ns=item.log_time_ns,
            publish_time_ns=publish_time,
            message_type=None,
            encoding=encoding,
        )
        self.stats.written += 1
        return 1


def record(
    bus: Bus,
    path: Path | str,
    stop: threading.Event,
    *,
    duration_s: float | None = None,
    topics: list[str] | None = None,
    chunk_bytes: int = DEFAULT_CHUNK_BYTES,
    flush_interval_s: float = DEFAULT_FLUSH_INTERVAL_S,
    on_ready: Callable[[], None] | None = None,
) -> RecorderStats:
    """Record until `stop` is set (or `duration_s` elapses); `on_ready` once subscribed."""
    recorder = Recorder(
        bus, path, topics=topics, chunk_bytes=chunk_bytes, flush_interval_s=flush_interval_s
    )
    recorder.start()
    deadline = None if duration_s is None else time.monotonic() + duration_s
    try:
        if on_ready is not None:
            on_ready()
        while not stop.wait(0.2):
            if recorder.failure is not None:
                raise recorder.failure
            if deadline is not None and time.monotonic() >= deadline:
                break
    finally:
        stats = recorder.stop()
    return stats
