"""A commander for the simulator tests: answers every joint state with a command."""

from __future__ import annotations

import time
from collections.abc import Callable

from shared.bus.messages import JointState, JointVelocityCommand
from shared.bus.session import Bus

# state -> velocities (or None: send nothing), or raw bytes to publish as they are
Policy = Callable[[JointState], list[float] | bytes | None]


class Commander:
    def __init__(self, bus: Bus, robot: str) -> None:
        self.robot = robot
        self.inbox = bus.inbox(bus.keys.joint_state(robot))
        self.publisher = bus.publisher(bus.keys.command(robot))
        self.raw = bus.raw_publisher(bus.keys.command(robot))
        self.states: list[JointState] = []  # each stamp once, in order

    def next_state(self, timeout_s: float = 10.0) -> JointState | None:
        """The next state with a stamp not seen before (lock-step re-sends a waiting tick)."""
        deadline = time.monotonic() + timeout_s
        while (left := deadline - time.monotonic()) > 0:
            state = self.inbox.get(timeout=left)
            if state is None:
                return None
            if not self.states or state.header.stamp_ns > self.states[-1].header.stamp_ns:
                self.states.append(state)
                return state
        return None

    def skip_queued(self) -> None:
        """Forget the states received so far but not read (after a pause, say)."""
        while self.inbox.qsize():
            self.next_state(timeout_s=0.1)

    def answer(self, state: JointState, velocities: list[float] | bytes) -> None:
        if isinstance(velocities, bytes):
            self.raw.put_raw(velocities)
            return
        self.publisher.put(
            JointVelocityCommand(
                header=self.publisher.header(),
                names=state.names,
                velocities=velocities,
                state_stamp_ns=state.header.stamp_ns,
            )
        )

    def run(self, policy: Policy, ticks: int) -> list[JointState]:
        """Answer `ticks` new states with `policy`; returns them."""
        seen = []
        for _ in range(ticks):
            state = self.next_state()
            assert state is not None, f"no state from the simulator for {self.robot}"
            seen.append(state)
            answer = policy(state)
            if answer is not None:
                self.answer(state, answer)
        return seen


def nan_command(state: JointState) -> bytes:
    """A command carrying a literal NaN (valid JSON5, accepted by the parser)."""
    values = ", ".join(["NaN"] + ["0.0"] * (len(state.names) - 1))
    names = ", ".join(f'"{n}"' for n in state.names)
    return (
        f'{{"header": {{"stamp_ns": 1}}, "names": [{names}], "velocities": [{values}], '
        f'"state_stamp_ns": {state.header.stamp_ns}}}'
    ).encode()
