"""MCAP logs of the bus: a writer with small chunks, and a reader that survives damage.

One channel per key; a registered type gets a `jsonschema` schema from its pydantic model
(Foxglove's schema name where the message is one of theirs) and `json` messages; the
channel metadata names the type, so the reader decodes without knowing the prefix.
"""

from __future__ import annotations

import contextlib
import json
import logging
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

from mcap.reader import NonSeekingReader
from mcap.writer import MCAP0_MAGIC, CompressionType, Writer
from pydantic import BaseModel

from shared.bus.defaults import DEFAULT_CHUNK_BYTES
from shared.bus.messages import Message
from shared.bus.registry import Registry
from shared.foxglove.schemas_files import official_schema

log = logging.getLogger(__name__)

PROFILE = ""  # no ROS profile: plain json + jsonschema
LIBRARY = "attractor"
TYPE_METADATA = "attractor.type"


def json_schema(message_type: type[BaseModel]) -> bytes:
    """Foxglove's official schema for one of theirs, else the model's own."""
    name = getattr(message_type, "schema_name", "")
    official = official_schema(name) if name else None
    if official is not None:
        return official
    # Serialization mode: the schema describes what is on the wire, including the
    # computed `timestamp` / `frame_id` of pose messages that Foxglove reads.
    return json.dumps(message_type.model_json_schema(mode="serialization")).encode()


class LogWriter:
    """Writes bus messages to an MCAP file; one channel per key, registered on first use."""

    def __init__(
        self,
        path: Path | str,
        registry: Registry | None = None,
        *,
        chunk_bytes: int = DEFAULT_CHUNK_BYTES,
        metadata: dict[str, str] | None = None,
    ) -> None:
        self.path = Path(path)
        self.registry = registry or Registry()
        self._stream: IO[bytes] = open(self.path, "wb")  # noqa: SIM115 - closed in finish()
        self._writer = Writer(
            self._stream, chunk_size=chunk_bytes, compression=CompressionType.ZSTD
        )
        self._writer.start(profile=PROFILE, library=LIBRARY)
        if metadata:
            self._writer.add_metadata("attractor", metadata)
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self.messages = 0
        self._finished = False

    def channel(
        self, topic: str, message_type: type[Message] | None, encoding: str = "json"
    ) -> int:
        """The channel id of `topic`, registering it (and its schema) on first use."""
        channel_id = self._channels.get(topic)
        if channel_id is not None:
            return channel_id
        schema_id = 0  # MCAP's "no schema"
        metadata: dict[str, str] = {}
        if message_type is not None:
            name = message_type.mcap_schema_name()
            # Two types may share a Foxglove schema name (EE and target poses): key the
            # schema cache by class so each keeps its own, identical-named schema.
            cache_key = message_type.__qualname__
            if cache_key not in self._schemas:
                self._schemas[cache_key] = self._writer.register_schema(
                    name=name, encoding="jsonschema", data=json_schema(message_type)
                )
            schema_id = self._schemas[cache_key]
            metadata[TYPE_METADATA] = message_type.__name__
        channel_id = self._writer.register_channel(
            topic=topic, message_encoding=encoding, schema_id=schema_id, metadata=metadata
        )
        self._channels[topic] = channel_id
        return channel_id

    def write(
        self,
        topic: str,
        payload: bytes,
        *,
        log_time_ns: int,
        publish_time_ns: int,
        message_type: type[Message] | None,
        sequence: int = 0,
        encoding: str = "json",
    ) -> None:
        channel_id = self.channel(topic, message_type, encoding)
        self._writer.add_message(
            channel_id=channel_id,
            log_time=log_time_ns,
            data=payload,
            publish_time=publish_time_ns,
            sequence=sequence & 0xFFFFFFFF,  # MCAP's sequence field is u32
        )
        self.messages += 1

    def flush(self) -> None:
        """Close the current chunk and hand it to the OS (what a crash cannot take back)."""
        self._writer.flush()

    def finish(self) -> None:
        if self._finished:
            return
        self._finished = True
        try:
            self._writer.finish()
        finally:
            self._stream.close()

    def abandon(self) -> None:
        """Close the file without a summary (after a write error): readable up to there."""
        self._finished = True
        # The error that made us give up is already reported: ignore a second one.
        with contextlib.suppress(OSError):
            self._stream.close()

    def __enter__(self) -> LogWriter:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.finish()


