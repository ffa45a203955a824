"""Model distribution over the bus: serve model files, announce versions, fetch by name.

The trainer serves the queryable `models/{name}/{version or alias}` (answering with the
model file's JSON, byte for byte the artifact, with the version it resolved the ref to
as the reply's attachment, `{"version": N}`) and announces each version and alias move
as a `ModelEvent` on `models/{name}/events`. A controller on another host fetches a model
with `fetch_model(bus, name, ref)` (or `fetch_served(...)` for the version too) and
needs no HTTP access.

This module joins the bus to the learning core, so that `shared.bus` stays independent
of `shared.ds`.
"""

from __future__ import annotations

import json
import logging
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

import zenoh

from shared.bus.messages import ModelEvent
from shared.bus.session import Answer, Bus, Publisher
from shared.ds.model import StableDS, loads_model

log = logging.getLogger(__name__)

# A ref is a version number, an alias, or this word for the highest version.
LATEST = "latest"
EVENTS = "events"  # the last key segment of the events topic: never a version or alias


@dataclass(frozen=True)
class ServedModel:
    content: bytes  # the model file
    version: int | None = None  # the version the ref resolved to; None: the server did not say


ModelLookup = Callable[[str, str], bytes | ServedModel | None]


class ModelNotFoundError(LookupError):
    """No service answered with the model (unknown name or ref, or no trainer running)."""


def parse_ref(ref: int | str) -> int | str:
    """A version number as an int, anything else (an alias, `latest`) as it is."""
    text = str(ref)
    return int(text) if text.isdigit() else text


def serve_models(bus: Bus, lookup: ModelLookup) -> zenoh.Queryable:
    """Answer `models/{name}/{ref}` queries with `lookup(name, ref)` (model JSON or None).

    `lookup` runs on Zenoh's thread: it should read a small file or memory, nothing more.
    A `ServedModel` with a version sends that version along (the reply's attachment).
    """
    head = bus.keys.key("models/")

    def answer(key: str) -> bytes | Answer | None:
        name, _, ref = key.removeprefix(head).partition("/")
        if not name or not ref or "/" in ref or ref == EVENTS:
            return None
        served = lookup(name, ref)
        if isinstance(served, ServedModel):
            if served.version is None:
                return served.content
            return Answer(served.content, json.dumps({"version": served.version}).encode())
        return served

    return bus.serve(bus.keys.key("models/*/*"), answer)


DemoPaths = list[list[list[float]]]  # per demonstration, its positions (n_i, d)
DatasetLookup = Callable[[str], DemoPaths | None]


def serve_datasets(bus: Bus, lookup: DatasetLookup) -> zenoh.Queryable:
    """Answer `datasets/{data_hash}` with the demonstrations' positions, as JSON
    `{"paths": [[[x, y, z], ...], ...]}`: what a model's drawing shows it learned from."""
    head = bus.keys.key("datasets/")

    def answer(key: str) -> bytes | None:
        paths = lookup(key.removeprefix(head))
        return None if paths is None else json.dumps({"paths": paths}).encode()

    return bus.serve(bus.keys.key("datasets/*"), answer)


def fetch_demo_paths(bus: Bus, data_hash: str, timeout_s: float = 1.0) -> list | None:
    """The demonstrations' positions of the dataset with `data_hash`, or None (no trainer
    holds it, or none answered in time)."""
    payload = bus.fetch(bus.keys.dataset(data_hash), timeout_s=timeout_s)
    if payload is None:
        return None
    try:
        return json.loads(payload)["paths"]
    except (ValueError, KeyError, TypeError):
        log.warning('dataset %s: the answer is not {"paths": ...}', data_hash[:16])
        return None


class ModelAnnouncer:
    """Publishes `ModelEvent`s, one lossless publisher per model name."""

    def __init__(self, bus: Bus) -> None:
        self.bus = bus
        self._publishers: dict[str, Publisher] = {}
        self._lock = threading.Lock()  # announcements come from several threads

    def announce(
        self,
        name: str,
        version: int,
        event: str,
        alias: str = "",
        data_hash: str = "",
    ) -> ModelEvent:
        with self._lock:
            publisher = self._publishers.get(name)
            if publisher is None:
                publisher = self.bus.publisher(self.bus.keys.model_events(name))
                self._publishers[name] = publisher
            message = ModelEvent(
                header=publisher.header(),
                name=name,
                version=version,
                event=event,
                alias=alias,
                key=self.bus.keys.model(name, alias or version),
                data_hash=data_hash,
            )
            publisher.put(message)
        log.info("model %s version %d %s%s", name, version, event, f" as {alias}" if alias else "")
        return message


def fetch_model_bytes(
    bus: Bus, name: str, ref: int | str = LATEST, timeout_s: float = 2.0
) -> bytes:
    """The model file of `name` at `ref` (version, alias or `latest`), as served."""
    return fetch_served(bus, name, ref, timeout_s).content


def fetch_served(
    bus: Bus, name: str, ref: int | str = LATEST, timeout_s: float = 2.0
) -> ServedModel:
    """The model file of `name` at `ref` and the version behind the ref when the server
    names it (a server from before versions were attached does not: None).

    Asks again until `timeout_s`: a session that has just opened may not yet be linked
    to the trainer's, and a query then finds no one to answer it.
    """
    key = bus.keys.model(name, ref)
    deadline = time.monotonic() + timeout_s
    while True:
        remaining = deadline - time.monotonic()
        answer = bus.fetch_answer(key, timeout_s=max(0.05, min(remaining, 1.0)))
        if answer is not None:
            return ServedModel(answer.payload, _attached_version(answer.attachment))
        if time.monotonic() >= deadline:
            raise ModelNotFoundError(f"no model {name}@{ref} on the bus (within {timeout_s:g} s)")
        time.sleep(0.05)


def _attached_version(attachment: bytes | None) -> int | None:
    if attachment is None:
        return None
    try:
        version = json.loads(attachment).get("version")
    except (ValueError, AttributeError):
        log.warning("ignored a model reply's unreadable attachment %r", attachment[:80])
        return None
    return version if isinstance(version, int) and not isinstance(version, bool) else None


def fetch_model(bus: Bus, name: str, ref: int | str = LATEST, timeout_s: float = 2.0) -> StableDS:
    """The model `name` at `ref`, loaded; ModelNotFoundError, or ModelFileError if malformed."""
    return loads_model(fetch_model_bytes(bus, name, ref, timeout_s), source=f"{name}@{ref}")
