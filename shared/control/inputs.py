"""One robot's latest joint state and target pose, written as messages arrive.

The bus delivers on its own threads; each write replaces one tuple (atomic in Python), so
the loop reads a consistent snapshot without a lock. A message that cannot be read is
kept too, as the reason it cannot: the loop then holds the robot and reports why.
"""

from __future__ import annotations

import itertools

import numpy as np

from shared.bus.messages import JointState, TargetPose
from shared.control.controller import Observation
from shared.control.conversions import joint_positions, target_frame
from shared.control.frame import TargetFrame


class LatestInputs:
    def __init__(self, joint_names: tuple[str, ...]) -> None:
        self.joint_names = joint_names
        # (positions, stamp, error, received at, received at wall ns); (frame, stamp, error)
        self._state: tuple[np.ndarray | None, int, str, float | None, int] = (
            None,
            0,
            "",
            None,
            0,
        )
        self._target: tuple[TargetFrame | None, int, str] = (None, 0, "")
        self._arrivals = itertools.count(1)
        self.arrivals = 0

    def set_state(self, state: JointState, received_s: float, received_ns: int = 0) -> None:
        """`received_s` monotonic (for the state's age); `received_ns` wall clock, the
        stamps' clock (for the command's per-hop latency)."""
        q, why = joint_positions(state, self.joint_names)
        self._state = (q, state.header.stamp_ns, why, received_s, received_ns)
        self.arrivals = next(self._arrivals)

    def set_state_error(self, why: str, received_s: float) -> None:
        self._state = (None, self._state[1], f"unreadable message ({why})", received_s, 0)
        self.arrivals = next(self._arrivals)

    def set_target(self, pose: TargetPose) -> None:
        frame, why = target_frame(pose)
        self._target = (frame, pose.header.stamp_ns, why)
        self.arrivals = next(self._arrivals)

    def set_target_error(self, why: str) -> None:
        self._target = (None, self._target[1], f"unreadable message ({why})")
        self.arrivals = next(self._arrivals)

    @property
    def state_received_s(self) -> float | None:
        return self._state[3]

    def observation(self, now_s: float | None) -> Observation:
        """The inputs as of now; `now_s` None: no staleness (lock-step answers at once)."""
        q, stamp, state_error, received, received_ns = self._state
        frame, target_stamp, target_error = self._target
        age = None if now_s is None or received is None else now_s - received
        return Observation(
            q=q,
            state_stamp_ns=stamp,
            state_received_ns=received_ns,
            state_age_s=age,
            target=frame,
            state_error=state_error,
            target_error=target_error,
            target_stamp_ns=target_stamp,
            arrivals=self.arrivals,
        )
