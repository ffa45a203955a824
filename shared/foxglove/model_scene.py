"""A learned model drawn for Foxglove: region C, streamlines, the attractor, its data.

In the model's own coordinates, frame `ROBOT/model`: the controller publishes that frame
(the target's, world -> target) as the target moves, so the scene is computed once per
model and follows the target by the transform alone.
"""

from __future__ import annotations

import numpy as np

from shared.bus.messages import Header, Pose, Vector3
from shared.ds.model import StableDS
from shared.foxglove.messages import (
    LINE_LIST,
    Color,
    FrameTransforms,
    KeyValuePair,
    LinePrimitive,
    SceneEntity,
    SceneUpdate,
    SpherePrimitive,
    foxglove_time,
)
from shared.foxglove.robot_frames import WORLD, matrix_pose
from shared.viewer.field import box_segments, region_box, streamlines

REGION_COLOUR = Color(r=0.2, g=0.6, b=1.0, a=0.8)
FLOW_COLOUR = Color(r=1.0, g=0.55, b=0.1, a=0.9)
DEMO_COLOUR = Color(r=0.85, g=0.1, b=0.6, a=1.0)
ATTRACTOR_COLOUR = Color(r=0.1, g=0.8, b=0.2, a=1.0)
ATTRACTOR_SIZE_M = 0.01


def model_frame(robot: str) -> str:
    return f"{robot}/model"


MAX_POINTS_PER_LINE = 100  # a streamline's RK4 path has up to 401 points: thinned
DECIMALS = 5  # 10 um: what a drawing needs, and a third of the JSON's size


def _points(P: np.ndarray) -> list[Vector3]:
    P = np.round(np.asarray(P, dtype=float), DECIMALS)
    return [Vector3(x=x, y=y, z=z) for x, y, z in P.tolist()]


def _thinned(path: np.ndarray) -> np.ndarray:
    step = max(1, int(np.ceil(len(path) / MAX_POINTS_PER_LINE)))
    return path if step == 1 else np.vstack([path[::step], path[-1:]])


def model_scene(
    model: StableDS, label: str, robot: str, header: Header, demos: list | None = None
) -> SceneUpdate:
    """Region C's box, the field's streamlines from its faces, the attractor, and the
    demonstrations' paths (`demos`, each (n_i, 3), in the model's coordinates) if known."""
    stamp = foxglove_time(header.stamp_ns)
    frame = model_frame(robot)
    lines = []
    box = region_box(model)
    if box is not None:
        lower, upper = box
        lines.append(
            LinePrimitive(
                type=LINE_LIST, points=_points(box_segments(lower, upper)), color=REGION_COLOUR
            )
        )
        for path in streamlines(model, lower, upper).paths:
            if len(path) > 1:
                lines.append(
                    LinePrimitive(points=_points(_thinned(path)), thickness=1.0, color=FLOW_COLOUR)
                )
    for path in demos or []:
        lines.append(
            LinePrimitive(
                points=_points(_thinned(np.asarray(path))), thickness=3.0, color=DEMO_COLOUR
            )
        )
    x, y, z = (float(v) for v in model.attractors[0])
    d = ATTRACTOR_SIZE_M
    attractor = SpherePrimitive(
        pose=Pose(position=Vector3(x=x, y=y, z=z)),
        size=Vector3(x=d, y=d, z=d),
        color=ATTRACTOR_COLOUR,
    )
    entity = SceneEntity(
        timestamp=stamp,
        frame_id=frame,
        id=f"{robot}/model",
        metadata=[
            KeyValuePair(key="model", value=label),
            KeyValuePair(key="K", value=str(model.n_components)),
            KeyValuePair(key="dataset", value=model.data_hash_),
        ],
        lines=lines,
        spheres=[attractor],
    )
    return SceneUpdate(header=header, entities=[entity])


def model_frame_transforms(robot: str, position, rotation, header: Header) -> FrameTransforms:
    """world -> ROBOT/model: the target's frame, in which the model reads positions."""
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = rotation, position
    pose = matrix_pose(T)
    return FrameTransforms.model_validate(
        {
            "header": header,
            "transforms": [
                {
                    "timestamp": foxglove_time(header.stamp_ns),
                    "parent_frame_id": WORLD,
                    "child_frame_id": model_frame(robot),
                    "translation": pose.position,
                    "rotation": pose.orientation,
                }
            ],
        }
    )