@dataclass(frozen=True)
class LoggedMessage:
    topic: str
    log_time_ns: int
    publish_time_ns: int
    sequence: int
    data: bytes
    message: Message | None  # decoded when the channel names a registered type
    type_name: str | None
    schema_name: str | None = None  # the channel's MCAP schema (e.g. foxglove.SceneUpdate)


@dataclass
class ReadReport:
    """What reading a file found; `damaged` files yield everything before the damage."""

    messages: int = 0
    undecodable: int = 0
    damaged: bool = False
    error: str = ""
    per_topic: dict[str, int] = field(default_factory=dict)


def is_mcap(path: Path | str) -> bool:
    """Whether the file starts with MCAP's magic bytes (a damaged log still does)."""
    with open(path, "rb") as stream:
        return stream.read(len(MCAP0_MAGIC)) == MCAP0_MAGIC


class LogReader:
    """Typed iteration over an MCAP log in log-time order, tolerant of truncation.

    The seeking reader raises at once on a file without a valid summary (a crashed
    recorder), so this reads the stream record by record with the non-seeking reader,
    keeps every message before any damage, and sorts by log time (stable, so equal times
    keep file order). A whole file is held in memory: bus logs are small.
    """

    def __init__(self, path: Path | str, registry: Registry | None = None) -> None:
        self.path = Path(path)
        self.registry = registry or Registry()
        self.report = ReadReport()

    def scan(
        self, topics: Iterable[str] | None = None, *, decode: bool = True
    ) -> Iterator[LoggedMessage]:
        """Every message (of `topics`, if given) in file order, one at a time: a file of
        any size in little memory. `decode` False: `message` stays None (the bytes only).
        Counts into `report` as it goes; damage ends the scan, as in `messages`."""
        wanted = set(topics) if topics is not None else None
        types: dict[int, type[Message] | None] = {}
        with open(self.path, "rb") as stream:
            reader = NonSeekingReader(stream, validate_crcs=True)
            try:
                for schema, channel, message in reader.iter_messages(log_time_order=False):
                    if wanted is not None and channel.topic not in wanted:
                        continue
                    if channel.id not in types:
                        name = channel.metadata.get(TYPE_METADATA)
                        types[channel.id] = self.registry.type_by_name(name) if name else None
                    schema_name = schema.name if schema is not None else None
                    kind = types[channel.id] if decode else None
                    self.report.per_topic[channel.topic] = (
                        self.report.per_topic.get(channel.topic, 0) + 1
                    )
                    self.report.messages += 1
                    yield self._decode(channel.topic, message, kind, schema_name)
            except Exception as exc:
                # Truncation (McapError: EndOfFile) or corruption (CRC, zstd, struct
                # errors: the library raises many kinds): what came before is good.
                self.report.damaged = True
                self.report.error = f"{type(exc).__name__}: {exc}"

    def _decode(
        self,
        topic: str,
        message: object,
        message_type: type[Message] | None,
        schema_name: str | None = None,
    ) -> LoggedMessage:
        data: bytes = message.data  # type: ignore[attr-defined]
        decoded: Message | None = None
        if message_type is not None:
            try:
                decoded = message_type.model_validate_json(data)
            except ValueError:
                self.report.undecodable += 1
        return LoggedMessage(
            topic=topic,
            log_time_ns=message.log_time,  # type: ignore[attr-defined]
            publish_time_ns=message.publish_time,  # type: ignore[attr-defined]
            sequence=message.sequence,  # type: ignore[attr-defined]
            data=data,
            message=decoded,
            type_name=message_type.__name__ if message_type else None,
            schema_name=schema_name,
        )

    def messages(self, topics: Iterable[str] | None = None) -> Iterator[LoggedMessage]:
        """Every message (of `topics`, if given) in log-time order."""
        self.report = ReadReport()
        collected = list(self.scan(topics))
        collected.sort(key=lambda m: m.log_time_ns)
        if self.report.damaged:
            log.warning(
                "%s is damaged (%s): recovered %d messages before the damage on %d topics",
                self.path,
                self.report.error,
                len(collected),
                len(self.report.per_topic),
            )
        if self.report.undecodable:
            log.warning(
                "%s: %d messages did not match their schema", self.path, self.report.undecodable
            )
        yield from collected


def read_log(
    path: Path | str, registry: Registry | None = None
) -> tuple[list[LoggedMessage], ReadReport]:
    """All messages of a log in log-time order, with the report."""
    reader = LogReader(path, registry)
    messages = list(reader.messages())
    return messages, reader.report
