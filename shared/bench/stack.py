"""A real stack for the controller's tests: hub, PyBullet simulator, controller, over Zenoh.

The test process plays the tracker (it publishes the target pose) and watches every
state, command and status through callbacks that only append to lists.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from shared.bench.procs import Procs
from shared.bus.lifecycle import wait_for_services
from shared.bus.messages import (
    ControllerStatus,
    EndEffectorPose,
    JointState,
    JointVelocityCommand,
    Perturbation,
    Pose,
    TargetPose,
    Vector3,
)
from shared.bus.session import Bus


@dataclass
class Trace:
    states: list[JointState] = field(default_factory=list)
    poses: list[EndEffectorPose] = field(default_factory=list)
    commands: list[JointVelocityCommand] = field(default_factory=list)
    statuses: list[ControllerStatus] = field(default_factory=list)


def position(pose: EndEffectorPose) -> np.ndarray:
    p = pose.pose.position
    return np.array([p.x, p.y, p.z])


class Stack:
    def __init__(self, procs: Procs, bus: Bus, env: dict[str, str], robot: str) -> None:
        self.procs, self.bus, self.env, self.robot = procs, bus, env, robot
        keys = bus.keys
        self.trace = Trace()
        self._subscribers = [
            bus.subscribe(keys.joint_state(robot), self.trace.states.append),
            bus.subscribe(keys.ee_pose(robot), self.trace.poses.append),
            bus.subscribe(keys.command(robot), self.trace.commands.append),
            bus.subscribe(keys.controller_status(robot), self.trace.statuses.append),
        ]
        self.target_pub = bus.publisher(keys.target_pose("target"))
        self.perturb_pub = bus.publisher(keys.perturbation(robot))
        self.controller = None
        self.simulator = None
        self._n_controllers = 0
        self.goal_offset = np.zeros(3)  # the goal from the target (world axes)
        self._closed = threading.Event()
        self._target_thread: threading.Thread | None = None

    def start_hub(self) -> None:
        self.procs.start(["-m", "shared.cli", "bus"], self.env, "hub")
        assert wait_for_services(self.bus, ["bus"], timeout_s=20), self.procs.log("hub")

    def start_simulator(self, *args: str) -> None:
        self.simulator = self.procs.start(
            ["-m", "shared.cli", "simulator", "--robot", self.robot, *args], self.env, "simulator"
        )
        assert wait_for_services(self.bus, ["simulator"], timeout_s=30), self.procs.log("simulator")

    def start_controller(self, model_args: list[str], *args: str) -> str:
        """Start a controller (after stopping the last one); returns its log's name."""
        self.stop_controller()
        self._n_controllers += 1
        name = f"controller{self._n_controllers}"
        self.controller = self.procs.start(
            [
                "-m",
                "shared.cli",
                "controller",
                "--robot",
                self.robot,
                *model_args,
                "--status-rate",
                "20",
                *args,
            ],
            self.env,
            name,
        )
        self.controller_log = name
        assert wait_for_services(self.bus, ["controller"], timeout_s=30), self.procs.log(name)
        return name

    def stop_controller(self) -> None:
        if self.controller is not None and self.controller.poll() is None:
            self.controller.terminate()
            self.controller.wait(10)
            # Until the liveliness token is gone, a new controller would look alive at once.
            deadline = time.monotonic() + 5
            while "controller" in _alive(self.bus) and time.monotonic() < deadline:
                time.sleep(0.05)

    # -- acting ----------------------------------------------------------------------

    def set_target(self, target: np.ndarray) -> None:
        """Publish the target now and then every 50 ms, as the tracker does."""
        self.target = np.asarray(target, dtype=float)
        self._publish_target()
        if self._target_thread is None:
            self._target_thread = threading.Thread(target=self._keep_target, daemon=True)
            self._target_thread.start()

    @property
    def goal(self) -> np.ndarray:
        """Where the arm should end: the model's attractor beside the target."""
        return self.target + self.goal_offset

    def _publish_target(self) -> None:
        x, y, z = (float(v) for v in self.target)
        self.target_pub.put(
            TargetPose(
                header=self.target_pub.header("world"),
                pose=Pose(position=Vector3(x=x, y=y, z=z)),
            )
        )

    def _keep_target(self) -> None:
        while not self._closed.wait(0.05):
            self._publish_target()

    def close(self) -> None:
        self._closed.set()
        if self._target_thread is not None:
            self._target_thread.join(1.0)

    def wait_rest(self, speed: float = 0.01, timeout_s: float = 3.0) -> None:
        """Until the last joint state's velocities are all below `speed` (rad/s)."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.trace.states and (
                not self.trace.states[-1].velocity
                or max(abs(v) for v in self.trace.states[-1].velocity) < speed
            ):
                return
            time.sleep(0.005)

    def latest_q(self, timeout_s: float = 10.0) -> np.ndarray:
        deadline = time.monotonic() + timeout_s
        while not self.trace.states:
            assert time.monotonic() < deadline, "no joint state"
            time.sleep(0.01)
        return np.array(self.trace.states[-1].position)

    def displace_to(self, q: np.ndarray) -> None:
        """Displace the joints to q (the simulator takes offsets: from the arm at rest)."""
        self.wait_rest()
        names = self.trace.states[-1].names if self.trace.states else None
        offsets = np.asarray(q) - self.latest_q()
        self.perturb_pub.put(
            Perturbation(
                header=self.perturb_pub.header(),
                kind="displace",
                joint_names=names,
                joint_offsets=offsets.tolist(),
            )
        )

    def push(self, link: str, force: tuple[float, float, float], duration_s: float) -> None:
        fx, fy, fz = force
        self.perturb_pub.put(
            Perturbation(
                header=self.perturb_pub.header(),
                kind="push",
                link=link,
                force=Vector3(x=fx, y=fy, z=fz),
                duration_s=duration_s,
            )
        )

    def jump_target_halfway(self, q0: np.ndarray, start: np.ndarray, target: np.ndarray) -> int:
        """From rest, displace the arm to q0 (hand at `start`) and move the target to
        `target` once the hand is halfway to the goal; returns the jump's wall time (ns)."""
        self.wait_status(lambda s: s.state == "converged", time.time_ns())
        seen = len(self.trace.states)
        self.displace_to(q0)
        self._first_state_near(q0, seen)
        self.wait_pose_near(self.goal, 0.5 * np.linalg.norm(start - self.goal))
        jumped = time.time_ns()
        self.set_target(target)
        return jumped

    # -- watching --------------------------------------------------------------------

    def wait_status(self, predicate, after_ns: int, timeout_s: float = 30.0) -> ControllerStatus:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            for status in reversed(self.trace.statuses[-5:]):
                if status.header.stamp_ns > after_ns and predicate(status):
                    return status
            time.sleep(0.01)
        last = self.trace.statuses[-1] if self.trace.statuses else None
        raise AssertionError(
            f"status never matched; last {last}\n{self.procs.log(self.controller_log)[-3000:]}"
        )

    def wait_pose_near(self, point: np.ndarray, tolerance: float, timeout_s: float = 10.0) -> int:
        """Index of the first ee pose (from now on) within `tolerance` of `point`."""
        start = len(self.trace.poses)
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            for i in range(start, len(self.trace.poses)):
                if np.linalg.norm(position(self.trace.poses[i]) - point) < tolerance:
                    return i
            start = max(start, len(self.trace.poses) - 1)
            time.sleep(0.005)
        raise AssertionError(f"end effector never came within {tolerance} m of {point}")

    def reach(self, q0: np.ndarray, timeout_s: float = 30.0) -> Reach:
        """Put the arm (at rest) at q0 and wait until the controller says converged."""
        self.wait_status(lambda s: s.state == "converged", time.time_ns(), timeout_s)
        seen = len(self.trace.states)
        self.displace_to(q0)
        stamp = self._first_state_near(q0, seen)
        first = self._pose_index(stamp)
        answered = self._answered(stamp)  # later statuses come from ticks after the jump
        status = self.wait_status(lambda s: s.state == "converged", answered, timeout_s)
        # Poses, commands and statuses arrive on different keys: under load the pose trace
        # can lag the status. Wait for commands sent after the status, then for their poses.
        self._commands_after(len(self.trace.commands) + 5)
        self._pose_index(self.trace.commands[-1].state_stamp_ns)
        return Reach(self, first, len(self.trace.poses), position(self.trace.poses[first]), status)

    def _commands_after(self, count: int, timeout_s: float = 10.0) -> None:
        deadline = time.monotonic() + timeout_s
        while len(self.trace.commands) < count:
            if time.monotonic() > deadline:
                raise AssertionError(f"fewer than {count} commands after {timeout_s} s")
            time.sleep(0.002)

    def _answered(self, stamp: int, timeout_s: float = 10.0) -> int:
        """Wall time (ns) once a command answering state `stamp` (or later) has arrived."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if any(c.state_stamp_ns >= stamp for c in self.trace.commands[-50:]):
                return time.time_ns()
            time.sleep(0.002)
        raise AssertionError(f"no command answered the state stamped {stamp}")

    def _pose_index(self, stamp: int, timeout_s: float = 5.0) -> int:
        """Index of the first ee pose stamped `stamp` or later (it may still be on its way)."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            for i in range(len(self.trace.poses) - 1, -1, -1):
                if self.trace.poses[i].header.stamp_ns < stamp:
                    if i + 1 < len(self.trace.poses):
                        return i + 1
                    break
            time.sleep(0.002)
        raise AssertionError(f"no end-effector pose stamped {stamp} or later")

    def _first_state_near(self, q: np.ndarray, seen: int, timeout_s: float = 10.0) -> int:
        """Stamp of the first state (index >= seen) at posture q: the displacement's."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            states = self.trace.states[seen:]
            for state in states:
                if np.allclose(state.position, q, atol=0.02):
                    return state.header.stamp_ns
            seen += len(states)
            time.sleep(0.002)
        closest = min(
            (np.abs(np.array(st.position) - q).max() for st in self.trace.states[-2000:]),
            default=None,
        )
        raise AssertionError(
            f"the displacement to {q} never showed in the joint state (closest {closest})"
        )


@dataclass
class Reach:
    stack: Stack
    first: int  # index into trace.poses
    last: int
    start: np.ndarray
    status: ControllerStatus

    @property
    def path(self) -> np.ndarray:
        return np.array([position(p) for p in self.stack.trace.poses[self.first : self.last]])

    @property
    def stamps(self) -> np.ndarray:
        return np.array([p.header.stamp_ns for p in self.stack.trace.poses[self.first : self.last]])

    def time_to(self, tolerance: float) -> float:
        """Simulation seconds from the start until within `tolerance` of the goal."""
        near = np.linalg.norm(self.path - self.stack.goal, axis=1) < tolerance
        assert near.any(), f"never within {tolerance} m"
        return float(self.stamps[np.argmax(near)] - self.stamps[0]) / 1e9

    @property
    def error(self) -> float:
        return float(np.linalg.norm(self.path[-1] - self.stack.goal))

    def commands(self) -> np.ndarray:
        lo, hi = self.stamps[0], self.stamps[-1]
        return np.array(
            [c.velocities for c in self.stack.trace.commands if lo <= c.state_stamp_ns <= hi]
        )

    def measured_velocities(self) -> np.ndarray:
        lo, hi = self.stamps[0], self.stamps[-1]
        return np.array(
            [s.velocity for s in self.stack.trace.states if lo < s.header.stamp_ns <= hi]
        )


def _alive(bus: Bus) -> set[str]:
    from shared.bus.lifecycle import alive_services

    return set(alive_services(bus, timeout_s=0.3))


def write_model(model, path: Path) -> Path:
    model.save(path)
    return path
