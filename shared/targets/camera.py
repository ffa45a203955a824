"""A simulated pinhole camera: PyBullet's TinyRenderer (works in DIRECT) and the way back
from a pixel and its depth-buffer value to a point in the world.

PyBullet's matrices are OpenGL's, flattened column-major. The depth buffer holds
window-space depth in [0, 1], non-linear in distance; back-projection goes through
normalised device coordinates, `z_ndc = 2 d - 1`, and the inverse of projection x view,
which undoes both the perspective and that non-linearity at once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shared.sim.pybullet_quiet import p

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class Frame:
    rgb: np.ndarray  # (h, w, 3) uint8
    depth: np.ndarray  # (h, w) float, the depth buffer in [0, 1]


@dataclass(frozen=True)
class PinholeCamera:
    position: Vec3
    target: Vec3
    up: Vec3 = (0.0, 0.0, 1.0)
    fov_deg: float = 60.0  # vertical
    width: int = 320
    height: int = 240
    near: float = 0.05
    far: float = 5.0

    @property
    def view(self) -> list[float]:
        return p.computeViewMatrix(self.position, self.target, self.up)

    @property
    def projection(self) -> list[float]:
        return p.computeProjectionMatrixFOV(
            self.fov_deg, self.width / self.height, self.near, self.far
        )

    def render(self, client: int) -> Frame:
        _, _, rgba, depth, _ = p.getCameraImage(
            self.width,
            self.height,
            viewMatrix=self.view,
            projectionMatrix=self.projection,
            renderer=p.ER_TINY_RENDERER,
            flags=p.ER_NO_SEGMENTATION_MASK,
            physicsClientId=client,
        )
        rgba = np.asarray(rgba, dtype=np.uint8).reshape(self.height, self.width, 4)
        depth = np.asarray(depth, dtype=float).reshape(self.height, self.width)
        return Frame(rgb=rgba[:, :, :3], depth=depth)

    def _clip_to_world(self) -> np.ndarray:
        V = np.asarray(self.view).reshape(4, 4).T
        P = np.asarray(self.projection).reshape(4, 4).T
        return np.linalg.inv(P @ V)

    def back_project(self, u: np.ndarray, v: np.ndarray, depth: np.ndarray) -> np.ndarray:
        """World points (n, 3) of pixels (column u, row v; may be fractional) at depth-buffer
        values `depth`."""
        u, v, depth = (np.atleast_1d(np.asarray(a, dtype=float)) for a in (u, v, depth))
        # TinyRenderer samples pixel (u, v) at a corner, not its centre, and its rows run
        # downwards (measured here: centre sampling put balls half a pixel off, 2-3 mm at
        # 1 m, in both axes).
        ndc = np.stack(
            [
                2.0 * u / self.width - 1.0,
                1.0 - 2.0 * (v + 1.0) / self.height,
                2.0 * depth - 1.0,
                np.ones_like(u),
            ]
        )
        world = self._clip_to_world() @ ndc
        return (world[:3] / world[3]).T

    def ray(self, u: float, v: float) -> np.ndarray:
        """Unit direction from the camera through pixel (u, v)."""
        far_point = self.back_project(u, v, 1.0)[0]
        d = far_point - np.asarray(self.position)
        return d / np.linalg.norm(d)
