"""The session factory and typed publish / subscribe on top of Zenoh.

`Bus.open(settings)` opens one Zenoh session; close it (use `with`): a process that
declared a subscriber and exits without closing its session hangs forever (DESIGN).
"""

from __future__ import annotations

import logging
import queue
import threading
from collections.abc import Callable
from dataclasses import dataclass
from typing import Generic, TypeVar

import zenoh
from pydantic import ValidationError

from shared.bus.keys import Keys
from shared.bus.messages import Header, Message
from shared.bus.registry import Registry
from shared.bus.settings import BusSettings
from shared.bus.zenoh_config import zenoh_config

log = logging.getLogger(__name__)

M = TypeVar("M", bound=Message)

JSON = zenoh.Encoding.APPLICATION_JSON


def describe_error(exc: Exception) -> str:
    """One line for a log: pydantic's own message spans several."""
    if isinstance(exc, ValidationError):
        parts = [f"{'.'.join(map(str, e['loc'])) or 'payload'}: {e['msg']}" for e in exc.errors()]
        return "; ".join(parts[:3]) + ("; ..." if len(parts) > 3 else "")
    return str(exc).splitlines()[0] if str(exc) else type(exc).__name__


@dataclass(frozen=True)
class Answer:
    """A query's answer with an attachment: metadata beside the payload (the version
    behind an alias, say). A plain `bytes` answer has none; askers that do not read
    attachments get the same payload either way."""

    payload: bytes
    attachment: bytes | None = None


class UnknownKeyError(KeyError):
    """A key that the registry maps to no message type."""


class Publisher(Generic[M]):
    """Publishes messages of one type on one key; `header()` stamps the next message."""

    def __init__(self, publisher: zenoh.Publisher, message_type: type[M]) -> None:
        self._publisher = publisher
        self.message_type = message_type
        self._seq = 0
        self._lock = threading.Lock()  # seq may be taken from several threads

    @property
    def key(self) -> str:
        return str(self._publisher.key_expr)

    @property
    def matching(self) -> bool:
        """Whether any subscriber currently matches this key."""
        status = self._publisher.matching_status
        return bool(getattr(status, "matching", status))

    def header(self, frame_id: str = "") -> Header:
        """A header stamped now with this publisher's next sequence number."""
        with self._lock:
            seq, self._seq = self._seq, self._seq + 1
        return Header.now(seq=seq, frame_id=frame_id)

    def put(self, message: M) -> None:
        if not isinstance(message, self.message_type):
            raise TypeError(f"{self.key} carries {self.message_type.__name__}, not {message!r}")
        self._publisher.put(message.model_dump_json().encode(), encoding=JSON)

    def put_raw(self, payload: bytes) -> None:
        """Publish bytes as they are (the replayer reproduces recordings byte for byte)."""
        self._publisher.put(payload, encoding=JSON)


class Latest(Generic[M]):
    """The most recent message on a key (a ring channel of one: older ones are dropped)."""

    def __init__(self, subscriber: zenoh.Subscriber, message_type: type[M]) -> None:
        self._subscriber = subscriber
        self.message_type = message_type
        self._value: M | None = None
        self.errors = 0

    def take(self) -> M | None:
        """The message received since the last call, or None if there is none."""
        sample = self._subscriber.try_recv()
        if sample is None:
            return None
        message = _decode(self.message_type, sample)
        if message is None:
            self.errors += 1
            return None
        self._value = message
        return message

    @property
    def value(self) -> M | None:
        """The latest message seen so far (new or not), or None before the first."""
        self.take()
        return self._value


class Inbox(Generic[M]):
    """Every message on a key, in order (lossless: an unbounded queue, never dropped).

    Zenoh's callback only enqueues the raw sample; decoding happens in `get()` on the
    consumer's thread, so Zenoh's threads are never held up.
    """

    def __init__(self, message_type: type[M]) -> None:
        self.message_type = message_type
        self._queue: queue.SimpleQueue[zenoh.Sample] = queue.SimpleQueue()
        self.errors = 0
        self.subscriber: zenoh.Subscriber | None = None  # kept so it lives as long as we do

    def _on_sample(self, sample: zenoh.Sample) -> None:
        self._queue.put(sample)

    def get(self, timeout: float | None = None) -> M | None:
        """The next message; None on timeout. Malformed payloads are counted and skipped."""
        while True:
            try:
                sample = self._queue.get(timeout=timeout)
            except queue.Empty:
                return None
            message = _decode(self.message_type, sample)
            if message is not None:
                return message
            self.errors += 1

    def qsize(self) -> int:
        return self._queue.qsize()


