"""Drawing into Meshcat: robots, targets, trails, the learned field and the status panel.

One `MeshcatScene` owns one Meshcat connection. Its ZMQ socket is not thread-safe
(DESIGN): call it from one thread only. Static geometry (robot meshes, the field in the
model's frame) is sent once; per frame only transforms that changed go out.
"""

from __future__ import annotations

import contextlib
import io

import meshcat
import meshcat.geometry as g
import numpy as np

from shared.viewer.robot_model import RobotModel

ROOT = "attractor"
# Default view: the camera at CAMERA_POSITION in the world, looking at CAMERA_TARGET.
CAMERA_TARGET = (0.0, 0.0, 0.45)
CAMERA_POSITION = (1.7, 1.15, 1.05)
FLOOR_HALF_SIZE_M = 1.5
FLOOR_SPACING_M = 0.25
FLOOR_COLOR = 0x9AA5B1
STATUS_SIZE_M = (0.8, 0.25)
STATUS_CENTRE = (-0.1, -0.75, 1.05)

TARGET_COLOR = 0xE8443A
TRAIL_COLOR = 0xFFD23F
STREAMLINE_COLOR = 0x2FA8E0
REGION_COLOR = 0x59D16B
DEMO_COLOR = 0xF28C28


def _hex(rgba) -> int:
    r, gr, b = (int(round(255 * float(c))) for c in rgba[:3])
    return (r << 16) | (gr << 8) | b


def _points(points: np.ndarray) -> g.PointsGeometry:
    return g.PointsGeometry(np.asarray(points, dtype=np.float32).T)


def _translation(offset) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = offset
    return T


def _floor_segments(half: float = FLOOR_HALF_SIZE_M, spacing: float = FLOOR_SPACING_M):
    ticks = np.arange(-half, half + 1e-9, spacing)
    lines = [[(t, -half, 0), (t, half, 0)] for t in ticks]
    lines += [[(-half, t, 0), (half, t, 0)] for t in ticks]
    return np.array(lines, dtype=float).reshape(-1, 3)


def _billboard(centre, camera) -> np.ndarray:
    """A transform whose +z faces the camera horizontally and whose +y is the world's up."""
    n = np.asarray(camera, float) - np.asarray(centre, float)
    n[2] = 0.0
    n /= np.linalg.norm(n)
    up = np.array([0.0, 0.0, 1.0])
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2] = np.cross(up, n), up, n
    T[:3, 3] = centre
    return T


