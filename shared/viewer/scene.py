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
import zmq
from meshcat.visualizer import ViewerWindow

from shared.viewer.objects import ObjectShape, rgb_hex
from shared.viewer.robot_model import RobotModel

ROOT = "attractor"
POSE_TOLERANCE = 1e-4  # a link that moved less than this (m, rad) is not sent again
# Default view: the camera at CAMERA_POSITION in the world, looking at CAMERA_TARGET.
CAMERA_TARGET = (0.1, 0.05, 0.4)
CAMERA_POSITION = (1.55, 1.05, 0.95)
FLOOR_HALF_SIZE_M = 1.5
FLOOR_SPACING_M = 0.25
FLOOR_COLOR = 0x9AA5B1
STATUS_WIDTH_M = 0.5
# The panel hangs between the target of the view and the camera, up and to the left.
STATUS_DEPTH, STATUS_LEFT_M, STATUS_UP_M = 0.6, 0.3, 0.22

TARGET_COLOR = 0xE8443A
TRAIL_COLOR = 0xFFD23F
STREAMLINE_COLOR = 0x2FA8E0
REGION_COLOR = 0x59D16B
DEMO_COLOR = 0xF28C28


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


def _facing(centre, camera) -> np.ndarray:
    """A transform at `centre` whose +z points at the camera, +y as close to up as it can."""
    n = np.asarray(camera, float) - np.asarray(centre, float)
    n /= np.linalg.norm(n)
    x = np.cross([0.0, 0.0, 1.0], n)
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2] = x, np.cross(n, x), n
    T[:3, 3] = centre
    return T


def _status_pose(camera, target) -> np.ndarray:
    camera, target = np.asarray(camera, float), np.asarray(target, float)
    T = _facing(target + STATUS_DEPTH * (camera - target), camera)
    T[:3, 3] += -STATUS_LEFT_M * T[:3, 0] + STATUS_UP_M * T[:3, 1]
    return T


class _Window(ViewerWindow):
    """Meshcat's window with a ZMQ context of its own (its class shares one), so that
    closing one scene does not end another's."""

    def __init__(self, zmq_url: str) -> None:
        self.context = zmq.Context()
        super().__init__(zmq_url, start_server=False, server_args=[])


class MeshcatScene:
    """The viewer's scene on a Meshcat server (`zmq_url`)."""

    def __init__(self, zmq_url: str) -> None:
        # Meshcat prints its URL on construction; services log instead of printing.
        with contextlib.redirect_stdout(io.StringIO()):
            self.vis = meshcat.Visualizer(window=_Window(zmq_url))
        self.root = self.vis[ROOT]
        self._poses: dict[str, dict[str, np.ndarray]] = {}
        self._targets: set[str] = set()
        self._objects: dict[str, tuple] = {}  # name -> signature of the geometry drawn
        self._object_poses: dict[str, np.ndarray] = {}
        self._field_transforms: dict[str, np.ndarray] = {}
        self.commands = 0  # Meshcat commands sent, for the measurements
        self._status_pose = _status_pose(CAMERA_POSITION, CAMERA_TARGET)

    def close(self) -> None:
        """Close the ZMQ sockets: left open, pyzmq's context blocks the interpreter's exit.

        Meshcat's window opens a socket, asks for the URL and opens another, leaving the
        first one behind; destroying our own context closes both.
        """
        self.vis.window.context.destroy(linger=0)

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
        self._status_pose = _status_pose(camera, target)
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
                g.MeshLambertMaterial(color=rgb_hex(part.rgba), opacity=float(part.rgba[3])),
            )
            node.set_transform(part.origin)
        self._poses[name] = {}

    def pose_robot(
        self, name: str, poses: dict[str, np.ndarray], tolerance: float = POSE_TOLERANCE
    ) -> int:
        """Send the link transforms that moved since the last call; returns how many.

        A held arm jitters by micrometres in the simulator; below `tolerance` (m, and
        rad in the rotation's entries) nothing visible changes, so nothing is sent.
        """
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

    # -- scene objects ----------------------------------------------------------------------

    def set_objects(self, shapes: list[ObjectShape], tolerance: float = POSE_TOLERANCE) -> int:
        """Draw the scene's objects: geometry when new or changed, else only moved poses;
        objects no longer in the scene are removed. Returns how many commands went out."""
        sent = 0
        for name in [n for n in self._objects if n not in {s.name for s in shapes}]:
            self._send(f"objects/{name}").delete()
            del self._objects[name]
            self._object_poses.pop(name, None)
            sent += 1
        for shape in shapes:
            if self._objects.get(shape.name) != shape.signature:
                node = self._send(f"objects/{shape.name}/shape")
                node.set_object(
                    shape.geometry,
                    g.MeshLambertMaterial(color=shape.color, opacity=shape.opacity),
                )
                node.set_transform(shape.offset)
                self._objects[shape.name] = shape.signature
                self._object_poses.pop(shape.name, None)
                sent += 1
            previous = self._object_poses.get(shape.name)
            if previous is None or np.abs(previous - shape.pose).max() >= tolerance:
                self._send(f"objects/{shape.name}").set_transform(shape.pose)
                self._object_poses[shape.name] = shape.pose
                sent += 1
        return sent

    @property
    def objects(self) -> list[str]:
        return sorted(self._objects)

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
        # Hidden until `place_field` puts it at its target: not at the world's origin.
        self._send(f"field/{key}").set_property("visible", False)

    def place_field(self, key: str, T: np.ndarray, tolerance: float = 1e-6) -> None:
        """Move the field to the target: one transform, the geometry stays where it is."""
        previous = self._field_transforms.get(key)
        if previous is not None and np.abs(previous - T).max() < tolerance:
            return
        node = self._send(f"field/{key}")
        node.set_transform(T)
        if previous is None:
            node.set_property("visible", True)
        self._field_transforms[key] = T

    def clear_field(self, key: str) -> None:
        self._send(f"field/{key}").delete()
        self._field_transforms.pop(key, None)

    # -- status ---------------------------------------------------------------------------

    def set_status(self, png: bytes, aspect: float) -> None:
        """The status panel: a PNG (height / width = `aspect`) on a board facing the camera."""
        width = STATUS_WIDTH_M
        node = self._send("status")
        node.set_object(
            g.Mesh(
                g.Box([width, width * aspect, 0.002]),
                # Front faces only: the board's back would show the text mirrored.
                g.MeshBasicMaterial(map=g.ImageTexture(image=g.PngImage(png)), side=0),
            )
        )
        node.set_transform(self._status_pose)
