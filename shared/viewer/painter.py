"""One frame of the viewer: from a snapshot of the world to Meshcat commands.

Slow work (loading a robot's meshes, fetching a model and integrating its streamlines)
runs on one worker thread; `draw` only picks up what is ready, so a frame never waits
for it. `draw` is called from the one thread that talks to Meshcat.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from shared.bus.defaults import DEFAULT_TARGET
from shared.robots.catalogue import RobotSpec
from shared.viewer.model_source import FieldDrawing, ModelFetcher, field_drawing
from shared.viewer.objects import object_shapes, robot_bases
from shared.viewer.robot_model import RobotModel
from shared.viewer.scene import MeshcatScene
from shared.viewer.status import PANEL_WIDTH, StatusLines, panel_height, render_png
from shared.viewer.transforms import message_pose_matrix, model_to_world
from shared.viewer.world import RobotView, Snapshot

log = logging.getLogger(__name__)

DEFAULT_FIELD = "model"  # the field of --model-file while no controller reports a model
STATUS_PERIOD_S = 0.5  # the panel is a picture: redraw it at most this often
SAME_INSTANT_NS = 1_000_000  # a joint state and an EE pose this close belong together
RETRY_S = 5.0  # a model that could not be fetched is asked for again after this long


@dataclass
class FrameCounts:
    """What the frames did so far, for the logs and the measurements."""

    frames: int = 0
    link_updates: int = 0
    first_robot_drawn_s: float | None = None  # since the painter was made
    first_robot_drawn_unix: float | None = None  # wall clock, to compare with a launch time


@dataclass
class _Pending:
    robots: dict[str, Future] = field(default_factory=dict)
    fields: dict[str, tuple[str, Future]] = field(default_factory=dict)


class Painter:
    """Keeps a `MeshcatScene` in step with `Snapshot`s of the world."""

    def __init__(
        self,
        scene: MeshcatScene,
        find_robot: Callable[[str], RobotSpec],
        fetch_model: ModelFetcher | None,
        *,
        default_model: str | None = None,
        demos: list[np.ndarray] | None = None,
        source: str = "live bus",
    ) -> None:
        self.scene = scene
        self.find_robot = find_robot
        self.fetch_model = fetch_model
        self.default_model = default_model  # drawn when no controller reports a model
        self.demos = demos
        self.source = source
        self.counts = FrameCounts()
        self._t0 = time.monotonic()
        self._worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix="viewer-work")
        self._pending = _Pending()
        self._robots: dict[str, RobotModel] = {}
        self._robot_errors: dict[str, str] = {}
        self._fields: dict[str, FieldDrawing] = {}  # robot -> the field drawn for it
        self._field_errors: dict[str, str] = {}  # robot -> why its model is not drawn
        self._field_failed: dict[str, tuple[str, float]] = {}  # robot -> (label, when)
        self._status_lines: list[str] = []
        self._status_at = -np.inf
        self._trail_ends: dict[str, tuple[int, tuple]] = {}

    def close(self) -> None:
        self._worker.shutdown(wait=False, cancel_futures=True)

    @property
    def fields(self) -> dict[str, str]:
        """Field key -> label of the model drawn there."""
        return {key: drawing.label for key, drawing in self._fields.items()}

    @property
    def robots(self) -> list[str]:
        """Robots built in the scene so far."""
        return sorted(self._robots)

    # -- one frame ------------------------------------------------------------------------

    def draw(self, snapshot: Snapshot) -> None:
        bases = robot_bases(snapshot.scene)
        for name, view in snapshot.robots.items():
            if view.joint_state is not None:
                self._draw_robot(name, view, bases.get(name))
            self._draw_trail(name, view.trail)
        if snapshot.scene is not None:
            self.scene.set_objects(object_shapes(snapshot.scene, snapshot.objects))
        for name, target in snapshot.targets.items():
            self.scene.set_target(name, message_pose_matrix(target.pose))
        self._draw_fields(snapshot)
        self._draw_status(snapshot)
        self.counts.frames += 1

    def _draw_robot(self, name: str, view: RobotView, base: np.ndarray | None = None) -> None:
        """`base`: where the simulator says the robot stands; without it (an older
        recording) the base follows from the end-effector pose."""
        model = self._robot_model(name)
        if model is None:
            return
        if not self.scene.has_robot(name):
            self.scene.add_robot(name, model)
        if base is not None and np.abs(model.base - base).max() > 1e-9:
            model.base = base
            log.info("robot %s stands at %s (the simulator's scene)", name, base[:3, 3])
        state = view.joint_state
        positions = dict(zip(state.names, state.position, strict=True))
        poses = model.link_poses(positions)
        same_instant = view.ee_stamp_ns is not None and (
            abs(view.ee_stamp_ns - state.header.stamp_ns) <= SAME_INSTANT_NS
        )
        if base is None and same_instant and model.place_by_end_effector(view.ee_position):
            log.info("robot %s stands at %s (from its end-effector pose)", name, model.base[:3, 3])
            poses = model.link_poses(positions)
        self.counts.link_updates += self.scene.pose_robot(name, poses)
        if self.counts.first_robot_drawn_s is None:
            self.counts.first_robot_drawn_s = time.monotonic() - self._t0
            self.counts.first_robot_drawn_unix = time.time()
            log.info("first robot drawn %.2f s after start", self.counts.first_robot_drawn_s)

    def _robot_model(self, name: str) -> RobotModel | None:
        if name in self._robots or name in self._robot_errors:
            return self._robots.get(name)
        future = self._pending.robots.get(name)
        if future is None:
            log.info("robot %s on the bus: loading its URDF", name)
            self._pending.robots[name] = self._worker.submit(
                lambda: RobotModel(self.find_robot(name))
            )
            return None
        if not future.done():
            return None
        del self._pending.robots[name]
        try:
            self._robots[name] = future.result()
        except Exception as exc:  # unknown robot, unreadable URDF: one line, keep going
            self._robot_errors[name] = f"robot {name}: {exc}"
            log.error("robot %s cannot be drawn: %s", name, exc)
            return None
        return self._robots[name]

    def _draw_trail(self, name: str, trail: np.ndarray) -> None:
        end = (len(trail), tuple(trail[-1]) if len(trail) else ())
        if self._trail_ends.get(name) != end:
            self.scene.set_trail(name, trail)
            self._trail_ends[name] = end

    # -- the learned field ----------------------------------------------------------------

    def _wanted_models(self, snapshot: Snapshot) -> dict[str, tuple[str, str]]:
        """field key -> (model label, target name) for every field that should be shown.

        One field per controller that reports a model (keyed by its robot); without any,
        the `default_model` (`--model-file`) around the default target.
        """
        wanted = {
            name: (view.status.model, view.status.target or DEFAULT_TARGET)
            for name, view in snapshot.robots.items()
            if view.status is not None and view.status.model
        }
        if not wanted and self.default_model is not None:
            wanted[DEFAULT_FIELD] = (self.default_model, DEFAULT_TARGET)
        return wanted

    def _draw_fields(self, snapshot: Snapshot) -> None:
        if self.fetch_model is None:
            return
        wanted = self._wanted_models(snapshot)
        for key in [k for k in self._fields if k not in wanted]:
            self.scene.clear_field(key)
            del self._fields[key]
        for key, (label, target) in wanted.items():
            drawn = self._fields.get(key)
            if drawn is None or drawn.label != label:
                drawn = self._field_ready(key, label)
            pose = snapshot.targets.get(target)
            if drawn is not None and pose is not None:
                T = model_to_world(message_pose_matrix(pose.pose), drawn.origin)
                self.scene.place_field(key, T)

    def _field_ready(self, key: str, label: str) -> FieldDrawing | None:
        pending = self._pending.fields.get(key)
        if pending is None or pending[0] != label:
            failed = self._field_failed.get(key)
            if failed and failed[0] == label and time.monotonic() - failed[1] < RETRY_S:
                return None  # it just failed: the status says so; ask again later
            log.info("fetching model %s for %s", label, key)
            fetch = self.fetch_model
            future = self._worker.submit(lambda: field_drawing(fetch(label), label, self.demos))
            self._pending.fields[key] = (label, future)
            return None
        future = pending[1]
        if not future.done():
            return None
        del self._pending.fields[key]
        try:
            drawing = future.result()
        except Exception as exc:
            reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            self._field_errors[key] = f"model {label}: cannot fetch ({reason}); no field shown"
            self._field_failed[key] = (label, time.monotonic())
            log.warning("%s", self._field_errors[key])
            self.scene.clear_field(key)
            self._fields.pop(key, None)
            return None
        self._field_errors.pop(key, None)
        self.scene.set_field(key, drawing.streamlines, drawing.region, drawing.demos)
        self._fields[key] = drawing
        if drawing.note:
            log.info("%s", drawing.note)
        return drawing

    # -- status ---------------------------------------------------------------------------

    def status_lines(self, snapshot: Snapshot) -> list[str]:
        robots = sorted(n for n, v in snapshot.robots.items() if v.joint_state is not None)
        controllers = {n: v.status for n, v in snapshot.robots.items() if v.status is not None}
        problems = list(self._robot_errors.values()) + list(self._field_errors.values())
        problems += [f.note for f in self._fields.values() if f.note]
        health = {n: v.health for n, v in snapshot.robots.items() if v.health is not None}
        lines = StatusLines(robots, controllers, problems, self.source, health).lines()
        for robot in robots:
            if robot not in controllers:
                distance = self._distance(snapshot, robot)
                if distance is not None:
                    i = lines.index(f"{robot}: no controller status")
                    lines[i] += f", distance {distance:.3f} m"
        return lines

    def _distance(self, snapshot: Snapshot, robot: str) -> float | None:
        view = snapshot.robots[robot]
        target = snapshot.targets.get(DEFAULT_TARGET)
        if view.ee_position is None or target is None:
            return None
        p = target.pose.position
        return float(np.linalg.norm(view.ee_position - np.array([p.x, p.y, p.z])))

    def _draw_status(self, snapshot: Snapshot) -> None:
        now = time.monotonic()
        lines = self.status_lines(snapshot)
        if lines == self._status_lines or now - self._status_at < STATUS_PERIOD_S:
            return
        self.scene.set_status(render_png(lines), panel_height(len(lines)) / PANEL_WIDTH)
        self._status_lines, self._status_at = lines, now
