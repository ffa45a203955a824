"""Joint velocity commands that play a joint path on a velocity-controlled arm, and a move
to the path's first posture.

The path is a function of time, read at each state's own stamp: the command is the
path's velocity there plus the measured error closed in one nominal period,
q_dot = Q'(t) + (Q(t) - q) / dt. The feed-forward term makes the result independent of
how long the coming tick really is (the simulator's ticks are 4 or 5 physics steps,
16.7 or 20.8 ms, for a 20 ms period); the feedback keeps errors from accumulating.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shared.motion.profiles import min_jerk

MOVE_SPEED_FRACTION = 0.5  # of each joint's velocity limit, at the move's peak
MIN_MOVE_S = 0.5


def deadbeat(q: np.ndarray, q_next: np.ndarray, dt: float, v_max: np.ndarray) -> np.ndarray:
    """The velocity that reaches `q_next` in `dt`, scaled (direction kept) to the limits."""
    v = (np.asarray(q_next) - np.asarray(q)) / dt
    ratio = np.max(np.abs(v) / v_max)
    return v / ratio if ratio > 1.0 else v


def move_to(q0: np.ndarray, q1: np.ndarray, dt: float, v_max: np.ndarray) -> np.ndarray:
    """A minimum-jerk joint path from q0 to q1 (samples at dt, both ends included) whose
    peak speed (1.875 |dq| / T) stays at MOVE_SPEED_FRACTION of every limit."""
    duration = max(
        MIN_MOVE_S, float(np.max(1.875 * np.abs(q1 - q0) / (MOVE_SPEED_FRACTION * v_max)))
    )
    n = int(np.ceil(duration / dt)) + 1
    s = min_jerk(np.linspace(0.0, 1.0, n))
    return q0 + s[:, None] * (q1 - q0)


@dataclass
class PathPlayer:
    """Plays the joint path `Q` (n, dof) at times `t` (n,): `command(time, q)`."""

    t: np.ndarray
    Q: np.ndarray
    dt: float  # the nominal control period
    v_max: np.ndarray
    integral_gain: float = 0.3  # per tick: the share of the summed error added back

    def __post_init__(self) -> None:
        self._summed = np.zeros(self.Q.shape[1])

    @property
    def duration(self) -> float:
        return float(self.t[-1])

    def reference(self, time: float) -> np.ndarray:
        return np.array([np.interp(time, self.t, column) for column in self.Q.T])

    def feedforward(self, time: float) -> np.ndarray:
        """The path's velocity at `time` (its segment's slope; zero past the end)."""
        if time >= self.t[-1]:
            return np.zeros(self.Q.shape[1])
        i = int(np.clip(np.searchsorted(self.t, time, side="right") - 1, 0, len(self.t) - 2))
        return (self.Q[i + 1] - self.Q[i]) / (self.t[i + 1] - self.t[i])

    def command(self, time: float, q: np.ndarray) -> np.ndarray:
        error = self.reference(time) - np.asarray(q)
        self._summed += error
        v = self.feedforward(time) + (error + self.integral_gain * self._summed) / self.dt
        ratio = np.max(np.abs(v) / self.v_max)
        return v / ratio if ratio > 1.0 else v
