"""Scenarios from a YAML/JSON file or from CLI options, checked by the same models."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from pydantic import TypeAdapter, ValidationError

from shared.sim.scene import SceneError, read_mapping
from shared.targets.scenario import KINDS, Scenario, ScenarioBase

_ADAPTER: TypeAdapter = TypeAdapter(Scenario)

# What `attractor tracker --scenario KIND` uses for what the options leave out: a
# target within reach of a table-top arm at the origin.
DEFAULTS: dict[str, dict[str, Any]] = {
    "static": {"position": (0.45, 0.0, 0.25)},
    "shifts": {
        # positions 1 to 4 of the paper's Fig. 21-I, every 2 s
        "positions": [(0.45, -0.15, 0.2), (0.45, 0.0, 0.3), (0.4, 0.15, 0.25), (0.5, 0.05, 0.15)],
        "times": [0.0, 2.0, 4.0, 6.0],
    },
    "line": {"start": (0.45, -0.2, 0.25), "end": (0.45, 0.2, 0.25), "speed": 0.05},
    "circle": {"center": (0.45, 0.0, 0.25), "radius": 0.1, "speed": 0.05},
    "random-walk": {
        "start": (0.45, 0.0, 0.25),
        "lower": (0.3, -0.2, 0.1),
        "upper": (0.6, 0.2, 0.4),
    },
}


class ScenarioError(ValueError):
    """A scenario that cannot be used; the message is one line for the user."""


def _one_line(exc: ValidationError) -> str:
    parts = []
    for error in exc.errors()[:3]:
        # Drop the union's tag from the location: "times", not "shifts.times".
        loc = [str(x) for x in error["loc"][1:]] if len(error["loc"]) > 1 else []
        field = ".".join(loc)
        if error["type"] == "missing":
            parts.append(f"missing field {field!r}")
        else:
            parts.append(f"{field + ': ' if field else ''}{error['msg']}")
    return "; ".join(parts)


def parse_scenario(data: Mapping[str, Any], where: str) -> ScenarioBase:
    kind = data.get("kind")
    if kind is None:
        raise ScenarioError(f"{where}: missing field 'kind' (one of {', '.join(KINDS)})")
    if kind not in KINDS:
        raise ScenarioError(f"{where}: unknown kind {kind!r}; known kinds: {', '.join(KINDS)}")
    try:
        return _ADAPTER.validate_python(dict(data))
    except ValidationError as exc:
        raise ScenarioError(f"{where}: {kind} scenario: {_one_line(exc)}") from None


def load_scenario(path: Path) -> ScenarioBase:
    try:
        data = read_mapping(path, "scenario file")
    except SceneError as exc:
        raise ScenarioError(str(exc)) from None
    return parse_scenario(data, str(path))


def scenario_from_options(kind: str, options: Mapping[str, Any]) -> ScenarioBase:
    """`kind` with the given options over DEFAULTS (None values are left out)."""
    if kind not in KINDS:
        raise ScenarioError(
            f"unknown scenario {kind!r}; known: {', '.join(KINDS)}, or a YAML/JSON file"
        )
    data = {**DEFAULTS[kind], **{k: v for k, v in options.items() if v is not None}}
    return parse_scenario({"kind": kind, **data}, "--scenario " + kind)
