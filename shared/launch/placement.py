"""Putting the arm at a start before the controller takes over (a joint displacement).

After teaching, the arm rests at the goal; the demo moves it to a start like the
demonstrations' so that the learned motion has a way to go.
"""

from __future__ import annotations

import threading
import time

import numpy as np

from shared.bus.messages import Perturbation
from shared.bus.session import Bus
from shared.control.conversions import joint_positions
from shared.robots import Kinematics, get_robot
from shared.robots.reach import joint_path


class PlacementError(RuntimeError):
    """No joint state to start from, or nobody listening for the displacement."""


def place_arm(
    bus: Bus, robot: str, path: np.ndarray, stop: threading.Event, timeout_s: float = 10.0
) -> np.ndarray:
    """Displace the simulated arm's joints to the start of `path` (n, 3), world frame, in
    the posture teaching gave it there (the IK of the whole path from home, as `attractor
    teach` solves it); returns the joint posture sent."""
    spec = get_robot(robot)
    names = spec.joint_names
    state = bus.latest(bus.keys.joint_state(robot))
    publisher = bus.publisher(bus.keys.perturbation(robot))
    deadline = time.monotonic() + timeout_s
    q_now = None
    while q_now is None or not publisher.matching:
        message = state.take()
        if message is not None:
            q_now, _why = joint_positions(message, names)
        if time.monotonic() > deadline or stop.is_set():
            raise PlacementError(
                f"no joint state of {robot}, or no simulator, within {timeout_s} s"
            )
        time.sleep(0.05)
    q_start = joint_path(Kinematics(spec), np.asarray(path, dtype=float))[0]
    publisher.put(
        Perturbation(
            header=publisher.header(),
            kind="displace",
            joint_names=list(names),
            joint_offsets=(q_start - q_now).tolist(),
        )
    )
    return q_start
