"""The simulated world: a PyBullet client with a plane, robots and scene objects.

`advance()` runs the physics (240 Hz) to the end of the next control tick; everything
else reads or sets state between ticks. Nothing here knows about the bus or the clock
on the wall, so a test can step it directly.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pybullet_data

from shared.bus.messages import Perturbation
from shared.robots.catalogue import RobotSpec
from shared.sim.defaults import DEFAULT_SPACING
from shared.sim.objects import SceneBody, add_object
from shared.sim.perturbations import Push, resolve
from shared.sim.pybullet_quiet import p
from shared.sim.robot import LinkPose, SimRobot
from shared.sim.scene import placements
from shared.sim.schedule import StepSchedule

log = logging.getLogger(__name__)

GRAVITY = (0.0, 0.0, -9.81)
SOLVER_ITERATIONS = 200


@dataclass
class WorldCounters:
    velocity_caps: int = 0  # joint-steps whose velocity had to be capped


class World:
    def __init__(
        self,
        specs: Sequence[RobotSpec],
        schedule: StepSchedule | None = None,
        objects: Sequence = (),
        spacing: float = DEFAULT_SPACING,
        gui: bool = False,
    ) -> None:
        names = [s.name for s in specs]
        if len(set(names)) != len(names):
            raise ValueError(f"a robot is named twice: {names}")
        self.schedule = schedule or StepSchedule()
        self.client = p.connect(p.GUI if gui else p.DIRECT)
        try:
            p.setGravity(*GRAVITY, physicsClientId=self.client)
            p.setTimeStep(self.schedule.physics_dt_s, physicsClientId=self.client)
            # At the default 50 iterations PyBullet's solver leaves some velocity motors well
            # short of their target (the iCub's r_shoulder_yaw reaches 72 % of a command):
            # teaching then misses the path by over 1 mm. 200 brings it within 0.3 mm, at
            # 2.7 k steps/s for the iCub (was 4.5 k), still 11x real time.
            p.setPhysicsEngineParameter(
                numSolverIterations=SOLVER_ITERATIONS, physicsClientId=self.client
            )
            p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=self.client)
            self.plane = p.loadURDF("plane.urdf", physicsClientId=self.client)
            self.robots: dict[str, SimRobot] = {
                s.name: SimRobot(s, self.client, base)
                for s, base in zip(specs, placements(specs, spacing), strict=True)
            }
            self.objects: dict[str, SceneBody] = {}
            self.object_specs: dict[str, object] = {}  # what each was built from (the scene)
            for obj in objects:
                if obj.name in self.objects:
                    raise ValueError(f"two scene objects are named {obj.name!r}")
                self.objects[obj.name] = add_object(self.client, obj)
                self.object_specs[obj.name] = obj
        except Exception:
            p.disconnect(physicsClientId=self.client)
            raise
        self.tick = 0
        self.steps = 0
        self.counters = WorldCounters()
        self._pushes: dict[str, list[Push]] = {name: [] for name in self.robots}

    @property
    def time_ns(self) -> int:
        return self.schedule.time_ns(self.steps)

    def close(self) -> None:
        if p.isConnected(self.client):
            p.disconnect(physicsClientId=self.client)

    def __enter__(self) -> World:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()

    def command(self, robot: str, velocities: np.ndarray) -> np.ndarray:
        return self.robots[robot].command(velocities)

    def perturb(self, robot: str, message: Perturbation) -> None:
        """Schedule a push or displace joints now (`PerturbationRejectedError` if invalid)."""
        action = resolve(self.robots[robot], message, self.steps, self.schedule.physics_hz)
        if isinstance(action, Push):
            self._pushes[robot].append(action)
        else:
            self.robots[robot].displace(action)

    def advance(self) -> None:
        """Run the physics to the end of the next control tick."""
        self.tick += 1
        end = self.schedule.steps_at(self.tick)
        while self.steps < end:
            for name, robot in self.robots.items():
                pushes = [q for q in self._pushes[name] if q.until_step > self.steps]
                self._pushes[name] = pushes
                for push in pushes:
                    robot.push(push.link, push.force)
            p.stepSimulation(physicsClientId=self.client)
            self.steps += 1
            for robot in self.robots.values():
                self.counters.velocity_caps += robot.cap_velocities()

    def joint_state(self, robot: str) -> tuple[np.ndarray, np.ndarray]:
        return self.robots[robot].joint_state()

    def ee_pose(self, robot: str) -> LinkPose:
        return self.robots[robot].ee_pose()

    def object_pose(self, name: str) -> LinkPose:
        return self.objects[name].pose()
