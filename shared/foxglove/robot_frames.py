"""A robot drawn by Foxglove from a recording alone: its frames and its link geometry.

Frames: world -> ROBOT/base (where the simulator placed it) -> ROBOT/LINK for every URDF
link, posed by pinocchio from the joint state (the viewer's `RobotModel`, the same URDF and
fixed joints the controller's kinematics use). Geometry: one scene entity per link,
frame-locked to the link's frame, each visual part an embedded binary STL (`ModelPrimitive`)
of the viewer's simplified mesh, so the 3D panel moves the robot by the transforms alone.
STL rather than glTF: it has no up-axis convention to get wrong (glTF's is +Y).
"""

from __future__ import annotations

import base64
import functools
from collections.abc import Sequence

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

from shared.bus.messages import Header, Pose, Quaternion, Vector3
from shared.foxglove.messages import (
    Color,
    JointStates,
    JointValue,
    ModelPrimitive,
    SceneEntity,
    SceneUpdate,
    foxglove_time,
)
from shared.robots.catalogue import RobotSpec
from shared.viewer.robot_model import RobotModel
from shared.viewer.transforms import pose_matrix

WORLD = "world"


def base_frame(robot: str) -> str:
    return f"{robot}/base"


def link_frame(robot: str, link: str) -> str:
    return f"{robot}/{link}"


def matrix_pose(T: np.ndarray) -> Pose:
    x, y, z = (float(v) for v in T[:3, 3])
    qx, qy, qz, qw = (float(v) for v in Rotation.from_matrix(T[:3, :3]).as_quat())
    return Pose(position=Vector3(x=x, y=y, z=z), orientation=Quaternion(x=qx, y=qy, z=qz, w=qw))


def transform_dicts(frames: Sequence[tuple[str, str]], Ts: np.ndarray, stamp: dict) -> list[dict]:
    """FrameTransforms (parent, child) with poses Ts (n, 4, 4) as plain JSON data: the
    simulator sends these every tick, and building pydantic models of them cost 1-2 ms a
    tick (measured), this a tenth of it. One batched rotation-to-quaternion call
    (pinocchio's Quaternion from a matrix leaked about 80 bytes a call: 250 MB an hour)."""
    if not frames:
        return []
    quats = Rotation.from_matrix(Ts[:, :3, :3]).as_quat().tolist()  # x, y, z, w
    translations = Ts[:, :3, 3].tolist()
    return [
        {
            "timestamp": stamp,
            "parent_frame_id": parent,
            "child_frame_id": child,
            "translation": {"x": x, "y": y, "z": z},
            "rotation": {"x": qx, "y": qy, "z": qz, "w": qw},
        }
        for (parent, child), (x, y, z), (qx, qy, qz, qw) in zip(
            frames, translations, quats, strict=True
        )
    ]


class RobotFrames:
    """One simulated robot's transforms, joint states and visuals as Foxglove messages."""

    def __init__(
        self,
        name: str,
        spec: RobotSpec,
        base_position: Sequence[float],
        base_orientation: Sequence[float],
    ) -> None:
        self.name = name
        self.spec = spec
        self.model = RobotModel(spec)
        self.base = pose_matrix(base_position, base_orientation)

    def transforms(self, positions: Sequence[float], stamp_ns: int) -> list[dict]:
        """world -> base, then base -> every link, for the controlled joints' positions (as
        `transform_dict`s)."""
        stamp = foxglove_time(stamp_ns).model_dump()
        by_name = dict(zip(self.spec.joint_names, positions, strict=True))
        base = base_frame(self.name)
        links = self.model.link_poses_in_base(by_name)
        frames = [(WORLD, base)] + [(base, link_frame(self.name, link)) for link in links]
        return transform_dicts(frames, np.stack([self.base, *links.values()]), stamp)

    def joint_states(
        self,
        header: Header,
        positions: Sequence[float],
        velocities: Sequence[float],
        efforts: Sequence[float],
    ) -> JointStates:
        joints = [
            JointValue(name=n, position=float(q), velocity=float(v), effort=float(e))
            for n, q, v, e in zip(
                self.spec.joint_names, positions, velocities, efforts, strict=True
            )
        ]
        return JointStates(header=header, joints=joints)

    def visuals(self, header: Header) -> SceneUpdate:
        """Every link's visual parts, in its frame (published rarely: it holds the meshes)."""
        stamp = foxglove_time(header.stamp_ns)
        entities = [
            SceneEntity(
                timestamp=stamp,
                frame_id=link_frame(self.name, link),
                id=f"{self.name}/{link}",
                models=models,
            )
            for link, models in self._link_models.items()
        ]
        return SceneUpdate(header=header, entities=entities)

    @functools.cached_property
    def _link_models(self) -> dict[str, list[ModelPrimitive]]:
        """Each link's meshes as embedded STL, built once: they never change, and the
        iCub's are 2.4 MB, exported on the simulator's tick thread."""
        parts: dict[str, list[ModelPrimitive]] = {}
        for part in self.model.parts:
            stl = trimesh.Trimesh(part.vertices, part.faces, process=False).export(file_type="stl")
            parts.setdefault(part.link, []).append(
                ModelPrimitive(
                    pose=matrix_pose(part.origin),
                    color=Color.of(part.rgba),
                    media_type="model/stl",
                    data=base64.b64encode(stl).decode(),
                )
            )
        return parts
