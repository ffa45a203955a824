"""Where each robot's model comes from (a file, or the trainer over the bus) and hot swaps.

A swap is prepared entirely on the loader thread (fetch, parse, build the GMR terms and
the policy) and handed to the loop as one finished object, which the loop installs
between two ticks: the loop never waits for a model.
"""

from __future__ import annotations

import logging
import queue
import threading
from dataclasses import dataclass
from pathlib import Path

from shared.bus.messages import ModelEvent, ModelProvenance
from shared.bus.session import Bus
from shared.control import DSPolicy, UnsuitableModelError
from shared.distribution import LATEST, ModelNotFoundError, fetch_served
from shared.ds import ModelFileError, load_model, loads_model

log = logging.getLogger("services.controller")


class ModelSpecError(ValueError):
    """A `--model` value that is not NAME@ALIAS or NAME@VERSION."""


@dataclass(frozen=True)
class ModelSource:
    file: Path | None = None
    name: str = ""
    ref: str = ""  # an alias, a version number, or `latest`

    @classmethod
    def parse(cls, text: str) -> ModelSource:
        name, at, ref = text.partition("@")
        if not name or (at and not ref) or "/" in text:
            raise ModelSpecError(f"--model {text!r}: expected NAME@ALIAS or NAME@VERSION")
        return cls(name=name, ref=ref or LATEST)

    @property
    def label(self) -> str:
        return self.file.name if self.file is not None else f"{self.name}@{self.ref}"

    def follows(self, event: ModelEvent) -> bool:
        """Whether this source should move to the version the event announces."""
        if self.file is not None or event.name != self.name:
            return False
        if self.ref == LATEST:
            return event.event == "published"
        return event.event == "aliased" and event.alias == self.ref


@dataclass(frozen=True)
class PolicySettings:
    outside: str
    confidence_threshold: float | None

    def prepare(self, model, label: str, provenance: ModelProvenance) -> DSPolicy:
        policy = DSPolicy(model, label, self.outside, self.confidence_threshold)
        policy.provenance = provenance
        return policy


def load_file_policy(path: Path, settings: PolicySettings) -> DSPolicy:
    """ModelFileError or UnsuitableModelError name the problem."""
    model = load_model(path)
    provenance = ModelProvenance(name=path.name, ref="file", dataset=model.data_hash_)
    return settings.prepare(model, path.name, provenance)


def load_bus_policy(
    bus: Bus, source: ModelSource, ref: str | int, settings: PolicySettings, timeout_s: float
) -> DSPolicy:
    """ModelNotFoundError, ModelFileError or UnsuitableModelError name the problem.

    Labelled with the version behind the ref (`reach@3` for `reach@prod`) when the server
    names it, else with the ref."""
    served = fetch_served(bus, source.name, ref, timeout_s=timeout_s)
    model = loads_model(served.content, source=f"{source.name}@{ref}")
    version = ref if served.version is None else served.version
    provenance = ModelProvenance(
        name=source.name,
        version=int(version) if str(version).isdigit() else None,
        ref=source.ref,
        dataset=model.data_hash_,
    )
    return settings.prepare(model, f"{source.name}@{version}", provenance)


LOAD_ERRORS = (ModelNotFoundError, ModelFileError, UnsuitableModelError)


@dataclass(frozen=True)
class Swap:
    robot: int  # index into the loop's robots
    policy: DSPolicy | None
    error: str = ""  # why there is no policy


class ModelLoader:
    """A thread that turns model events into prepared swaps for the loop to install."""

    def __init__(
        self, bus: Bus, sources: list[ModelSource], settings: PolicySettings, timeout_s: float
    ) -> None:
        self.bus = bus
        self.sources = sources
        self.settings = settings
        self.timeout_s = timeout_s
        self.swaps: queue.SimpleQueue[Swap] = queue.SimpleQueue()
        self._events: queue.SimpleQueue[ModelEvent | None] = queue.SimpleQueue()
        self._thread = threading.Thread(target=self._run, name="model-loader", daemon=True)
        self._subscribers = [
            bus.subscribe(bus.keys.model_events(name), self._events.put)
            for name in sorted({s.name for s in sources if s.file is None})
        ]

    def start(self) -> None:
        self._thread.start()

    def stop(self) -> None:
        self._events.put(None)
        self._thread.join(timeout=self.timeout_s + 1.0)
        for subscriber in self._subscribers:
            subscriber.undeclare()

    def _run(self) -> None:
        while (event := self._events.get()) is not None:
            robots = [i for i, s in enumerate(self.sources) if s.follows(event)]
            if not robots:
                continue
            source = self.sources[robots[0]]
            try:
                policy = load_bus_policy(
                    self.bus, source, event.version, self.settings, self.timeout_s
                )
            except LOAD_ERRORS as exc:
                log.error("model %s@%d cannot be used: %s", event.name, event.version, exc)
                for i in robots:
                    self.swaps.put(Swap(i, None, f"model {event.name}@{event.version}: {exc}"))
                continue
            for i in robots:
                self.swaps.put(Swap(i, policy))
