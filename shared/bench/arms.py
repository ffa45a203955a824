"""The paper's three tasks (shared.robots.tasks) for the service tests: the task
generator's demonstrations expressed in the target's frame, a model learned from them,
and start postures along the demonstrations (the arm's branch the task was shown on).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shared.control import TargetFrame
from shared.ds import Demonstration, FitOptions, StableDS, fit
from shared.robots import Kinematics, RobotSpec, get_robot
from shared.robots.reach import joint_path
from shared.robots.tasks import Task, get_task

TASK_OF_ARM = {"katana": "katana_brick", "hoap3": "hoap3_box", "icub": "icub_pingpong"}
FLOOR_CLEARANCE = 0.05  # m: a margin for the gripper, which hangs below the hand point
START_NOISE = 0.15  # rad, added to each start posture taken from a demonstration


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

    def learn(self) -> StableDS:
        demos = [Demonstration(t=d.t, x=self.frame.to_local(d.x)) for d in self.world_demos]
        model = fit(demos, FitOptions(k_max=15, random_state=0))
        assert model.report.passed, model.report.summary()
        return model

    def starts(self, n: int, seed: int = 0, model: StableDS | None = None) -> list[np.ndarray]:
        """`n` postures: the demonstrations' joint paths at their start and a third of the
        way along, each perturbed by up to START_NOISE, in a seeded random order.

        With `model`, a start whose streamline takes the hand within FLOOR_CLEARANCE of the
        floor is replaced by another draw: the learned flow knows nothing of obstacles (nor
        did the paper's), and a hand driven into the floor stalls there in the simulator.
        """
        rng = np.random.default_rng(seed)
        lower, upper = limits(self.spec)
        along = [q for Q in self.paths for q in (Q[0], Q[len(Q) // 3])]

        def perturbed(k: int) -> np.ndarray:
            noise = rng.uniform(-START_NOISE, START_NOISE, self.spec.dof)
            return np.clip(along[k % len(along)] + noise, lower + 0.06, upper - 0.06)

        picks = rng.permutation(len(along) * (n // len(along) + 1))[:n]
        starts = [perturbed(k) for k in picks]
        if model is None:
            return starts
        clear = [q for q in starts if self.clear_of_floor(model, q)]
        for _ in range(20 * n):
            if len(clear) == n:
                return clear
            q = perturbed(int(rng.integers(len(along))))
            if self.clear_of_floor(model, q):
                clear.append(q)
        raise AssertionError(f"fewer than {n} starts clear of the floor")

    def clear_of_floor(self, model: StableDS, q: np.ndarray) -> bool:
        """Whether the model's streamline from posture q keeps the hand FLOOR_CLEARANCE
        above the floor (z = 0, world)."""
        local = model.rollout(self.frame.to_local(self.kinematics.fk(q)), dt=0.01, steps=800)
        return bool(self.frame.to_world(local)[:, 2].min() > FLOOR_CLEARANCE)

    def well_conditioned_start(self, model: StableDS) -> tuple[np.ndarray, float]:
        """Of the postures a third of the way along each demonstration, the one where the
        model's own streamline is least sensitive to its start, with that sensitivity: the
        largest distance (m) between the streamline and those from six starts 1 mm away.

        Near their starts the learned flows can amplify a 1 mm error into centimetres
        (the KATANA's `katana_brick` model: 22 cm from the first demonstration's start):
        there no controller keeps two runs on one path, slowed or not.
        """
        best: tuple[np.ndarray, float] | None = None
        for Q in self.paths:
            q = Q[len(Q) // 3]
            sensitivity = streamline_sensitivity(model, self.frame.to_local(self.kinematics.fk(q)))
            if best is None or sensitivity < best[1]:
                best = (q, sensitivity)
        return best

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


def streamline_sensitivity(model: StableDS, x0: np.ndarray, step: float = 1e-3) -> float:
    """How far (m) the model's streamline from x0 moves when x0 moves by `step` (the
    worst of six seeded directions), over 7.5 s of flow."""
    from scipy.spatial import cKDTree

    streamline = cKDTree(model.rollout(x0, dt=0.005, steps=1500))
    directions = np.random.default_rng(0).normal(size=(6, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    moved = model.rollout(x0 + step * directions, dt=0.005, steps=1500)  # (steps, 6, 3)
    return float(streamline.query(moved.reshape(-1, 3))[0].max())


def limits(spec: RobotSpec) -> tuple[np.ndarray, np.ndarray]:
    return np.array([j.lower for j in spec.joints]), np.array([j.upper for j in spec.joints])


def velocity_limits(spec: RobotSpec) -> np.ndarray:
    return np.array([j.velocity for j in spec.joints])
