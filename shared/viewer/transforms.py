"""Homogeneous transforms from bus poses, and the target's frame as the controller uses it."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from shared.bus.messages import Pose


def pose_matrix(position, quaternion_xyzw) -> np.ndarray:
    """4x4 transform of a position (3,) and a unit quaternion, scalar last."""
    T = np.eye(4)
    T[:3, :3] = Rotation.from_quat(np.asarray(quaternion_xyzw, dtype=float)).as_matrix()
    T[:3, 3] = np.asarray(position, dtype=float)
    return T


def message_pose_matrix(pose: Pose) -> np.ndarray:
    p, q = pose.position, pose.orientation
    return pose_matrix((p.x, p.y, p.z), (q.x, q.y, q.z, q.w))


def apply(T: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Points (..., 3) mapped by the transform T."""
    points = np.asarray(points, dtype=float)
    return points @ T[:3, :3].T + T[:3, 3]


def model_to_world(target: np.ndarray, origin: np.ndarray) -> np.ndarray:
    """Transform from a model's coordinates to the world, as the controller reads a model.

    The model's input is the end effector in the target's frame shifted so that the target
    sits on the model's first attractor `origin` (0 for a model trained in the target
    frame): world = p_target + R_target (x - origin).
    """
    shift = np.eye(4)
    shift[:3, 3] = -np.asarray(origin, dtype=float)
    return target @ shift
