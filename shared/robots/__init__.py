"""Robots: the catalogue (URDF, controlled joints, limits, home posture) and kinematics.

No PyBullet and no Zenoh here: the controller imports this in its own process.
"""

from shared.robots.catalogue import JointSpec, RobotSpec, UnknownRobotError, get_robot, robot_names
from shared.robots.ik import IKOptions, JointLimits, ik_step, ik_step_batch, solve_position
from shared.robots.kinematics import Kinematics

__all__ = [
    "IKOptions",
    "JointLimits",
    "ik_step",
    "ik_step_batch",
    "solve_position",
    "JointSpec",
    "Kinematics",
    "RobotSpec",
    "UnknownRobotError",
    "get_robot",
    "robot_names",
]
