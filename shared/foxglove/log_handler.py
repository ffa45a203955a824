"""A service's log lines on the bus as `foxglove.Log`, so recordings hold them too.

`emit` only queues the record: logging happens on the control loop's thread and on
Zenoh's, and neither should wait for a publish. One thread publishes, in order.
"""

from __future__ import annotations

import logging
import queue
import threading

from shared.bus.messages import Header
from shared.bus.session import Bus
from shared.foxglove.messages import LOG_LEVELS, Log

# Zenoh's own loggers would log about the publish of their own lines, without end.
SKIPPED = ("zenoh",)
FLUSH_S = 0.5  # on close, how long the queued lines may take to go out


class BusLogHandler(logging.Handler):
    """Publishes every record it gets on `logs/SERVICE`; `close()` sends what is queued."""

    def __init__(self, bus: Bus, service: str) -> None:
        super().__init__()
        self._publisher = bus.publisher(bus.keys.log(service))
        self._queue: queue.SimpleQueue[Log | None] = queue.SimpleQueue()
        self._seq = 0
        self._thread = threading.Thread(target=self._run, name="log-publisher", daemon=True)
        self._thread.start()

    def emit(self, record: logging.LogRecord) -> None:
        if record.name.startswith(SKIPPED):
            return
        try:
            message = record.getMessage()
            if record.exc_info and record.exc_info[0] is not None:
                message += "\n" + logging.Formatter().formatException(record.exc_info)
            self._queue.put(
                Log(
                    header=Header(stamp_ns=int(record.created * 1e9), seq=self._seq),
                    level=LOG_LEVELS.get(record.levelname, 0),
                    message=message,
                    name=record.name,
                    file=record.pathname,
                    line=record.lineno,
                )
            )
            self._seq += 1
        except Exception:  # logging must never take the service down
            self.handleError(record)

    def _run(self) -> None:
        while (line := self._queue.get()) is not None:
            try:
                self._publisher.put(line)
            except Exception:  # the session is closing: the rest cannot go out
                return

    def close(self) -> None:
        self._queue.put(None)
        self._thread.join(timeout=FLUSH_S)
        super().close()


def attach(bus: Bus, service: str) -> BusLogHandler:
    """Add the handler to the root logger (every logger of the process reaches it)."""
    handler = BusLogHandler(bus, service)
    logging.getLogger().addHandler(handler)
    return handler


def detach(handler: BusLogHandler) -> None:
    logging.getLogger().removeHandler(handler)
    handler.close()
