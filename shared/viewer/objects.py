"""The simulator's scene description as Meshcat shapes: pure data, no connection.

A shape's `offset` is fixed in the object's frame (Meshcat's cylinder stands along its
y axis, a scene object's along z); `pose` is where the object is in the world. The
viewer sends the geometry once and then only the pose.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import meshcat.geometry as g
import numpy as np

from shared.bus.messages import ObjectPose, SceneDescription, SceneShape
from shared.viewer.transforms import message_pose_matrix

# Meshcat's cylinder axis is +y: a quarter turn about x puts it on +z.
Y_TO_Z = np.array([[1.0, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]])


@dataclass(frozen=True)
class ObjectShape:
    name: str
    geometry: g.Geometry
    color: int  # 0xRRGGBB
    opacity: float
    offset: np.ndarray  # 4x4, geometry in the object's frame
    pose: np.ndarray  # 4x4, object in the world
    signature: tuple  # what the geometry was made from: redraw when it changes


def rgb_hex(rgba) -> int:
    r, gr, b = (int(round(255 * min(max(float(c), 0.0), 1.0))) for c in rgba[:3])
    return (r << 16) | (gr << 8) | b


def geometry(shape: SceneShape) -> tuple[g.Geometry, np.ndarray]:
    """Meshcat geometry of a primitive and its offset in the object's frame."""
    if shape.shape == "box":
        return g.Box(list(shape.size)), np.eye(4)
    if shape.shape == "sphere":
        return g.Sphere(shape.size[0]), np.eye(4)
    radius, height = shape.size
    return g.Cylinder(height, radius), Y_TO_Z.copy()


def object_shapes(
    scene: SceneDescription, poses: Mapping[str, ObjectPose] | None = None
) -> list[ObjectShape]:
    """Every object of `scene`, at its pose in `poses` (the state-rate stream) if there."""
    poses = poses or {}
    shapes = []
    for shape in scene.objects:
        geom, offset = geometry(shape)
        live = poses.get(shape.name)
        pose = live.pose if live is not None else shape.pose
        shapes.append(
            ObjectShape(
                name=shape.name,
                geometry=geom,
                color=rgb_hex(shape.colour),
                opacity=min(max(float(shape.colour[3]), 0.0), 1.0),
                offset=offset,
                pose=message_pose_matrix(pose),
                signature=(shape.shape, tuple(shape.size), tuple(shape.colour)),
            )
        )
    return shapes


def robot_bases(scene: SceneDescription | None) -> dict[str, np.ndarray]:
    """Robot name -> its base pose (4x4, world) as the simulator placed it."""
    if scene is None:
        return {}
    return {robot.name: message_pose_matrix(robot.base) for robot in scene.robots}
