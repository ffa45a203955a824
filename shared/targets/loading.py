"""Scenarios from a YAML/JSON file or from CLI options, checked by the same models."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from pydantic import TypeAdapter, ValidationError

from shared.sim.scene import SceneError, read_mapping
from shared.targets.scenario import KINDS, Scenario, ScenarioBase

_ADAPTER: TypeAdapter = TypeAdapter(Scenario)

# Where `attractor tracker --scenario KIND` puts the target when neither the options nor
# a task say: within reach of a table-top arm at the origin.
DEFAULT_CENTRE: tuple[float, float, float] = (0.45, 0.0, 0.25)


def defaults(kind: str, centre: tuple[float, float, float] = DEFAULT_CENTRE) -> dict[str, Any]:
    """What a kind uses for what the options leave out, laid out around `centre`."""

    def at(dx: float, dy: float, dz: float) -> tuple[float, float, float]:
        return (centre[0] + dx, centre[1] + dy, centre[2] + dz)

    return {
        "static": {"position": at(0, 0, 0)},
        # positions 1 to 4 of the paper's Fig. 21-I (the container shifted on the table:
        # level moves), every 2 s, ending at the centre
        "shifts": {
            "positions": [at(0, -0.15, 0), at(0.05, 0.1, 0), at(-0.05, 0.15, 0), at(0, 0, 0)],
            "times": [0.0, 2.0, 4.0, 6.0],
        },
        "line": {"start": at(0, -0.2, 0), "end": at(0, 0.2, 0), "speed": 0.05},
        "circle": {"center": at(0, 0, 0), "radius": 0.1, "speed": 0.05},
        "random-walk": {
            "start": at(0, 0, 0),
            "lower": at(-0.15, -0.2, -0.15),
            "upper": at(0.15, 0.2, 0.15),
        },
    }[kind]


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


def scenario_file(text: str) -> Path | None:
    """The file `--scenario TEXT` names, or None for a kind's name (or a misspelt one:
    no suffix and no such file, which `scenario_from_options` names the kinds for)."""
    if text in KINDS:
        return None
    path = Path(text)
    return None if not path.suffix and not path.exists() else path


def load_scenario(path: Path) -> ScenarioBase:
    try:
        data = read_mapping(path, "scenario file")
    except SceneError as exc:
        raise ScenarioError(str(exc)) from None
    return parse_scenario(data, str(path))


def scenario_from_options(
    kind: str,
    options: Mapping[str, Any],
    centre: tuple[float, float, float] = DEFAULT_CENTRE,
) -> ScenarioBase:
    """`kind` with the given options over its defaults around `centre` (a task's target,
    say); None values are left out."""
    if kind not in KINDS:
        raise ScenarioError(
            f"unknown scenario {kind!r}; known: {', '.join(KINDS)}, or a YAML/JSON file"
        )
    data = {**defaults(kind, centre), **{k: v for k, v in options.items() if v is not None}}
    return parse_scenario({"kind": kind, **data}, "--scenario " + kind)