class MeshcatScene:
    """The viewer's scene on a Meshcat server (`zmq_url`)."""

    def __init__(self, zmq_url: str) -> None:
        # Meshcat prints its URL on construction; services log instead of printing.
        with contextlib.redirect_stdout(io.StringIO()):
            self.vis = meshcat.Visualizer(zmq_url=zmq_url)
        self.root = self.vis[ROOT]
        self._poses: dict[str, dict[str, np.ndarray]] = {}
        self._targets: set[str] = set()
        self._field_transforms: dict[str, np.ndarray] = {}
        self.commands = 0  # Meshcat commands sent, for the measurements

    def _send(self, path: str):
        self.commands += 1
        return self.root[path]

    def setup(self, camera=CAMERA_POSITION, target=CAMERA_TARGET) -> None:
        self.root.delete()
        # Meshcat orbits its camera about the origin of /Cameras/default: move that to the
        # target; the camera's own position is in the y-up frame under .../rotated.
        self.vis["/Cameras/default"].set_transform(_translation(target))
        x, y, z = np.asarray(camera, float) - np.asarray(target, float)
        self.vis["/Cameras/default/rotated/<object>"].set_property("position", [x, z, -y])
        self._camera = camera
        # Meshcat's own 20 m grid renders broken in software GL: a small floor instead.
        self.vis["/Grid"].set_property("visible", False)
        self._send("floor").set_object(
            g.LineSegments(_points(_floor_segments()), g.LineBasicMaterial(color=FLOOR_COLOR))
        )

    # -- robots ---------------------------------------------------------------------------

    def add_robot(self, name: str, model: RobotModel) -> None:
        for i, part in enumerate(model.parts):
            node = self._send(f"robots/{name}/{part.link}/{i}")
            node.set_object(
                g.TriangularMeshGeometry(part.vertices, part.faces),
                g.MeshLambertMaterial(color=_hex(part.rgba), opacity=float(part.rgba[3])),
            )
            node.set_transform(part.origin)
        self._poses[name] = {}

    def pose_robot(self, name: str, poses: dict[str, np.ndarray], tolerance: float = 1e-5) -> int:
        """Send the link transforms that moved since the last call; returns how many."""
        last = self._poses.setdefault(name, {})
        sent = 0
        for link, T in poses.items():
            previous = last.get(link)
            if previous is not None and np.abs(previous - T).max() < tolerance:
                continue
            self._send(f"robots/{name}/{link}").set_transform(T)
            last[link] = T
            sent += 1
        return sent

    def has_robot(self, name: str) -> bool:
        return name in self._poses

    # -- targets and trails ---------------------------------------------------------------

    def set_target(self, name: str, T: np.ndarray) -> None:
        if name not in self._targets:
            self._send(f"targets/{name}/sphere").set_object(
                g.Sphere(0.025), g.MeshLambertMaterial(color=TARGET_COLOR, opacity=0.85)
            )
            self._send(f"targets/{name}/frame").set_object(g.triad(0.12))
            self._targets.add(name)
        self._send(f"targets/{name}").set_transform(T)

    def set_trail(self, robot: str, points: np.ndarray) -> None:
        node = self._send(f"trails/{robot}")
        if len(points) < 2:
            node.delete()
            return
        node.set_object(g.Line(_points(points), g.LineBasicMaterial(color=TRAIL_COLOR)))

    # -- the learned field ----------------------------------------------------------------

    def set_field(
        self,
        key: str,
        streamlines: np.ndarray,
        region: np.ndarray | None,
        demos: list[np.ndarray],
    ) -> None:
        """Draw a model's field in its own coordinates under `field/{key}` (segment pairs)."""
        self.clear_field(key)
        if len(streamlines):
            self._send(f"field/{key}/streamlines").set_object(
                g.LineSegments(
                    _points(streamlines), g.LineBasicMaterial(color=STREAMLINE_COLOR, opacity=0.8)
                )
            )
        if region is not None:
            self._send(f"field/{key}/region").set_object(
                g.LineSegments(_points(region), g.LineBasicMaterial(color=REGION_COLOR))
            )
        for i, demo in enumerate(demos):
            self._send(f"field/{key}/demos/{i}").set_object(
                g.Line(_points(demo), g.LineBasicMaterial(color=DEMO_COLOR))
            )

    def place_field(self, key: str, T: np.ndarray, tolerance: float = 1e-6) -> None:
        """Move the field to the target: one transform, the geometry stays where it is."""
        previous = self._field_transforms.get(key)
        if previous is not None and np.abs(previous - T).max() < tolerance:
            return
        self._send(f"field/{key}").set_transform(T)
        self._field_transforms[key] = T

    def clear_field(self, key: str) -> None:
        self._send(f"field/{key}").delete()
        self._field_transforms.pop(key, None)

    # -- status ---------------------------------------------------------------------------

    def set_status(self, png: bytes) -> None:
        """The status panel: a PNG on a thin board facing the default camera."""
        w, h = STATUS_SIZE_M
        node = self._send("status")
        node.set_object(
            g.Mesh(
                g.Box([w, h, 0.002]),
                # Front faces only: a translucent board would show its mirrored back.
                g.MeshBasicMaterial(map=g.ImageTexture(image=g.PngImage(png)), side=0),
            )
        )
        node.set_transform(_billboard(STATUS_CENTRE, getattr(self, "_camera", CAMERA_POSITION)))
