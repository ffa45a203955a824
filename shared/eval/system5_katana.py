"""System 5 on the KATANA (the paper's second KATANA experiment, Sec. V-C, Fig. 21).

The theoretical System 5 (shared.eval.systems) is learned from its demonstrations as in
`bench systems`, then carried into the arm's workspace (shared.ds.transform): its
attractor onto an object, its demonstrations' largest extent scaled to `reach` metres,
axes kept (System 5's long x1 axis along the arm's x, pointing away from the base), time
kept unless `time_scale` says otherwise. The result is a model in the object's frame that
`attractor controller --model-file` drives, with the object's pose as the target.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shared.ds import Demonstration, FitOptions, StableDS, fit
from shared.ds.transform import ModelMap, map_model
from shared.eval.systems import get_system

# The katana_brick task's brick where it lies (world): the object the attractor goes on.
OBJECT = (0.32, 0.13, 0.015)
GOAL_ABOVE = (0.0, 0.0, 0.10)  # m, the attractor from the object's centre: above it
REACH = 0.30  # m, the demonstrations' largest extent on the arm
AXES = "x,y,z"


@dataclass(frozen=True)
class System5Katana:
    model: StableDS  # in the object's frame, attractor at GOAL_ABOVE
    source: StableDS  # learned on System 5 in its own units
    mapping: ModelMap
    demos: list[Demonstration]  # System 5's demonstrations, mapped (object's frame)
    object_position: np.ndarray  # world

    @property
    def goal(self) -> np.ndarray:
        """The attractor in the world."""
        return self.object_position + self.model.attractors_[0]


def learn_system5(seed: int = 0) -> tuple[StableDS, list[Demonstration]]:
    """System 5 learned from its demonstrations with the Table III loop (as `bench systems`)."""
    system = get_system("system5")
    demos = system.demonstrations(random_state=seed)
    model = fit(demos, FitOptions(random_state=seed), targets=system.target[None])
    return model, demos


def workspace_map(
    model: StableDS,
    demos: list[Demonstration],
    reach: float = REACH,
    goal: tuple[float, float, float] = GOAL_ABOVE,
    axes: str = AXES,
    time_scale: float = 1.0,
) -> ModelMap:
    """The map that puts the model's attractor at `goal` and its demonstrations' largest
    extent at `reach` metres."""
    X = np.concatenate([d.x for d in demos])
    extent = float((X.max(axis=0) - X.min(axis=0)).max())
    return ModelMap.from_axes(
        axes,
        source=np.asarray(model.attractors_[0], dtype=float),
        origin=np.asarray(goal, dtype=float),
        scale=reach / extent,
        time_scale=time_scale,
    )


def system5_katana(
    seed: int = 0,
    reach: float = REACH,
    object_position: tuple[float, float, float] = OBJECT,
    time_scale: float = 1.0,
    source: tuple[StableDS, list[Demonstration]] | None = None,
) -> System5Katana:
    """System 5 learned (or `source`, a learned model and its demonstrations) and mapped."""
    model, demos = source or learn_system5(seed)
    mapping = workspace_map(model, demos, reach, time_scale=time_scale)
    mapped_demos = [
        Demonstration(t=d.t / time_scale, x=mapping.points(d.x), label=d.label) for d in demos
    ]
    mapped = map_model(model, mapping)
    # The fit's confidence threshold (-10 in System 5's own units) rejects the first samples
    # of most demonstrations (3 components over 10 demonstrations 12 units long: their log
    # density falls to -40 there), so the controller would start every one of them on the
    # fallback's straight line. The demonstrations are the model's data: the threshold
    # goes 1 nat below the lowest log density along them (region C still bounds the model).
    lowest = float(mapped.likelihood(np.concatenate([d.x for d in mapped_demos])).min())
    threshold = min(mapped.options.confidence_threshold, lowest - 1.0)
    mapped.options = mapped.options.with_overrides({"confidence_threshold": threshold})
    return System5Katana(mapped, model, mapping, mapped_demos, np.asarray(object_position))
