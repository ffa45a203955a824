"""Scene objects: validated on construction, round-trip through plain dicts (JSON)."""

from __future__ import annotations

import json

import pytest

from shared.robots.scene import SceneObject


def test_round_trip_through_json() -> None:
    ball = SceneObject(
        "ball", "sphere", (0.02,), (0.3, -0.1, 0.8), colour=(1, 0.5, 0, 1), mass=0.003
    )
    assert SceneObject.from_dict(json.loads(json.dumps(ball.to_dict()))) == ball


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"shape": "cone", "size": (1.0,)}, "unknown shape 'cone'; known shapes: box"),
        ({"shape": "box", "size": (1.0, 1.0)}, "a box needs size \\(x, y, z\\)"),
        ({"shape": "sphere", "size": (-1.0,)}, "sizes must be positive"),
        ({"shape": "sphere", "size": (1.0,), "mass": -2.0}, "mass must be >= 0"),
    ],
)
def test_bad_objects_are_refused_with_one_line(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        SceneObject(name="thing", position=(0.0, 0.0, 0.0), **kwargs)


def test_from_dict_names_missing_and_unknown_fields() -> None:
    with pytest.raises(ValueError, match="missing position"):
        SceneObject.from_dict({"name": "b", "shape": "sphere", "size": [0.1]})
    with pytest.raises(ValueError, match="unknown field weight"):
        SceneObject.from_dict(
            {"name": "b", "shape": "sphere", "size": [0.1], "position": [0, 0, 0], "weight": 1}
        )
