"""Perturbations: a push (a force on a link for a while) or a joint displacement.

A push is applied at every physics step until its duration has passed (PyBullet clears
external forces after each step); a displacement moves the named controlled joints at
once, keeping their velocities.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from shared.bus.messages import Perturbation
from shared.sim.robot import SimRobot


class PerturbationRejectedError(ValueError):
    """A perturbation naming an unknown link or joint, or with a non-finite value."""


@dataclass
class Push:
    link: int
    force: tuple[float, float, float]
    until_step: int  # applied at physics steps < until_step


def resolve(
    robot: SimRobot, message: Perturbation, step: int, physics_hz: int
) -> Push | dict[int, float]:
    """The push to schedule, or the displacement (controlled joint index -> offset)."""
    if message.kind == "push":
        if message.link not in robot.link_names:
            raise PerturbationRejectedError(
                f"no link {message.link!r}; links: {', '.join(robot.link_names)}"
            )
        force = (message.force.x, message.force.y, message.force.z)
        if not all(math.isfinite(f) for f in force) or not math.isfinite(message.duration_s):
            raise PerturbationRejectedError("non-finite force or duration")
        steps = max(1, round(message.duration_s * physics_hz))
        return Push(robot.link_index(message.link), force, step + steps)
    names = robot.spec.joint_names
    unknown = [n for n in message.joint_names if n not in names]
    if unknown:
        raise PerturbationRejectedError(
            f"no controlled joint {', '.join(unknown)}; joints: {', '.join(names)}"
        )
    if not all(math.isfinite(o) for o in message.joint_offsets):
        raise PerturbationRejectedError("non-finite joint offset")
    return {
        names.index(n): o for n, o in zip(message.joint_names, message.joint_offsets, strict=True)
    }
