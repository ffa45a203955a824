"""The three arms' reaching tasks for the service tests: a target, demonstrations in the
target's frame, and start postures spread around the target in joint space.

The target and the demonstrations' start come from joint postures (so both are reachable);
the demonstrations are minimum-jerk reaches arched upward, scaled to the arm.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shared.ds import FitOptions, StableDS, fit
from shared.robots import Kinematics, RobotSpec, get_robot
from tests.control.reaching import reaching_demos

# Offsets from home (rad): the target posture and the demonstrations' start posture.
POSTURES = {
    "katana": ([0.3, -0.3, 0.5, 0.3, 0.0], [-0.35, 0.0, 0.0, 0.0, 0.0]),
    "hoap3": ([0.3, -0.3, 0.0, -0.3], [-0.2, 0.2, 0.0, 0.3]),
    "icub": ([0.2, 0.2, 0.2, -0.2, 0.0, 0.0, 0.0], [-0.3, -0.2, 0.1, 0.3, 0.0, 0.0, 0.0]),
}
START_SPREAD = 0.6  # rad, starts drawn uniformly within this of the target posture


@dataclass
class ArmTask:
    spec: RobotSpec
    kinematics: Kinematics
    q_target: np.ndarray
    target: np.ndarray  # world
    demo_start: np.ndarray  # target frame

    @classmethod
    def of(cls, name: str) -> ArmTask:
        spec = get_robot(name)
        kinematics = Kinematics(spec)
        lower, upper = limits(spec)
        home = np.array(spec.home)
        to_target, to_start = (np.array(p) for p in POSTURES[name])
        q_target = np.clip(home + to_target, lower + 0.1, upper - 0.1)
        q_start = np.clip(home + to_start, lower + 0.1, upper - 0.1)
        target = kinematics.fk(q_target)
        return cls(spec, kinematics, q_target, target, kinematics.fk(q_start) - target)

    @property
    def scale(self) -> float:
        return float(np.linalg.norm(self.demo_start))

    def learn(self) -> StableDS:
        demos = reaching_demos(
            start=self.demo_start, spread=0.12 * self.scale, arch=0.3 * self.scale
        )
        model = fit(demos, FitOptions(k_max=4, random_state=0))
        assert model.report.passed, model.report.summary()
        return model

    def starts(self, n: int, seed: int = 0) -> list[np.ndarray]:
        """`n` postures whose end effector is 0.5-1.5 task scales from the target."""
        rng = np.random.default_rng(seed)
        lower, upper = limits(self.spec)
        found = []
        while len(found) < n:
            q = np.clip(
                self.q_target + rng.uniform(-START_SPREAD, START_SPREAD, self.spec.dof),
                lower + 0.06,
                upper - 0.06,
            )
            distance = np.linalg.norm(self.kinematics.fk(q) - self.target)
            if 0.5 * self.scale < distance < 1.5 * self.scale:
                found.append(q)
        return found


def limits(spec: RobotSpec) -> tuple[np.ndarray, np.ndarray]:
    return np.array([j.lower for j in spec.joints]), np.array([j.upper for j in spec.joints])


def velocity_limits(spec: RobotSpec) -> np.ndarray:
    return np.array([j.velocity for j in spec.joints])
