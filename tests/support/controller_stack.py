"""The controller tests' stack: a `RobotStack` (hub, simulator, controller on a bus of
their own) with what the tests wait for and measure: a status, a pose near a point, a
whole reach from a start posture (`Reach`), a target jump mid-motion.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shared.bus.messages import ControllerStatus, EndEffectorPose
from shared.launch.robot_stack import RobotStack


def position(pose: EndEffectorPose) -> np.ndarray:
    p = pose.pose.position
    return np.array([p.x, p.y, p.z])


class ControllerStack(RobotStack):
    """The test process plays the tracker (`set_target`) and watches every state,
    command and status (the trace keeps the messages)."""

    def __init__(self, robot: str, work_dir: Path) -> None:
        super().__init__(robot, work_dir)
        self.goal_offset = np.zeros(3)  # the goal from the target (world axes)

    @property
    def goal(self) -> np.ndarray:
        """Where the arm should end: the model's attractor beside the target."""
        assert self.published_target is not None, "no target set"
        return self.published_target + self.goal_offset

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
        log = self.controller.log()[-3000:] if self.controller is not None else ""
        raise AssertionError(f"status never matched; last {last}\n{log}")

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
    stack: ControllerStack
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
