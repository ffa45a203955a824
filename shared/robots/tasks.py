"""The paper's three tasks (Sec. VI, Fig. 18, 23): robot, target, scene objects, and a
generator of human-like demonstrations sized to the arm's reach.

Every position is in the world frame. A task's target is the object that the learned
system is attached to (its pose is what the tracker publishes); the demonstrations end at
the goal, a point fixed relative to the target (where the hand lets go of the brick,
holds the box, stops at the ball), so in the target's frame every demonstration ends at
the same point, which `attractor fit` takes as the attractor.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from shared.ds.demos import Demonstration
from shared.robots.demo_paths import PathNoise, demonstration_path
from shared.robots.scene import SceneObject

Vec = tuple[float, float, float]
# start (world), goal (world), rng -> via points from the start to the goal, (m, 3)
ViaPoints = Callable[[np.ndarray, np.ndarray, np.random.Generator], np.ndarray]


DEFAULT_NOISE = PathNoise()


class UnknownTaskError(ValueError):
    """A task name that is not defined; the message lists the known ones."""


@dataclass(frozen=True)
class Task:
    name: str
    robot: str
    description: str
    target_position: Vec  # the target object's frame in the world
    goal_offset: Vec  # where the demonstrations end, from the target (world axes)
    starts: tuple[Vec, ...]  # one per demonstration, from the goal (world axes)
    via_points: ViaPoints
    objects: tuple[SceneObject, ...]
    duration_s: tuple[float, float] = (1.6, 2.2)  # s, drawn uniformly; within joint speeds
    start_jitter: float = 0.007  # m, added to each start
    target_orientation: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)

    @property
    def goal(self) -> np.ndarray:
        return np.add(self.target_position, self.goal_offset)

    def demonstrations(
        self,
        n_demos: int | None = None,
        dt: float = 0.02,
        seed: int = 0,
        noise: PathNoise = DEFAULT_NOISE,
    ) -> list[Demonstration]:
        """`n_demos` paths (default: one per start) from different starts to the goal."""
        n = len(self.starts) if n_demos is None else n_demos
        if not 1 <= n <= len(self.starts):
            raise ValueError(f"task {self.name!r} has 1 to {len(self.starts)} demonstrations")
        rng = np.random.default_rng(seed)
        demos = []
        for k in range(n):
            start = self.goal + self.starts[k] + rng.normal(scale=self.start_jitter, size=3)
            points = self.via_points(start, self.goal, rng)
            t, x = demonstration_path(points, rng.uniform(*self.duration_s), dt, rng, noise)
            demos.append(Demonstration(t=t, x=x, label=k + 1))
        return demos


def _brick_via_points(start: np.ndarray, goal: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Lift the brick, carry it high over the wall, lower it above the container."""
    lift = start + [0.0, 0.0, rng.uniform(0.07, 0.09)]
    over = np.array([*(0.5 * (start[:2] + goal[:2])), goal[2] + rng.uniform(0.15, 0.18)])
    above = goal + [0.0, 0.0, rng.uniform(0.08, 0.10)]
    return np.array([start, lift, over, above, goal])


