"""Datasets as uploaded: JSON, CSV or a teaching recording, validated, in one canonical form.

Structure (types, NaN, ragged rows, unknown fields) is checked by the pydantic models;
what a fit needs of the demonstrations (enough samples, increasing time stamps, one
dimension) by the learning core's own `validate`, so that both paths refuse the same
things with the same words.
"""

from __future__ import annotations

import json
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from shared.bus.mcap_log import is_mcap
from shared.ds.demos import (
    MIN_SAMPLES,
    DemoError,
    Demonstration,
    data_hash,
    read_demos_csv,
    validate,
)
from shared.registry.names import NAME_PATTERN
from shared.teach.extract import demos_from_log

Row = Annotated[list[float], Field(min_length=1)]


class DemoIn(BaseModel):
    """One demonstration: time stamps t (n,), positions x (n, d), optional velocities v."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    t: list[float] = Field(min_length=MIN_SAMPLES, description="s, increasing")
    x: list[Row] = Field(
        min_length=MIN_SAMPLES, description="positions, one row of d values per sample"
    )
    v: list[Row] | None = Field(default=None, description="velocities, like x")

    @model_validator(mode="after")
    def _rectangular(self) -> DemoIn:
        for field, rows in (("x", self.x), ("v", self.v or [])):
            widths = {len(row) for row in rows}
            if len(widths) > 1:
                raise ValueError(f"{field} is ragged: rows of {sorted(widths)} values")
        return self


class DatasetIn(BaseModel):
    """The JSON body of `POST /v1/datasets`."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)

    name: str = Field(pattern=NAME_PATTERN, description="a label for people; not unique")
    demos: list[DemoIn] = Field(min_length=1)


@dataclass
class ParsedDataset:
    name: str
    demos: list[Demonstration]
    content: bytes  # the canonical JSON stored on disk
    content_hash: str

    @property
    def dim(self) -> int:
        return self.demos[0].dim

    @property
    def n_samples(self) -> int:
        return sum(len(d.t) for d in self.demos)


class DatasetError(ValueError):
    """A dataset that cannot be learned from; `field` names where the fault is (body.demos)."""

    def __init__(self, field: str, message: str) -> None:
        super().__init__(f"{field}: {message}")
        self.field = field
        self.message = message


def from_model(dataset: DatasetIn, max_samples: int) -> ParsedDataset:
    demos = [Demonstration(t=d.t, x=d.x, v=d.v, label=i) for i, d in enumerate(dataset.demos)]
    return _finish(dataset.name, demos, max_samples, field="body.demos")


def from_csv(name: str, text: str, max_samples: int) -> ParsedDataset:
    try:
        demos = read_demos_csv(text, source="csv")
    except DemoError as error:
        raise DatasetError("body", str(error)) from None
    return _finish(name, demos, max_samples, field="body")


def from_mcap(
    name: str, content: bytes, robot: str, target: str, max_samples: int
) -> ParsedDataset:
    """Demonstrations taught in simulation (`attractor teach`): the robot's end-effector
    path in the target's frame between the teaching markers, as `demos-from-log` reads it."""
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "recording.mcap"
        path.write_bytes(content)
        if not is_mcap(path):
            raise DatasetError("body", "not an MCAP recording (no MCAP magic bytes)")
        try:
            demos = demos_from_log(path, robot, target)
        except ValueError as error:  # RecordingError: no such robot, target or markers
            raise DatasetError("body", str(error).replace(f"{path}: ", "")) from None
    return _finish(name, demos, max_samples, field="body")


def _finish(name: str, demos: list[Demonstration], max_samples: int, field: str) -> ParsedDataset:
    total = sum(len(d.t) for d in demos)
    if total > max_samples:
        raise DatasetError(field, f"{total} samples; this trainer takes at most {max_samples}")
    try:
        validate(demos)
    except DemoError as error:
        raise DatasetError(field, str(error)) from None
    return ParsedDataset(name, demos, canonical(demos), data_hash(demos))


def canonical(demos: list[Demonstration]) -> bytes:
    """The stored form: JSON of t, x and (given) v per demonstration, floats round-tripped."""
    out = []
    for demo in demos:
        item = {"t": demo.t.tolist(), "x": demo.x.tolist()}
        if demo.v is not None:
            item["v"] = demo.v.tolist()
        out.append(item)
    return json.dumps({"demos": out}).encode()


def load_canonical(content: bytes) -> list[Demonstration]:
    data = json.loads(content)
    return [
        Demonstration(
            t=np.asarray(d["t"]),
            x=np.asarray(d["x"]),
            v=None if d.get("v") is None else np.asarray(d["v"]),
            label=i,
        )
        for i, d in enumerate(data["demos"])
    ]
