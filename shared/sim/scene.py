"""What goes into the simulated scene besides the plane and the robots: task objects
and the objects of a scene file. The tracker's camera builds the same objects."""

from __future__ import annotations

import json
from pathlib import Path

import yaml

from shared.robots.scene import SceneObject


class SceneError(ValueError):
    """A scene file that cannot be read, or an unknown task; one line for the user."""


def known_tasks() -> dict[str, tuple[SceneObject, ...]]:
    """Task name -> its scene objects (the robots' task definitions)."""
    from shared.robots.tasks import TASKS

    return {name: task.objects for name, task in TASKS.items()}


def task_objects(task: str) -> tuple[SceneObject, ...]:
    tasks = known_tasks()
    if task not in tasks:
        known = ", ".join(sorted(tasks)) or "none defined yet"
        raise SceneError(f"unknown task {task!r}; known tasks: {known}")
    return tasks[task]


def read_mapping(path: Path, what: str) -> dict:
    """A YAML or JSON file holding a mapping (YAML is a superset of JSON)."""
    try:
        text = path.read_text()
    except OSError as exc:
        raise SceneError(f"{path}: cannot read the {what} ({exc.strerror})") from None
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


def scene_objects(task: str | None, scene_file: Path | None) -> tuple[SceneObject, ...]:
    objects = task_objects(task) if task else ()
    if scene_file is not None:
        objects += load_scene_file(scene_file)
    names = [o.name for o in objects]
    duplicate = sorted({n for n in names if names.count(n) > 1})
    if duplicate:
        raise SceneError(f"scene objects named twice: {', '.join(duplicate)}")
    return objects
