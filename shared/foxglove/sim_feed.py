"""What the simulator adds to the bus for Foxglove: every frame, joint states, geometry.

Per tick: one `FrameTransforms` of every robot's base and links and every object, and a
`JointStates` per robot. Rarely (they do not change): each robot's link geometry and the
objects' shapes, as `SceneUpdate`s frame-locked to those frames.
"""

from __future__ import annotations

import json

import numpy as np

from shared.bus.messages import Header, Pose, Vector3
from shared.foxglove.messages import (
    Color,
    CubePrimitive,
    CylinderPrimitive,
    JointStates,
    SceneEntity,
    SceneUpdate,
    SpherePrimitive,
    foxglove_time,
)
from shared.foxglove.robot_frames import WORLD, RobotFrames, transform_dicts
from shared.robots.scene import SceneObject
from shared.sim.world import World
from shared.viewer.transforms import pose_matrix


def object_frame(name: str) -> str:
    return f"objects/{name}"


def object_entity(obj: SceneObject, stamp_ns: int) -> SceneEntity:
    """A scene object's primitive, in its own frame (sizes as SceneObject gives them)."""
    colour, at = Color.of(obj.colour), Pose()
    entity = {"timestamp": foxglove_time(stamp_ns), "frame_id": object_frame(obj.name)}
    if obj.shape == "box":
        size = Vector3(x=obj.size[0], y=obj.size[1], z=obj.size[2])
        shapes = {"cubes": [CubePrimitive(pose=at, size=size, color=colour)]}
    elif obj.shape == "cylinder":
        radius, height = obj.size
        size = Vector3(x=2 * radius, y=2 * radius, z=height)
        shapes = {"cylinders": [CylinderPrimitive(pose=at, size=size, color=colour)]}
    else:
        d = 2 * obj.size[0]
        shapes = {"spheres": [SpherePrimitive(pose=at, size=Vector3(x=d, y=d, z=d), color=colour)]}
    return SceneEntity(id=object_frame(obj.name), **entity, **shapes)


class SimFeed:
    """The Foxglove messages of one simulated world."""

    def __init__(self, world: World) -> None:
        self.world = world
        self.robots = {
            name: RobotFrames(name, robot.spec, robot.base_position, robot.spec.base_orientation)
            for name, robot in world.robots.items()
        }

    def transforms(self, header: Header) -> bytes:
        """The tick's `FrameTransforms`, serialised (see `transform_dicts`)."""
        stamp = header.stamp_ns
        out = []
        for name, frames in self.robots.items():
            q, _v = self.world.joint_state(name)
            out += frames.transforms(q, stamp)
        time = foxglove_time(stamp).model_dump()
        names = list(self.world.objects)
        if names:
            poses = [self.world.object_pose(name) for name in names]
            Ts = np.stack([pose_matrix(p.position, p.orientation) for p in poses])
            out += transform_dicts([(WORLD, object_frame(n)) for n in names], Ts, time)
        return json.dumps({"header": header.model_dump(), "transforms": out}).encode()

    def joint_states(self, name: str, header: Header) -> JointStates:
        q, v = self.world.joint_state(name)
        efforts = self.world.robots[name].joint_efforts()
        return self.robots[name].joint_states(header, q, v, efforts)

    def visuals(self, name: str, header: Header) -> SceneUpdate:
        return self.robots[name].visuals(header)

    def objects(self, header: Header) -> SceneUpdate:
        entities = [object_entity(o, header.stamp_ns) for o in self.world.object_specs.values()]
        return SceneUpdate(header=header, entities=entities)
