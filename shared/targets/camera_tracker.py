"""The camera source: its own PyBullet client with the scene's objects, the ball moved
to where the simulator says it is, rendered, found and located, plus noise and latency.

The robots are not in this scene: the arm never hides the ball from this camera.
"""

from __future__ import annotations

import collections
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pybullet_data

from shared.robots.scene import SceneObject
from shared.sim.objects import add_object
from shared.sim.pybullet_quiet import p
from shared.targets.blob import BallNotFoundError, find_blob, locate_ball
from shared.targets.camera import PinholeCamera

# Where the camera sits by default, relative to the ball's scene position: 1 m away.
DEFAULT_CAMERA_OFFSET = (0.0, -0.95, 0.31)


def pick_ball(objects: Sequence[SceneObject], name: str) -> SceneObject:
    for obj in objects:
        if obj.name == name:
            if obj.shape != "sphere":
                raise ValueError(
                    f"scene object {name!r} is a {obj.shape}, the camera needs a sphere"
                )
            return obj
    known = ", ".join(o.name for o in objects) or "none"
    raise ValueError(
        f"the camera looks for a ball named {name!r}; the scene's objects: {known} "
        "(give --task or --scene)"
    )


class CameraTracker:
    """`measure(ball_position)` -> the camera's estimate of the ball's centre (or raises
    `BallNotFoundError`)."""

    def __init__(
        self,
        objects: Sequence[SceneObject],
        ball: str,
        camera: PinholeCamera,
        noise_m: float = 0.0,
        random_state: int = 0,
    ) -> None:
        self.ball = pick_ball(objects, ball)
        self.camera = camera
        self.noise_m = noise_m
        self._rng = np.random.default_rng(random_state)
        self.client = p.connect(p.DIRECT)
        p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=self.client)
        p.loadURDF("plane.urdf", physicsClientId=self.client)
        self._bodies = {o.name: add_object(self.client, o) for o in objects}

    def close(self) -> None:
        if p.isConnected(self.client):
            p.disconnect(physicsClientId=self.client)

    def measure(self, ball_position: Sequence[float]) -> np.ndarray:
        body = self._bodies[self.ball.name].body
        p.resetBasePositionAndOrientation(
            body, list(ball_position), [0, 0, 0, 1], physicsClientId=self.client
        )
        frame = self.camera.render(self.client)
        blob = find_blob(frame, self.ball.colour[:3])
        estimate = locate_ball(self.camera, frame, blob, radius=self.ball.size[0])
        if self.noise_m > 0:
            estimate = estimate + self._rng.normal(0.0, self.noise_m, 3)
        return estimate


@dataclass
class DelayLine:
    """Holds values back by `latency_ns` (in whichever clock the caller uses)."""

    latency_ns: int = 0

    def __post_init__(self) -> None:
        self._queue: collections.deque = collections.deque()

    def push(self, now_ns: int, value: object) -> None:
        self._queue.append((now_ns + self.latency_ns, value))

    def due(self, now_ns: int) -> list:
        out = []
        while self._queue and self._queue[0][0] <= now_ns:
            out.append(self._queue.popleft()[1])
        return out


__all__ = ["BallNotFoundError", "CameraTracker", "DelayLine", "DEFAULT_CAMERA_OFFSET", "pick_ball"]
