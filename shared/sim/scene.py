"""What goes into the simulated scene besides the plane and the robots: task objects
and the objects of a scene file. The tracker's camera builds the same objects."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Sequence
from pathlib import Path

import yaml

from shared.robots.catalogue import RobotSpec
from shared.robots.scene import SceneObject

Vec3 = tuple[float, float, float]


class SceneError(ValueError):
    """A scene file that cannot be read, or an unknown task; one line for the user."""


def placements(specs: Sequence[RobotSpec], spacing: float) -> list[Vec3]:
    """Base positions: robot i at its catalogue base pose shifted by i * spacing along y."""
    return [
        (s.base_position[0], s.base_position[1] + i * spacing, s.base_position[2])
        for i, s in enumerate(specs)
    ]


def _task(task: str):
    from shared.robots.tasks import UnknownTaskError, get_task  # brings in shared.ds

    try:
        return get_task(task)
    except UnknownTaskError as exc:
        raise SceneError(str(exc)) from None


def task_robot(task: str) -> str:
    """The robot a task is defined for (what `--task` alone simulates)."""
    return _task(task).robot


@dataclasses.dataclass(frozen=True)
class TaskTarget:
    position: Vec3
    orientation: tuple[float, float, float, float]


def task_target(task: str) -> TaskTarget:
    """Where a task's target is (its pose is what the tracker publishes)."""
    definition = _task(task)
    return TaskTarget(tuple(definition.target_position), tuple(definition.target_orientation))


def task_objects(
    task: str, specs: Sequence[RobotSpec] = (), spacing: float = 0.0
) -> tuple[SceneObject, ...]:
    """The task's objects, moved with its robot when that robot is placed off its
    catalogue base pose (not the first of several robots)."""
    definition = _task(task)
    shift = (0.0, 0.0, 0.0)
    for spec, base in zip(specs, placements(specs, spacing), strict=True):
        if spec.name == definition.robot:
            shift = tuple(b - c for b, c in zip(base, spec.base_position, strict=True))
            break
    return tuple(
        dataclasses.replace(
            o, position=tuple(p + d for p, d in zip(o.position, shift, strict=True))
        )
        for o in definition.objects
    )


def read_mapping(path: Path, what: str) -> dict:
    """A YAML or JSON file holding a mapping (YAML is a superset of JSON)."""
    try:
        text = path.read_text()
    except OSError as exc:
        raise SceneError(f"{path}: cannot read the {what} ({exc.strerror})") from None
    if not text.strip():
        raise SceneError(f"{path}: empty, not a {what}")
    try:
        data = json.loads(text) if path.suffix == ".json" else yaml.safe_load(text)
    except (json.JSONDecodeError, yaml.YAMLError) as exc:
        first = str(exc).splitlines()[0]
        raise SceneError(
            f"{path}: not valid {path.suffix.lstrip('.') or 'YAML'}: {first}"
        ) from None
    if not isinstance(data, dict):
        raise SceneError(f"{path}: the {what} must be a mapping, got {type(data).__name__}")
    return data


def load_scene_file(path: Path) -> tuple[SceneObject, ...]:
    """`objects:` a list of SceneObject fields (name, shape, size, position, ...)."""
    data = read_mapping(path, "scene file")
    if "objects" not in data:
        raise SceneError(f"{path}: missing field 'objects'")
    if not isinstance(data["objects"], list):
        raise SceneError(f"{path}: 'objects' must be a list")
    objects = []
    for k, item in enumerate(data["objects"]):
        if not isinstance(item, dict):
            raise SceneError(f"{path}: objects[{k}] must be a mapping")
        try:
            objects.append(SceneObject.from_dict(item))
        except (ValueError, TypeError) as exc:
            raise SceneError(f"{path}: objects[{k}]: {exc}") from None
    return tuple(objects)


def scene_objects(
    task: str | None,
    scene_file: Path | None,
    specs: Sequence[RobotSpec] = (),
    spacing: float = 0.0,
) -> tuple[SceneObject, ...]:
    objects = task_objects(task, specs, spacing) if task else ()
    if scene_file is not None:
        objects += load_scene_file(scene_file)
    names = [o.name for o in objects]
    duplicate = sorted({n for n in names if names.count(n) > 1})
    if duplicate:
        raise SceneError(f"scene objects named twice: {', '.join(duplicate)}")
    return objects
