"""Scenarios: where the target is at time t (s from the scenario's start, world frame).

Each kind is a pydantic model, so a scenario file and the CLI options are checked by the
same rules; `position(t)` is a pure function of t (the random walk too: its steps are
drawn from its seed on a fixed grid), so a lock-step run shifts the target at the same
simulation time every run.
"""

from __future__ import annotations

import math
from functools import cached_property
from typing import Annotated, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

Vec3 = tuple[float, float, float]


class ScenarioBase(BaseModel):
    # NaN or infinity from a file (JSON's NaN, YAML's .nan) is refused with the field.
    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False)

    orientation: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)  # x, y, z, w

    def position(self, t: float) -> np.ndarray:
        raise NotImplementedError


class Static(ScenarioBase):
    kind: Literal["static"]
    position_: Vec3 = Field(alias="position")

    def position(self, t: float) -> np.ndarray:
        return np.array(self.position_)


class Shifts(ScenarioBase):
    """Jumps: `positions[i]` from `times[i]` on (the paper's positions 1 to 4, Fig. 21-I)."""

    kind: Literal["shifts"]
    positions: list[Vec3] = Field(min_length=1)
    times: list[float] = Field(min_length=1, description="s; increasing, the first usually 0")

    @model_validator(mode="after")
    def _times(self) -> Shifts:
        if len(self.times) != len(self.positions):
            raise ValueError(f"{len(self.positions)} positions but {len(self.times)} times")
        if any(b <= a for a, b in zip(self.times, self.times[1:], strict=False)):
            raise ValueError("times must increase")
        return self

    def position(self, t: float) -> np.ndarray:
        k = max(0, int(np.searchsorted(self.times, t, side="right")) - 1)
        return np.array(self.positions[k])


class Line(ScenarioBase):
    """From `start` to `end` at `speed`, then back (`bounce`) or staying there (`stop`)."""

    kind: Literal["line"]
    start: Vec3
    end: Vec3
    speed: float = Field(gt=0, description="m/s")
    repeat: Literal["bounce", "stop"] = "bounce"

    @model_validator(mode="after")
    def _length(self) -> Line:
        if np.linalg.norm(np.subtract(self.end, self.start)) == 0:
            raise ValueError("start and end are the same point")
        return self

    def position(self, t: float) -> np.ndarray:
        a, b = np.array(self.start), np.array(self.end)
        length = float(np.linalg.norm(b - a))
        s = max(t, 0.0) * self.speed / length  # legs travelled
        if self.repeat == "stop":
            s = min(s, 1.0)
        else:
            s = s % 2.0
            s = 2.0 - s if s > 1.0 else s
        return a + s * (b - a)


class Circle(ScenarioBase):
    """Around `center` in the plane normal to `normal`, at `speed` along the circle."""

    kind: Literal["circle"]
    center: Vec3
    radius: float = Field(gt=0, description="m")
    speed: float = Field(gt=0, description="m/s")
    normal: Vec3 = (0.0, 0.0, 1.0)
    phase: float = Field(default=0.0, description="rad at t = 0")

    @model_validator(mode="after")
    def _normal(self) -> Circle:
        if np.linalg.norm(self.normal) == 0:
            raise ValueError("normal must not be zero")
        return self

    @cached_property
    def _axes(self) -> tuple[np.ndarray, np.ndarray]:
        n = np.array(self.normal) / np.linalg.norm(self.normal)
        helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        u = np.cross(n, helper)
        u /= np.linalg.norm(u)
        return u, np.cross(n, u)

    def position(self, t: float) -> np.ndarray:
        u, v = self._axes
        angle = self.phase + self.speed * max(t, 0.0) / self.radius
        return np.array(self.center) + self.radius * (math.cos(angle) * u + math.sin(angle) * v)


class RandomWalk(ScenarioBase):
    """Gaussian steps every `step_s` (std `sigma * sqrt(step_s)` per axis), seeded, kept
    inside the box `[lower, upper]` by reflection."""

    kind: Literal["random-walk"]
    start: Vec3
    sigma: float = Field(default=0.05, gt=0, description="m / sqrt(s)")
    step_s: float = Field(default=0.02, gt=0)
    seed: int = 0
    lower: Vec3 | None = None
    upper: Vec3 | None = None

    @model_validator(mode="after")
    def _box(self) -> RandomWalk:
        if (self.lower is None) != (self.upper is None):
            raise ValueError("give both lower and upper, or neither")
        if self.lower is not None and not np.all(np.less(self.lower, self.upper)):
            raise ValueError("lower must be below upper on every axis")
        if self.lower is not None and not (
            np.all(np.greater_equal(self.start, self.lower))
            and np.all(np.less_equal(self.start, self.upper))
        ):
            raise ValueError("start must lie inside [lower, upper]")
        return self

    @cached_property
    def _path(self) -> list[np.ndarray]:
        return [np.array(self.start, dtype=float)]

    @cached_property
    def _rng(self) -> np.random.Generator:
        return np.random.default_rng(self.seed)

    def position(self, t: float) -> np.ndarray:
        k = max(0, int(math.floor(t / self.step_s + 1e-9)))
        path, std = self._path, self.sigma * math.sqrt(self.step_s)
        while len(path) <= k:  # grown on demand, always in the same order: deterministic
            path.append(self._reflect(path[-1] + self._rng.normal(0.0, std, 3)))
        return path[k].copy()

    def _reflect(self, x: np.ndarray) -> np.ndarray:
        if self.lower is None:
            return x
        lo, hi = np.array(self.lower), np.array(self.upper)
        x = np.where(x < lo, 2 * lo - x, x)
        x = np.where(x > hi, 2 * hi - x, x)
        return np.clip(x, lo, hi)


Scenario = Annotated[Static | Shifts | Line | Circle | RandomWalk, Field(discriminator="kind")]
KINDS = ("static", "shifts", "line", "circle", "random-walk")
