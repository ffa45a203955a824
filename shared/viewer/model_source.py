"""Where the viewer gets a model, and what it draws of it (in the model's coordinates)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shared.ds.demos import load_demos
from shared.ds.model import StableDS, load_model
from shared.viewer.field import Streamlines, box_segments, region_box, streamlines

MAX_POINTS_PER_LINE = 80

ModelFetcher = Callable[[str], StableDS]  # "name@version" -> model; raises with a reason


class ModelUnavailableError(RuntimeError):
    """A model that cannot be fetched or read; the message says why, in one line."""


@dataclass(frozen=True)
class FieldDrawing:
    """A model's field, region and demonstrations, in the model's own coordinates."""

    label: str
    origin: np.ndarray  # the model's first attractor: where the target sits
    streamlines: np.ndarray  # (2m, 3) segment pairs
    region: np.ndarray | None  # (24, 3) segment pairs of region C
    demos: list[np.ndarray]
    note: str = ""  # what could not be drawn, for the status panel


def split_label(label: str) -> tuple[str, str]:
    """'reach@3' -> ('reach', '3'); 'reach@latest' -> ('reach', 'latest'); 'reach' -> latest."""
    name, _, version = label.partition("@")
    if not name:
        raise ModelUnavailableError(f"model {label!r}: no name")
    return name, version or "latest"


def file_fetcher(path: Path | str) -> ModelFetcher:
    """Every label answers with the same model file (`--model-file`)."""

    def fetch(_label: str) -> StableDS:
        try:
            return load_model(path)
        except ValueError as exc:
            raise ModelUnavailableError(str(exc)) from None

    return fetch


def load_demo_paths(path: Path | str) -> list[np.ndarray]:
    """Positions (n_i, d) of every demonstration in a CSV file."""
    return [np.asarray(demo.x, dtype=float) for demo in load_demos(path)]


def read_inputs(model_file: Path | str | None, demos: Path | str | None) -> list[np.ndarray] | None:
    """Check that a `--model-file` reads and read the `--demos`: bad input fails at start.

    Raises ValueError (ModelFileError, DemoError) with the file's problem in one line.
    """
    if model_file is not None:
        load_model(model_file)
    return load_demo_paths(demos) if demos is not None else None


def _thin(path: np.ndarray, limit: int = MAX_POINTS_PER_LINE) -> np.ndarray:
    if len(path) <= limit:
        return path
    index = np.unique(np.linspace(0, len(path) - 1, limit).round().astype(int))
    return path[index]


def field_drawing(model: StableDS, label: str, demos: list[np.ndarray] | None) -> FieldDrawing:
    """What the viewer draws of a 3-D model; a model of another dimension gets a note only."""
    origin = np.asarray(model.attractors[0], dtype=float)
    if model.dim != 3:
        note = f"model {label}: {model.dim}-D, not drawn in 3-D space"
        return FieldDrawing(label, np.zeros(3), np.zeros((0, 3)), None, [], note)
    box = region_box(model)
    if box is None:
        spread = np.abs(model.means_[:, :3] - origin).max(axis=0)
        box = (origin - spread, origin + spread)
    lines = Streamlines([_thin(p) for p in streamlines(model, *box).paths])
    notes = []
    usable = [d for d in demos or [] if d.ndim == 2 and d.shape[1] == 3]
    if demos is None:
        notes.append("no demonstrations shown (none in a model file; --demos CSV)")
    elif len(usable) < len(demos):
        notes.append(f"{len(demos) - len(usable)} demonstrations are not 3-D: not shown")
    return FieldDrawing(
        label=label,
        origin=origin,
        streamlines=lines.segments(),
        region=box_segments(*box) if region_box(model) is not None else None,
        demos=[_thin(d, 200) for d in usable],
        note="; ".join(notes),
    )


def bus_fetcher(bus, timeout_s: float = 3.0) -> ModelFetcher:
    """Labels answered by the models queryable (`models/{name}/{version|alias}`)."""
    from shared.distribution import fetch_model

    def fetch(label: str) -> StableDS:
        name, ref = split_label(label)
        try:
            return fetch_model(bus, name, ref, timeout_s=timeout_s)
        except (LookupError, ValueError) as exc:  # not served, or not a readable model
            raise ModelUnavailableError(str(exc).splitlines()[0]) from None

    return fetch
