"""The paper's three tasks (shared.robots.tasks) for the service tests and benches: the
task generator's demonstrations expressed in the target's frame, a model learned from
them, and starts the way a user meets them: the generalisation grid over the workspace,
random joint configurations with the hand in region C, postures along the demonstrations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shared.control import TargetFrame
from shared.ds import Demonstration, FitOptions, StableDS, fit
from shared.robots import Kinematics, RobotSpec, get_robot
from shared.robots.ik import IKOptions, solve_position
from shared.robots.reach import joint_path
from shared.robots.tasks import Task, get_task

TASK_OF_ARM = {"katana": "katana_brick", "hoap3": "hoap3_box", "icub": "icub_pingpong"}
FLOOR_CLEARANCE = 0.05  # m: a margin for the gripper, which hangs below the hand point
START_NOISE = 0.15  # rad, added to each start posture taken from a demonstration
GRID_OBJECT_MARGIN = 0.03  # m: grid points this close to a scene object are left out
GRID_IK = IKOptions(null_gain=0.0, limit_margin=0.06)
LEARN_OPTIONS = FitOptions(k_max=15, random_state=0)  # the recipe of `ArmTask.learn`


@dataclass
class ArmTask:
    task: Task
    spec: RobotSpec
    kinematics: Kinematics
    frame: TargetFrame  # the target's pose, what the tracker publishes
    world_demos: list[Demonstration]
    paths: list[np.ndarray]  # each demonstration's joint path

    @classmethod
    def of(cls, arm: str) -> ArmTask:
        task = get_task(TASK_OF_ARM[arm])
        spec = get_robot(task.robot)
        kinematics = Kinematics(spec)
        frame = TargetFrame.from_pose(
            np.array(task.target_position), np.array(task.target_orientation)
        )
        demos = task.demonstrations()
        paths = [joint_path(kinematics, d.x) for d in demos]
        return cls(task, spec, kinematics, frame, demos, paths)

    @property
    def target(self) -> np.ndarray:
        return self.frame.position

    @property
    def goal(self) -> np.ndarray:
        """Where the demonstrations end (beside the target): the model's attractor."""
        return self.task.goal

    @property
    def q_goal(self) -> np.ndarray:
        return self.paths[0][-1]

    def local_demos(self) -> list[Demonstration]:
        """The demonstrations in the target's frame: what a model of the task learns."""
        return [Demonstration(t=d.t, x=self.frame.to_local(d.x)) for d in self.world_demos]

    def learn(self) -> StableDS:
        model = fit(self.local_demos(), LEARN_OPTIONS)
        assert model.report.passed, model.report.summary()
        return model

    def starts(self, n: int, seed: int = 0) -> list[np.ndarray]:
        """`n` postures: the demonstrations' joint paths at their start and a third of the
        way along, each perturbed by up to START_NOISE, in a seeded random order."""
        rng = np.random.default_rng(seed)
        lower, upper = limits(self.spec)
        along = [q for Q in self.paths for q in (Q[0], Q[len(Q) // 3])]
        picks = rng.permutation(len(along) * (n // len(along) + 1))[:n]
        return [
            np.clip(
                along[k % len(along)] + rng.uniform(-START_NOISE, START_NOISE, self.spec.dof),
                lower + 0.06,
                upper - 0.06,
            )
            for k in picks
        ]

    def random_starts(
        self, n: int, region: tuple[np.ndarray, np.ndarray], seed: int = 0
    ) -> list[np.ndarray]:
        """`random_postures` of this arm in this task's target frame."""
        return random_postures(self.kinematics, self.frame, region, n, seed)

    def grid_starts(self, n: int) -> list[np.ndarray]:
        """The postures of `bench tasks`' generalisation grid (`grid_points`,
        `grid_postures`) on an n x n grid, from this task's own demonstrations."""
        demo_starts = np.array([d.x[0] for d in self.world_demos])
        points = grid_points(demo_starts, self.task.objects, n)
        seeds = [Q[0] for Q in self.paths]
        return grid_postures(self.kinematics, points, demo_starts, seeds)[1]

    def far_posture(self, lower_c: np.ndarray, upper_c: np.ndarray, seed: int = 0) -> np.ndarray:
        """A posture near the goal's whose end effector lies outside the box [lower_c,
        upper_c] (region C, target frame)."""
        rng = np.random.default_rng(seed)
        lower, upper = limits(self.spec)
        for _ in range(10_000):
            q = np.clip(
                self.q_goal + rng.uniform(-1.0, 1.0, self.spec.dof), lower + 0.06, upper - 0.06
            )
            x = self.frame.to_local(self.kinematics.fk(q))
            if not np.all((lower_c <= x) & (x <= upper_c)):
                return q
        raise AssertionError("no posture outside region C")


def random_postures(
    kinematics: Kinematics,
    frame: TargetFrame,
    region: tuple[np.ndarray, np.ndarray],
    n: int,
    seed: int = 0,
) -> list[np.ndarray]:
    """`n` joint configurations drawn uniformly within the joint limits whose hand lies
    inside `region` (lower, upper: region C in the target's frame), FLOOR_CLEARANCE above
    the floor, with no joint below the floor that was not there at home (a posture the
    arm can be in): where a user may leave the arm."""
    spec = kinematics.spec
    rng = np.random.default_rng(seed)
    lower, upper = limits(spec)
    floor = np.minimum(kinematics.joint_origins(np.array(spec.home))[:, 2], 0.02)
    found: list[np.ndarray] = []
    for _ in range(200_000):
        q = rng.uniform(lower, upper)
        hand = kinematics.fk(q)
        x = frame.to_local(hand)
        if not np.all((region[0] <= x) & (x <= region[1])) or hand[2] < FLOOR_CLEARANCE:
            continue
        if np.all(kinematics.joint_origins(q)[:, 2] >= floor):
            found.append(q)
            if len(found) == n:
                return found
    raise AssertionError(f"{spec.name}: fewer than {n} postures with the hand in C")


def grid_plane(demo_starts: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """The generalisation grid's plane: horizontal, at the mean height of the
    demonstrations' starts, over their (x, y) extent widened by half of it on each side
    (at least 5 cm): (lower (x, y), upper (x, y), height)."""
    lo, hi = demo_starts[:, :2].min(axis=0), demo_starts[:, :2].max(axis=0)
    pad = np.maximum(0.5 * (hi - lo), 0.05)
    return lo - pad, hi + pad, float(demo_starts[:, 2].mean())


def grid_points(demo_starts: np.ndarray, objects, n: int) -> np.ndarray:
    """The points of an n x n grid over `grid_plane` clear of the scene objects by
    GRID_OBJECT_MARGIN, (m, 3) world."""
    from shared.eval.robot_runs import box_distance, object_boxes, plane_grid

    lower, upper, height = grid_plane(demo_starts)
    grid = plane_grid(lower, upper, height, n)
    return grid[box_distance(grid, object_boxes(objects)) > GRID_OBJECT_MARGIN]


def grid_postures(
    kinematics: Kinematics, points: np.ndarray, demo_starts: np.ndarray, seeds: list[np.ndarray]
) -> tuple[np.ndarray, list[np.ndarray]]:
    """Of `points` (`grid_points`), the starts, with their postures: those reached by
    position IK from the nearest demonstration's start posture (the branch the task was
    shown on) within 1 mm, inside the joint limits."""
    keep, postures = [], []
    for p in points:
        nearest = int(np.argmin(np.linalg.norm(demo_starts - p, axis=1)))
        solution = solve_position(
            kinematics, p, seeds[nearest], tolerance=1e-4, max_iterations=300, options=GRID_IK
        )
        if solution.error <= 1e-3:
            keep.append(p)
            postures.append(solution.q)
    return np.array(keep).reshape(-1, 3), postures


def limits(spec: RobotSpec) -> tuple[np.ndarray, np.ndarray]:
    return np.array([j.lower for j in spec.joints]), np.array([j.upper for j in spec.joints])


def velocity_limits(spec: RobotSpec) -> np.ndarray:
    return np.array([j.velocity for j in spec.joints])