class Bus:
    """One open Zenoh session with the key builder and the type registry."""

    def __init__(self, session: zenoh.Session, settings: BusSettings, registry: Registry) -> None:
        self.session = session
        self.settings = settings
        self.keys = Keys(settings.prefix)
        self.registry = registry

    @classmethod
    def open(
        cls,
        settings: BusSettings | None = None,
        *,
        hub: str | None = None,
        registry: Registry | None = None,
    ) -> Bus:
        """Open a session (`hub`: run as the hub, listening on that endpoint)."""
        settings = settings or BusSettings.from_env()
        config = zenoh_config(settings, hub=hub)
        session = zenoh.open(config)
        log.info(
            "zenoh session %s open (%s)",
            session.zid(),
            f"hub on {hub}" if hub else f"connect {','.join(settings.connect)}",
        )
        return cls(session, settings, registry or Registry())

    def close(self) -> None:
        if not self.session.is_closed():
            self.session.close()
            log.info("zenoh session closed")

    def __enter__(self) -> Bus:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()

    def message_type(self, key: str) -> type[Message]:
        relative = self.keys.relative(key)
        route = self.registry.route(relative) if relative is not None else None
        if route is None:
            raise UnknownKeyError(f"no message type registered for key {key!r}")
        return route.message_type

    def lossless(self, key: str) -> bool:
        relative = self.keys.relative(key)
        route = self.registry.route(relative) if relative is not None else None
        return True if route is None else route.lossless

    def publisher(self, key: str, *, lossless: bool | None = None) -> Publisher[Message]:
        """A typed publisher; congestion control BLOCK on lossless routes, else DROP."""
        message_type = self.message_type(key)
        block = self.lossless(key) if lossless is None else lossless
        publisher = self.session.declare_publisher(
            key,
            encoding=JSON,
            congestion_control=(
                zenoh.CongestionControl.BLOCK if block else zenoh.CongestionControl.DROP
            ),
        )
        return Publisher(publisher, message_type)

    def raw_publisher(self, key: str) -> Publisher[Message]:
        """A lossless publisher of pre-serialised payloads on any key (for replay)."""
        publisher = self.session.declare_publisher(
            key, encoding=JSON, congestion_control=zenoh.CongestionControl.BLOCK
        )
        return Publisher(publisher, Message)

    def latest(self, key: str) -> Latest[Message]:
        """Latest-value subscription (for state and targets)."""
        subscriber = self.session.declare_subscriber(key, zenoh.handlers.RingChannel(1))
        return Latest(subscriber, self.message_type(key))

    def inbox(self, key: str) -> Inbox[Message]:
        """Lossless, ordered subscription (for commands and events)."""
        inbox = Inbox(self.message_type(key))
        inbox.subscriber = self.session.declare_subscriber(key, inbox._on_sample)
        return inbox

    def subscribe(
        self,
        key: str,
        callback: Callable[[Message], None],
        *,
        on_error: Callable[[str, Exception], None] | None = None,
    ) -> zenoh.Subscriber:
        """Calls `callback(message)` on Zenoh's thread for each message: it must not block."""
        message_type = self.message_type(key)

        def on_sample(sample: zenoh.Sample) -> None:
            try:
                message = message_type.model_validate_json(sample.payload.to_bytes())
            except ValueError as exc:
                if on_error is not None:
                    on_error(str(sample.key_expr), exc)
                else:
                    log.warning(
                        "dropped malformed %s on %s: %s",
                        message_type.__name__,
                        sample.key_expr,
                        describe_error(exc),
                    )
                return
            try:
                callback(message)
            except Exception:
                # An exception must not escape into Zenoh's thread; log it and go on.
                log.exception("subscriber callback on %s failed", sample.key_expr)

        return self.session.declare_subscriber(key, on_sample)

    def subscribe_raw(self, key: str, callback: Callable[[zenoh.Sample], None]) -> zenoh.Subscriber:
        """Every sample under `key` (wildcards allowed), undecoded: for the recorder."""
        return self.session.declare_subscriber(key, callback)

    def serve(self, key: str, answer: Callable[[str], bytes | Answer | None]) -> zenoh.Queryable:
        """Answer queries on `key` with `answer(queried_key)`: JSON bytes (or an `Answer`
        with an attachment), or None for none.

        For the models queryable (`keys.model(name, version)`). `answer` runs on Zenoh's
        thread: keep it quick (serve from memory or a small file).
        """

        def on_query(query: zenoh.Query) -> None:
            with query:  # finalises the query when done, so the asker stops waiting
                try:
                    result = answer(str(query.key_expr))
                except Exception as exc:
                    log.exception("answering %s failed", query.key_expr)
                    query.reply_err(describe_error(exc).encode())
                    return
                if isinstance(result, Answer):
                    query.reply(
                        query.key_expr, result.payload, encoding=JSON, attachment=result.attachment
                    )
                elif result is not None:
                    query.reply(query.key_expr, result, encoding=JSON)

        return self.session.declare_queryable(key, on_query)

    def fetch(self, key: str, timeout_s: float = 2.0) -> bytes | None:
        """The first successful answer to a query on `key`, or None (no answer in time)."""
        answer = self.fetch_answer(key, timeout_s)
        return None if answer is None else answer.payload

    def fetch_answer(self, key: str, timeout_s: float = 2.0) -> Answer | None:
        """The first successful answer to a query on `key` with its attachment, or None."""
        for reply in self.session.get(key, timeout=timeout_s):
            if reply.ok is not None:
                attachment = reply.ok.attachment
                return Answer(
                    reply.ok.payload.to_bytes(),
                    None if attachment is None else attachment.to_bytes(),
                )
            log.warning(
                "query %s answered with an error: %s",
                key,
                reply.err.payload.to_string() if reply.err else "?",
            )
        return None


def _decode(message_type: type[M], sample: zenoh.Sample) -> M | None:
    """The sample's message, or None (with a warning) when its payload is malformed."""
    try:
        return message_type.model_validate_json(sample.payload.to_bytes())
    except ValueError as exc:
        log.warning(
            "dropped malformed %s on %s: %s",
            message_type.__name__,
            sample.key_expr,
            describe_error(exc),
        )
        return None
