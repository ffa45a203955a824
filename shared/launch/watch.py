"""What the demo watches on the bus: the controller's status and the target's moves."""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field

import numpy as np

from shared.bus.messages import ControllerStatus, TargetPose
from shared.bus.session import Bus

MOVED_M = 1e-4  # a target pose this far from the last one is a shift, not noise


@dataclass
class Seen:
    at: float  # time.monotonic() when received
    status: ControllerStatus


@dataclass
class RunWatch:
    """Collects, on Zenoh's threads, what the demo's summary is made of."""

    robot: str
    target: str
    statuses: list[Seen] = field(default_factory=list)
    target_positions: list[np.ndarray] = field(default_factory=list)
    shift_times: list[float] = field(default_factory=list)
    changed: threading.Condition = field(default_factory=threading.Condition)

    def attach(self, bus: Bus) -> list:
        """Subscribe; keep the returned subscribers for as long as the watch runs."""
        return [
            bus.subscribe(bus.keys.controller_status(self.robot), self._on_status),
            bus.subscribe(bus.keys.target_pose(self.target), self._on_target),
        ]

    def _on_status(self, message: ControllerStatus) -> None:
        with self.changed:
            self.statuses.append(Seen(time.monotonic(), message))
            self.changed.notify_all()

    def _on_target(self, message: TargetPose) -> None:
        p = message.pose.position
        position = np.array([p.x, p.y, p.z])
        with self.changed:
            if not self.target_positions:
                self.target_positions.append(position)
            elif np.linalg.norm(position - self.target_positions[-1]) > MOVED_M:
                self.target_positions.append(position)
                self.shift_times.append(time.monotonic())
            self.changed.notify_all()

    def forget_targets(self) -> None:
        """Count the target's moves from here on (teaching publishes a target of its own)."""
        with self.changed:
            self.target_positions.clear()
            self.shift_times.clear()

    @property
    def target_shifts(self) -> int:
        return len(self.shift_times)

    def first(self, predicate) -> Seen | None:
        return next((s for s in self.statuses if predicate(s.status)), None)

    def wait(self, condition, timeout_s: float, stop: threading.Event) -> bool:
        """Wait until `condition()` (checked under the lock) holds; False on timeout or stop."""
        deadline = time.monotonic() + timeout_s
        with self.changed:
            while not condition():
                remaining = deadline - time.monotonic()
                if remaining <= 0 or stop.is_set():
                    return False
                self.changed.wait(min(remaining, 0.2))
        return True
