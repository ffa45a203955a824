"""Joint velocity commands: validation, and the command in force with its timeout.

A command must name exactly the robot's controlled joints (any order; it is reordered to
the catalogue's) with finite values. A rejected command replaces the one in force by
"hold" (zero velocity): a controller that starts sending garbage must not leave the
robot running on its last good command. A command older than the timeout (100 ms) also
holds the robot.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from shared.bus.messages import JointVelocityCommand

COMMAND_TIMEOUT_NS = 100_000_000


class CommandRejectedError(ValueError):
    """A command that cannot be applied; the message says why, in one line."""


def command_velocities(joint_names: Sequence[str], command: JointVelocityCommand) -> np.ndarray:
    """The command's velocities in `joint_names` order, or `CommandRejectedError`."""
    if len(command.names) != len(joint_names):
        raise CommandRejectedError(
            f"{len(command.names)} joints named, the robot has {len(joint_names)}"
        )
    position = {name: k for k, name in enumerate(command.names)}
    unknown = [n for n in command.names if n not in joint_names]
    if unknown or len(position) != len(command.names):
        raise CommandRejectedError(
            f"joint names {command.names} are not the robot's {list(joint_names)}"
        )
    bad = [
        n for n, v in zip(command.names, command.velocities, strict=True) if not math.isfinite(v)
    ]
    if bad:
        raise CommandRejectedError(f"non-finite velocity for {', '.join(bad)}")
    return np.array([command.velocities[position[n]] for n in joint_names], dtype=float)


@dataclass
class CommandSlot:
    """The command in force for one robot, in the clock of the timing mode (ns)."""

    dof: int
    timeout_ns: int = COMMAND_TIMEOUT_NS
    accepted: int = 0
    rejected: int = 0
    _velocities: np.ndarray | None = field(default=None, repr=False)
    _issued_ns: int = 0

    def accept(self, velocities: np.ndarray, issued_ns: int) -> None:
        self._velocities = velocities
        self._issued_ns = issued_ns
        self.accepted += 1

    def reject(self) -> None:
        self._velocities = None
        self.rejected += 1

    def velocities(self, now_ns: int) -> np.ndarray:
        """What to apply now: the command in force, or zeros (hold) if none or too old."""
        if self._velocities is None or now_ns - self._issued_ns > self.timeout_ns:
            return np.zeros(self.dof)
        return self._velocities

    def holding(self, now_ns: int) -> bool:
        return self._velocities is None or now_ns - self._issued_ns > self.timeout_ns
