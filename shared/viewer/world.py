"""What the viewer knows of the world: the latest message per robot, target and object,
and the simulator's scene description.

Bus callbacks (Zenoh's threads) or the log player call `update`; the drawing thread
calls `snapshot` and gets plain copies, so nothing is shared while Meshcat is talked to.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field

import numpy as np

from shared.bus.messages import (
    ControllerStatus,
    EndEffectorPose,
    JointState,
    LoopHealth,
    Message,
    ObjectPose,
    SceneDescription,
    TargetPose,
)
from shared.viewer.trail import Trail

TRAIL_SECONDS = 5.0


@dataclass
class RobotView:
    joint_state: JointState | None = None
    ee_position: np.ndarray | None = None
    ee_stamp_ns: int | None = None
    trail: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    status: ControllerStatus | None = None
    health: LoopHealth | None = None  # the controller's last second


@dataclass
class Snapshot:
    robots: dict[str, RobotView]
    targets: dict[str, TargetPose]
    messages: int  # received so far, all kinds
    scene: SceneDescription | None = None  # the simulator's, when it publishes one
    objects: dict[str, ObjectPose] = field(default_factory=dict)


class WorldState:
    """Latest joint state, end-effector trail and controller status per robot; targets."""

    def __init__(self, trail_seconds: float = TRAIL_SECONDS) -> None:
        self._lock = threading.Lock()
        self._robots: dict[str, RobotView] = {}
        self._trails: dict[str, Trail] = {}
        self._targets: dict[str, TargetPose] = {}
        # One description per simulator, told apart by the robots it simulates (two
        # simulators on one bus cannot both publish the same robot).
        self._scenes: dict[tuple[str, ...], SceneDescription] = {}
        self._objects: dict[str, ObjectPose] = {}
        self._trail_seconds = trail_seconds
        self.messages = 0

    def update(self, relative_key: str, message: Message) -> None:
        """File a message by its key relative to the prefix (`robots/NAME/joint_state`...)."""
        parts = relative_key.split("/")
        with self._lock:
            self.messages += 1
            if len(parts) == 3 and parts[0] == "robots":
                self._robot_message(parts[1], parts[2], message)
            elif len(parts) == 3 and parts[0] == "targets" and isinstance(message, TargetPose):
                self._targets[parts[1]] = message
            elif parts == ["sim", "scene"] and isinstance(message, SceneDescription):
                self._scenes[tuple(r.name for r in message.robots)] = message
            elif len(parts) == 3 and parts[0] == "objects" and isinstance(message, ObjectPose):
                self._objects[parts[1]] = message
            elif len(parts) == 3 and isinstance(message, ControllerStatus):
                self._robot(parts[1]).status = message
            elif len(parts) == 3 and isinstance(message, LoopHealth):
                self._robot(parts[1]).health = message

    def _robot(self, name: str) -> RobotView:
        return self._robots.setdefault(name, RobotView())

    def _robot_message(self, name: str, topic: str, message: Message) -> None:
        if topic == "joint_state" and isinstance(message, JointState):
            self._robot(name).joint_state = message
        elif topic == "ee_pose" and isinstance(message, EndEffectorPose):
            p = message.pose.position
            position = np.array([p.x, p.y, p.z])
            view = self._robot(name)
            view.ee_position, view.ee_stamp_ns = position, message.header.stamp_ns
            trail = self._trails.setdefault(name, Trail(self._trail_seconds))
            trail.add(message.header.stamp_ns / 1e9, position)

    def snapshot(self) -> Snapshot:
        with self._lock:
            robots = {
                name: RobotView(
                    joint_state=view.joint_state,
                    ee_position=view.ee_position,
                    ee_stamp_ns=view.ee_stamp_ns,
                    trail=self._trails[name].points() if name in self._trails else np.zeros((0, 3)),
                    status=view.status,
                    health=view.health,
                )
                for name, view in self._robots.items()
            }
            return Snapshot(
                robots=robots,
                targets=dict(self._targets),
                messages=self.messages,
                scene=merged_scene(list(self._scenes.values())),
                objects=dict(self._objects),
            )


def merged_scene(scenes: list[SceneDescription]) -> SceneDescription | None:
    """Several simulators' descriptions as one: every robot, objects by name (first wins)."""
    if not scenes:
        return None
    if len(scenes) == 1:
        return scenes[0]
    objects = {}
    for scene in scenes:
        for shape in scene.objects:
            objects.setdefault(shape.name, shape)
    return SceneDescription(
        header=max((s.header for s in scenes), key=lambda h: h.stamp_ns),
        robots=[robot for scene in scenes for robot in scene.robots],
        objects=list(objects.values()),
    )
