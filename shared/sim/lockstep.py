"""Who the simulator waits for in lock-step, and when it stops waiting.

The protocol (docs/notes/sim.md):
- at tick k the simulator publishes `sim/clock`, then every robot's `joint_state` and
  `ee_pose` (and the objects' poses), all stamped `stamp_ns = t_k`, the simulation time
  (ns from the start, exact integers);
- a commander answers a state with a `JointVelocityCommand` whose `state_stamp_ns` is
  that state's `header.stamp_ns`;
- a robot becomes a commander with its first command (valid or not) and stays one while
  it answers; tick k waits until every commander has answered t_k, then applies the
  commands and steps the physics to t_{k+1};
- a commander that has not answered within the timeout (wall clock) is dropped: its
  robot holds (its last command expires 100 ms of simulation time after the state it
  answered) and nobody waits for it until it sends a command again;
- with no commander at all the simulation pauses at its current tick and republishes
  that tick's messages (byte for byte) until someone commands.
A command that cannot be parsed at all counts as the answer to the current tick (its
sender is there, its stamp unreadable); it is rejected and its robot holds.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field


@dataclass
class Lockstep:
    robots: Iterable[str]
    commanders: set[str] = field(default_factory=set)
    stamp_ns: int = 0
    _answered: set[str] = field(default_factory=set)

    def __post_init__(self) -> None:
        self.robots = tuple(self.robots)

    def begin(self, stamp_ns: int) -> None:
        """A new tick's state, stamped `stamp_ns`, has been published."""
        self.stamp_ns = stamp_ns
        self._answered = set()

    def on_command(self, robot: str, state_stamp_ns: int | None) -> None:
        """A command for `robot` arrived; None: its stamp could not be read."""
        if robot not in self.robots:
            return
        self.commanders.add(robot)
        if state_stamp_ns is None or state_stamp_ns == self.stamp_ns:
            self._answered.add(robot)

    @property
    def waiting_for(self) -> set[str]:
        return self.commanders - self._answered

    @property
    def paused(self) -> bool:
        """No commander: time stands still until one appears."""
        return not self.commanders

    @property
    def complete(self) -> bool:
        """Every commander has answered this tick (and there is at least one)."""
        return bool(self.commanders) and not self.waiting_for

    def give_up(self) -> set[str]:
        """Drop the commanders that have not answered; returns them."""
        late = self.waiting_for
        self.commanders -= late
        return late


def issued_at(state_stamp_ns: int, now_ns: int) -> int:
    """When a lock-step command counts as issued: the state it answers (deterministic),
    never later than now."""
    return min(state_stamp_ns, now_ns)
