"""When the arm stops getting closer: the progress watchdog, re-posturing, and why not.

A Cartesian flow read out through local inverse kinematics can stall away from its goal
where the arm cannot follow it: a joint at its limit with the flow asking for more (the
KATANA folded back on its own lift joints, its pan joint at -173 deg with the goal the
other way round), a hand pressed to the floor, a goal beyond the arm's reach. The
watchdog sees it as a hand that has neither moved nor come closer for a while; the controller
then brings the arm back toward its home posture in joint space, once per motion, and lets
the flow drive again from there; stuck a second time, or short of a goal beyond the arm's
reach, it holds and says why (`unreachable`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from shared.robots.ik import JointLimits, scale_to_limits, solve_position
from shared.robots.kinematics import Kinematics

REPOSTURE_GAIN = 1.5  # 1/s toward home, before the joint velocity limits
HOME_REACHED = 0.05  # rad: re-posturing ends when every joint is this close to home
JUMP = 0.01  # m: farther than this beyond the best, the motion starts anew
SMOOTHING = 0.25  # per tick: the hand's position is low-passed before "moved" is judged
REACH_TOLERANCE = 0.005  # m: the goal counts as within the arm's reach this close


@dataclass
class Progress:
    """The hand's progress in the current motion: the best distance to the goal, where
    the hand was when it last moved, and how many driving ticks ago.

    `stuck_ticks` driving ticks in which the hand neither moved `stuck_progress` m nor got
    that much closer (or half the distance, whichever is less, so that the slow last
    millimetres count) is a stall. Moving counts: a learned flow need not approach the
    goal monotonically (the KATANA lifts the brick first), and a slowed arm lifts slowly.
    Whether the hand moved is judged on its low-passed position: an arm chattering at a
    singularity (the KATANA stretched toward a goal beyond reach flips its elbow by 2 mm
    from tick to tick) is not making progress.
    """

    stuck_ticks: int
    stuck_progress: float
    best: float = np.inf
    anchor: np.ndarray | None = None
    smoothed: np.ndarray | None = None
    ticks: int = 0

    def reset(self) -> None:
        self.best, self.anchor, self.smoothed, self.ticks = np.inf, None, None, 0

    def stalled(self, distance: float, x: np.ndarray) -> bool:
        """Count one driving tick with the hand at x, `distance` from the goal; whether
        the motion has stalled. A jump away from the best (a push, a target that moved)
        starts the count again."""
        if self.smoothed is None:
            self.smoothed = x.copy()
        else:
            self.smoothed += SMOOTHING * (x - self.smoothed)
        moved = self.anchor is None or np.linalg.norm(self.smoothed - self.anchor) > (
            self.stuck_progress
        )
        closer = distance < self.best - min(self.stuck_progress, 0.5 * self.best)
        if moved or closer or distance > self.best + JUMP:
            jumped = distance > self.best + JUMP
            self.best = distance if jumped else min(self.best, distance)
            self.anchor, self.ticks = self.smoothed.copy(), 0
            return False
        self.ticks += 1
        return self.ticks >= self.stuck_ticks


def reposture_velocity(q: np.ndarray, home: np.ndarray, limits: JointLimits) -> np.ndarray:
    """Joint velocities straight toward home, scaled as a whole to the velocity limits."""
    return scale_to_limits(REPOSTURE_GAIN * (home - q), limits.velocity)


def at_home(q: np.ndarray, home: np.ndarray) -> bool:
    return bool(np.abs(home - q).max() <= HOME_REACHED)


def reach_gap(kinematics: Kinematics, q: np.ndarray, goal_world: np.ndarray) -> float:
    """How far (m) the hand stays from goal_world (world frame) at best: position IK
    within the joint limits, tried from posture q and from home (0 within tolerance)."""
    closest = min(
        solve_position(kinematics, goal_world, start).error
        for start in (q, np.asarray(kinematics.spec.home, dtype=float))
    )
    return closest if closest > REACH_TOLERANCE else 0.0


def why_stalled(q: np.ndarray, names: tuple[str, ...], limits: JointLimits, margin: float) -> str:
    """Why an arm that can reach the goal stalls at posture q, in one phrase: the joints
    that sit at a limit, or else contact or a singularity."""
    at_lower = q <= limits.lower + margin + 0.01
    at_upper = q >= limits.upper - margin - 0.01
    blocked = [
        f"{n} at its {'lower' if lo else 'upper'} limit"
        for n, lo, hi in zip(names, at_lower, at_upper, strict=True)
        if lo or hi
    ]
    if blocked:
        return "the flow asks for motion past a joint limit (" + ", ".join(blocked) + ")"
    return "the arm does not follow the flow here (blocked by contact, or a singularity)"
