"""The target's frame (paper, Fig. 17 and 23): where a task is encoded.

A point x in the world is seen from the target as R^T (x - p), where p and R are the
target's position and orientation in the world; a velocity v in that frame is R v in the
world. Works on one point (3,) or a batch (n, 3).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

QUATERNION_TOLERANCE = 1e-3  # |q| may differ from 1 by this much (float32 round trips)


class InvalidPoseError(ValueError):
    """A pose with a non-finite value or a quaternion that is not of unit length."""


@dataclass(frozen=True)
class TargetFrame:
    position: np.ndarray  # (3,), world
    rotation: np.ndarray  # (3, 3), target axes in world coordinates

    @classmethod
    def from_pose(cls, position: np.ndarray, quaternion_xyzw: np.ndarray) -> TargetFrame:
        """The frame of a pose; `InvalidPoseError` names what is wrong with it."""
        p = np.asarray(position, dtype=float)
        q = np.asarray(quaternion_xyzw, dtype=float)
        if p.shape != (3,) or q.shape != (4,):
            raise InvalidPoseError(f"pose needs 3 + 4 values, got {p.shape} and {q.shape}")
        if not (np.all(np.isfinite(p)) and np.all(np.isfinite(q))):
            raise InvalidPoseError("pose has a non-finite value")
        norm = float(np.linalg.norm(q))
        if abs(norm - 1.0) > QUATERNION_TOLERANCE:
            raise InvalidPoseError(f"orientation quaternion has norm {norm:.4g}, not 1")
        return cls(p, Rotation.from_quat(q / norm).as_matrix())

    @classmethod
    def at(cls, position: np.ndarray) -> TargetFrame:
        """A frame at `position` with the world's orientation."""
        return cls(np.asarray(position, dtype=float), np.eye(3))

    def to_local(self, X: np.ndarray) -> np.ndarray:
        """World points -> points in this frame."""
        return (np.asarray(X, dtype=float) - self.position) @ self.rotation

    def to_world(self, X: np.ndarray) -> np.ndarray:
        """Points in this frame -> world points."""
        return np.asarray(X, dtype=float) @ self.rotation.T + self.position

    def velocity_to_world(self, V: np.ndarray) -> np.ndarray:
        """Velocities in this frame -> world velocities (the frame's own motion left out)."""
        return np.asarray(V, dtype=float) @ self.rotation.T
