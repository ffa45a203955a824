"""Objects of a task's scene (container, brick, thin box, ball), as plain data.

The simulator builds them with PyBullet primitives; nothing here imports PyBullet.
Sizes are full extents in metres (PyBullet's `halfExtents` is half of a box's `size`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from numbers import Real
from typing import Any, Literal

Shape = Literal["box", "cylinder", "sphere"]

# How many numbers `size` holds for each shape, and what they mean.
SIZE_FIELDS: dict[str, tuple[str, ...]] = {
    "box": ("x", "y", "z"),  # full edge lengths
    "cylinder": ("radius", "height"),  # axis along the object's z
    "sphere": ("radius",),
}


@dataclass(frozen=True)
class SceneObject:
    """One rigid primitive. `mass` 0 makes it static (fixed in the world)."""

    name: str
    shape: Shape
    size: tuple[float, ...]
    position: tuple[float, float, float]  # world frame, m
    orientation: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)  # x, y, z, w
    colour: tuple[float, float, float, float] = (0.7, 0.7, 0.7, 1.0)  # RGBA in [0, 1]
    mass: float = 0.0  # kg

    def __post_init__(self) -> None:
        if self.shape not in SIZE_FIELDS:
            raise ValueError(
                f"scene object {self.name!r}: unknown shape {self.shape!r};"
                f" known shapes: {', '.join(SIZE_FIELDS)}"
            )
        fields = SIZE_FIELDS[self.shape]
        if len(self.size) != len(fields):
            raise ValueError(
                f"scene object {self.name!r}: a {self.shape} needs size ({', '.join(fields)}),"
                f" got {len(self.size)} values"
            )
        if not all(_finite(s) and s > 0 for s in self.size):
            raise ValueError(f"scene object {self.name!r}: sizes must be positive, {self.size}")
        if len(self.position) != 3 or len(self.orientation) != 4 or len(self.colour) != 4:
            raise ValueError(
                f"scene object {self.name!r}: position needs 3 values, orientation 4, colour 4"
            )
        # PyBullet takes NaN for a position and fails later, far from the file's line.
        for field in ("position", "orientation", "colour"):
            values = getattr(self, field)
            if not all(_finite(v) for v in values):
                raise ValueError(f"scene object {self.name!r}: {field} must be finite numbers")
        if math.hypot(*self.orientation) == 0:
            raise ValueError(f"scene object {self.name!r}: orientation is a zero quaternion")
        if not all(0 <= c <= 1 for c in self.colour):
            raise ValueError(f"scene object {self.name!r}: colour values must be in [0, 1]")
        if not (_finite(self.mass) and self.mass >= 0):
            raise ValueError(f"scene object {self.name!r}: mass must be >= 0, got {self.mass}")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> SceneObject:
        missing = [f for f in ("name", "shape", "size", "position") if f not in data]
        if missing:
            raise ValueError(
                f"scene object {data.get('name', '?')!r}: missing {', '.join(missing)}"
            )
        unknown = sorted(set(data) - set(cls.__dataclass_fields__))
        if unknown:
            raise ValueError(f"scene object {data['name']!r}: unknown field {', '.join(unknown)}")
        return cls(**{k: _tupled(v) for k, v in data.items()})


def _finite(value: Any) -> bool:
    """A real number (not a bool, not text), finite: what a file may give for one."""
    return isinstance(value, Real) and not isinstance(value, bool) and math.isfinite(value)


def _tupled(value: Any) -> Any:
    # JSON and YAML give lists; the dataclass holds tuples so that it stays hashable.
    return tuple(value) if isinstance(value, Sequence) and not isinstance(value, str) else value
