"""Teaching over the bus: play joint paths on a simulated arm while recording it.

The simulator (`attractor simulator --robot R`, lock-step preferred) publishes the arm's
states; each state is answered with a joint velocity command that answers its stamp, so
in lock-step the simulation advances exactly one period per answer and a run is
deterministic. Between demonstrations the arm moves to the next path's first posture
(minimum jerk in joint space) and settles; each demonstration is bracketed by
`DemoMarker`s stamped with the states at which it starts and ends (docs/robots.md).
The target's pose is published with every answer, so the recording holds the frame the
demonstrations are extracted in.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from shared.bus.messages import (
    DemoMarker,
    JointState,
    JointVelocityCommand,
    Pose,
    Quaternion,
    TargetPose,
    Vector3,
)
from shared.bus.session import Bus
from shared.robots.catalogue import RobotSpec
from shared.robots.kinematics import Kinematics
from shared.teach.follow import PathPlayer, deadbeat, move_to

log = logging.getLogger(__name__)


class TeachError(RuntimeError):
    """The simulator is not there or stopped answering; one line for the user."""


@dataclass(frozen=True)
class TeachTarget:
    name: str
    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)


@dataclass(frozen=True)
class TaughtDemo:
    label: int
    start_stamp_ns: int
    end_stamp_ns: int
    samples: int
    max_error_m: float  # end effector (FK of the measured joints) from the path


class _Link:
    """The bus side: the arm's states in, commands, target poses and markers out."""

    def __init__(self, bus: Bus, spec: RobotSpec, target: TeachTarget, timeout_s: float):
        keys = bus.keys
        self.spec = spec
        self.timeout_s = timeout_s
        self.states = bus.inbox(keys.joint_state(spec.name))
        self.commands = bus.publisher(keys.command(spec.name))
        self.markers = bus.publisher(keys.demo_marker(spec.name))
        self.target_pub = bus.publisher(keys.target_pose(target.name))
        self.target_pose = Pose(
            position=Vector3(x=target.position[0], y=target.position[1], z=target.position[2]),
            orientation=Quaternion(
                x=target.orientation[0],
                y=target.orientation[1],
                z=target.orientation[2],
                w=target.orientation[3],
            ),
        )
        self.last_stamp = -1
        self._order: np.ndarray | None = None

    def next_state(self) -> tuple[JointState, np.ndarray]:
        """The next state with a new stamp (lock-step re-sends a tick that waits)."""
        deadline = time.monotonic() + self.timeout_s
        while (left := deadline - time.monotonic()) > 0:
            state = self.states.get(timeout=left)
            if state is None:
                break
            if state.header.stamp_ns > self.last_stamp:
                self.last_stamp = state.header.stamp_ns
                return state, self._positions(state)
        raise TeachError(
            f"no joint state from the simulator for {self.spec.name} within {self.timeout_s:g} s"
            f" (is `attractor simulator --robot {self.spec.name} --lockstep` running on this bus?)"
        )

    def _positions(self, state: JointState) -> np.ndarray:
        if self._order is None:
            missing = set(self.spec.joint_names) - set(state.names)
            if missing:
                raise TeachError(f"{self.spec.name}: the joint state lacks {sorted(missing)}")
            self._order = np.array([state.names.index(n) for n in self.spec.joint_names])
        return np.asarray(state.position)[self._order]

    def answer(self, state: JointState, velocities: np.ndarray) -> None:
        stamp = state.header.stamp_ns
        header = self.target_pub.header("world").model_copy(update={"stamp_ns": stamp})
        self.target_pub.put(TargetPose(header=header, pose=self.target_pose))
        self.commands.put(
            JointVelocityCommand(
                header=self.commands.header(),
                names=list(self.spec.joint_names),
                velocities=[float(v) for v in velocities],
                state_stamp_ns=stamp,
                model="teach",
            )
        )

    def mark(self, state: JointState, demo: int, event: str) -> None:
        header = self.markers.header().model_copy(update={"stamp_ns": state.header.stamp_ns})
        self.markers.put(DemoMarker(header=header, robot=self.spec.name, demo=demo, event=event))


def teach(
    bus: Bus,
    spec: RobotSpec,
    paths: Sequence[tuple[int, np.ndarray, np.ndarray]],
    joint_paths: Sequence[np.ndarray],
    target: TeachTarget,
    stop: threading.Event,
    *,
    dt: float,
    settle_s: float = 0.3,
    timeout_s: float = 10.0,
) -> list[TaughtDemo]:
    """Play each joint path (sampled at `dt`, the simulator's period) as demonstration
    `label`; `paths` (label, t, x) are the Cartesian paths they came from. Returns the
    demonstrations completed (all of them unless `stop` is set)."""
    link = _Link(bus, spec, target, timeout_s)
    kinematics = Kinematics(spec)
    v_max = np.array([j.velocity for j in spec.joints])
    state, q = link.next_state()
    taught = []
    for (label, t, x), Q in zip(paths, joint_paths, strict=True):
        if stop.is_set():
            break
        # To the first posture, then hold there for a moment.
        approach = move_to(q, Q[0], dt, v_max)
        for q_next in [*approach[1:], *[Q[0]] * int(round(settle_s / dt))]:
            if stop.is_set():
                return taught
            link.answer(state, deadbeat(q, q_next, dt, v_max))
            state, q = link.next_state()
        link.mark(state, label, "start")
        start = state.header.stamp_ns
        player = PathPlayer(t, Q, dt, v_max)
        errors = []
        while True:
            now = (state.header.stamp_ns - start) / 1e9
            reference = np.array([np.interp(now, t, column) for column in x.T])
            errors.append(float(np.linalg.norm(kinematics.fk(q) - reference)))
            if now >= player.duration - 1e-9:
                break
            if stop.is_set():  # no end marker: extraction leaves this one out
                return taught
            link.answer(state, player.command(now, q))
            state, q = link.next_state()
        link.mark(state, label, "end")
        taught.append(TaughtDemo(label, start, state.header.stamp_ns, len(errors), max(errors)))
        log.info(
            "demonstration %s: %d samples, largest distance from the path %.2f mm",
            label,
            len(errors),
            1000 * max(errors),
        )
    # Back to rest, as a teacher would leave the arm: the learned motion starts from home.
    for q_next in move_to(q, np.asarray(spec.home, dtype=float), dt, v_max)[1:]:
        if stop.is_set():
            break
        link.answer(state, deadbeat(q, q_next, dt, v_max))
        state, q = link.next_state()
    link.answer(state, np.zeros(spec.dof))  # hold; the simulator holds after its timeout
    return taught
