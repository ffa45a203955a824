"""Find a coloured ball in a rendered frame and locate its centre in the world.

The mask keeps pixels whose chromaticity (colour with brightness divided out, so shading
does not matter) is close to the ball's; the largest connected region is the ball. Its
centre lies along the ray through the region's centroid, one radius beyond the nearest
surface point the depth buffer shows (for a sphere, the nearest point lies on the line
from the camera to the centre).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from shared.targets.camera import Frame, PinholeCamera


class BallNotFoundError(RuntimeError):
    """No pixels of the ball's colour in the frame (out of view, or hidden)."""


@dataclass(frozen=True)
class Blob:
    centroid: tuple[float, float]  # (u, v) pixels: column, row
    pixels: int
    mask: np.ndarray


def chromaticity(rgb: np.ndarray) -> np.ndarray:
    rgb = rgb.astype(float)
    return rgb / np.maximum(rgb.sum(axis=-1, keepdims=True), 1.0)


def find_blob(frame: Frame, colour: tuple[float, float, float], tolerance: float = 0.08) -> Blob:
    target = np.asarray(colour[:3], dtype=float)
    target = target / max(target.sum(), 1e-9)
    close = np.linalg.norm(chromaticity(frame.rgb) - target, axis=-1) < tolerance
    close &= frame.rgb.max(axis=-1) > 30  # too dark to tell the colour
    labels, count = ndimage.label(close)
    if count == 0:
        raise BallNotFoundError("no pixels of the ball's colour in view")
    sizes = ndimage.sum_labels(close, labels, index=np.arange(1, count + 1))
    mask = labels == 1 + int(np.argmax(sizes))
    rows, cols = np.nonzero(mask)
    return Blob(
        centroid=(float(cols.mean()), float(rows.mean())), pixels=int(mask.sum()), mask=mask
    )


def locate_ball(camera: PinholeCamera, frame: Frame, blob: Blob, radius: float) -> np.ndarray:
    """World position of the centre of a ball of `radius` seen as `blob`."""
    rows, cols = np.nonzero(blob.mask)
    surface = camera.back_project(cols, rows, frame.depth[rows, cols])
    eye = np.asarray(camera.position)
    nearest = float(np.min(np.linalg.norm(surface - eye, axis=1)))
    return eye + camera.ray(*blob.centroid) * (nearest + radius)
