"""The control loop's logic (Table V) with its safety rules, free of any bus.

Controller(spec, options) maps (joint state, target pose, model) to joint velocities and a
mode; step_batch runs several robots at once; DSPolicy prepares a learned model for it, DMPPolicy
a DMP (the baseline, time-indexed).
"""

from shared.control.controller import (
    Controller,
    ControllerOptions,
    ControlOutput,
    Mode,
    Observation,
    step_batch,
)
from shared.control.dmp_policy import DMPPolicy
from shared.control.frame import InvalidPoseError, TargetFrame
from shared.control.policy import DSPolicy, OutsidePolicy, UnsuitableModelError, limit_speed
from shared.control.timing import Deadlines, TickRecorder

__all__ = [
    "ControlOutput",
    "Controller",
    "ControllerOptions",
    "DMPPolicy",
    "DSPolicy",
    "Deadlines",
    "InvalidPoseError",
    "Mode",
    "Observation",
    "OutsidePolicy",
    "TargetFrame",
    "TickRecorder",
    "UnsuitableModelError",
    "limit_speed",
    "step_batch",
]