def _box_via_points(start: np.ndarray, goal: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Come at the box from the right side (-y) at a height, then lower onto it."""
    approach = goal + [0.0, rng.uniform(-0.065, -0.055), rng.uniform(0.045, 0.055)]
    above = goal + [0.0, -0.012, rng.uniform(0.035, 0.045)]  # rounds the turn
    return np.array([start, approach, above, goal])


def _forehand_via_points(
    start: np.ndarray, goal: np.ndarray, rng: np.random.Generator
) -> np.ndarray:
    """From back, right and low, swing out to the right and forward onto the ball."""
    swing = goal + [rng.uniform(-0.09, -0.07), rng.uniform(-0.12, -0.10), -0.03]
    close = goal + [-0.02, rng.uniform(-0.06, -0.05), 0.0]
    return np.array([start, swing, close, goal])


def _container(centre: Vec, inner: float, height: float, wall: float) -> tuple[SceneObject, ...]:
    """An open box: a floor and four walls, static, standing on the plane."""
    cx, cy, _ = centre
    colour = (0.55, 0.35, 0.2, 1.0)
    outer = inner + 2 * wall
    half = inner / 2 + wall / 2
    parts = [
        ("floor", (outer, outer, wall), (cx, cy, wall / 2)),
        ("wall_px", (wall, outer, height), (cx + half, cy, height / 2)),
        ("wall_nx", (wall, outer, height), (cx - half, cy, height / 2)),
        ("wall_py", (inner, wall, height), (cx, cy + half, height / 2)),
        ("wall_ny", (inner, wall, height), (cx, cy - half, height / 2)),
    ]
    return tuple(
        SceneObject(f"container_{name}", "box", size, position, colour=colour)
        for name, size, position in parts
    )


TASKS: dict[str, Task] = {
    # KATANA (base on the plane, tool point reach about 0.6 m): a 4 x 4 x 3 cm wooden
    # brick from the table into a 12 cm container 32 cm in front, along an elevating path.
    # The goal is the release point 3 cm above the rim; the brick to put lies beside it.
    "katana_brick": Task(
        name="katana_brick",
        robot="katana",
        description="KATANA puts a brick into a container along an elevating path",
        target_position=(0.32, 0.0, 0.0),  # the container, on the plane
        goal_offset=(0.0, 0.0, 0.09),
        starts=(
            (-0.12, 0.25, -0.04),
            (0.0, 0.27, -0.03),
            (-0.16, -0.26, -0.04),
            (-0.05, -0.25, -0.02),
            (0.08, 0.22, -0.04),
        ),
        via_points=_brick_via_points,
        duration_s=(3.6, 4.4),  # the KATANA is slow: 1.19 rad/s on its lift joints
        objects=(
            *_container((0.32, 0.0, 0.0), inner=0.10, height=0.06, wall=0.01),
            SceneObject(
                "brick",
                "box",
                (0.04, 0.04, 0.03),
                (0.32, 0.13, 0.015),
                colour=(0.8, 0.6, 0.3, 1.0),
                mass=0.05,
            ),
        ),  # fmt: skip
    ),
    # HOAP-3 (shoulder 0.43 m high, 0.111 m right of the mid-plane; the wrist reaches
    # 0.16-0.28 m from it): a box thin along y stands on a small table; the hand comes
    # from the right at a height, then lowers so that the clench closes on the box's top
    # edge. The goal is the wrist, 4.5 cm above the box.
    "hoap3_box": Task(
        name="hoap3_box",
        robot="hoap3",
        description="HOAP-3 approaches a thin box from one direction, then lowers its hand",
        target_position=(0.14, -0.14, 0.175),  # the box's centre
        goal_offset=(0.0, 0.0, 0.095),
        starts=(
            (-0.05, -0.07, -0.05),
            (-0.01, -0.09, -0.01),
            (-0.08, -0.03, -0.05),
            (0.0, -0.05, 0.04),
            (-0.06, -0.08, 0.03),
        ),
        via_points=_box_via_points,
        objects=(
            SceneObject(
                "table",
                "box",
                (0.12, 0.12, 0.125),
                (0.14, -0.14, 0.0625),
                colour=(0.5, 0.5, 0.55, 1.0),
            ),
            SceneObject(
                "thin_box",
                "box",
                (0.08, 0.02, 0.10),
                (0.14, -0.14, 0.175),
                colour=(0.2, 0.6, 0.3, 1.0),
            ),
        ),  # fmt: skip
        duration_s=(2.4, 3.0),
    ),
    # iCub (waist 0.62 m high, right shoulder 0.79 m high, palm reach about 0.35 m): a
    # forehand towards a ping-pong ball held in front of the right shoulder; the hand stops
    # 6 cm from the ball's centre on the side it comes from (no contact).
    "icub_pingpong": Task(
        name="icub_pingpong",
        robot="icub",
        description="iCub reaches a ping-pong ball with a forehand motion, stopping at it",
        target_position=(0.27, -0.06, 0.70),  # the ball
        goal_offset=(-0.02, -0.055, -0.01),
        starts=(
            (-0.12, -0.09, -0.08),
            (-0.10, -0.13, -0.06),
            (-0.12, -0.05, -0.11),
            (-0.09, -0.11, -0.12),
            (-0.11, -0.11, -0.04),
        ),
        via_points=_forehand_via_points,
        objects=(
            SceneObject(
                "ball", "sphere", (0.02,), (0.27, -0.06, 0.70), colour=(1.0, 0.55, 0.1, 1.0)
            ),
        ),  # fmt: skip
        duration_s=(2.3, 2.9),  # 100 deg/s joints
    ),
}


def task_names() -> list[str]:
    return sorted(TASKS)


def get_task(name: str) -> Task:
    task = TASKS.get(name)
    if task is None:
        raise UnknownTaskError(f"unknown task {name!r}; known tasks: {', '.join(task_names())}")
    return task
