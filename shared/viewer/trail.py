"""The end effector's trail: positions of the last few seconds, oldest first."""

from __future__ import annotations

from collections import deque

import numpy as np


class Trail:
    """Keeps (time, position) samples no older than `window_s` behind the newest one.

    `min_step` drops samples closer than that to the last kept one (m), so an arm at rest
    does not fill the buffer with one point.
    """

    def __init__(self, window_s: float = 5.0, min_step: float = 1e-3) -> None:
        if window_s <= 0:
            raise ValueError("window_s must be positive")
        self.window_s = window_s
        self.min_step = min_step
        self._samples: deque[tuple[float, np.ndarray]] = deque()

    def add(self, t: float, position) -> None:
        p = np.asarray(position, dtype=float)
        if self._samples and t < self._samples[-1][0]:
            self._samples.clear()  # time went backwards: a replay restarted
        if not self._samples or np.linalg.norm(p - self._samples[-1][1]) >= self.min_step:
            self._samples.append((t, p))
        else:
            self._samples[-1] = (t, self._samples[-1][1])  # still here: keep it fresh
        while self._samples and self._samples[0][0] < t - self.window_s:
            self._samples.popleft()

    def points(self) -> np.ndarray:
        """(n, 3) positions, oldest first."""
        if not self._samples:
            return np.zeros((0, 3))
        return np.array([p for _, p in self._samples])

    def __len__(self) -> int:
        return len(self._samples)
