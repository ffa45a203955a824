"""Regression: a recorded lock-step run, replayed into a controller's inputs only (joint
state, target, model), gives the recorded commands within 1e-9.

The log and the model are in tests/data/; `python -m tests.services.controller.make_log` regenerates
them when the controller's output changes on purpose.
"""

from __future__ import annotations

import argparse

import numpy as np

from services.controller.main import add_arguments, build
from shared.bus.mcap_log import read_log
from shared.bus.messages import JointState, JointVelocityCommand, TargetPose
from shared.control.inputs import LatestInputs
from tests.services.controller.make_log import LOG, MODEL, controller_flags


def _controller():
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    slots, _sources, policies, _settings = build(parser.parse_args(controller_flags(MODEL)))
    (slot,) = slots
    slot.controller.set_policy(policies[0])
    return slot.controller


def test_replayed_inputs_give_the_recorded_commands():
    messages, report = read_log(LOG)
    assert not report.damaged and report.undecodable == 0
    controller = _controller()
    inputs = LatestInputs(controller.spec.joint_names)
    recorded: dict[int, list[JointVelocityCommand]] = {}
    for m in messages:
        if isinstance(m.message, JointVelocityCommand):
            recorded.setdefault(m.message.state_stamp_ns, []).append(m.message)
    replayed: dict[int, list[np.ndarray]] = {}
    for m in messages:  # in log-time order, as the controller received them
        if isinstance(m.message, TargetPose):
            inputs.set_target(m.message)
        elif isinstance(m.message, JointState):
            inputs.set_state(m.message, 0.0)
            out = controller.step(inputs.observation(None))
            if out.answer:
                replayed.setdefault(out.state_stamp_ns, []).append(out.velocities)
    assert recorded.keys() == replayed.keys()
    moving = 0
    for stamp, commands in recorded.items():
        assert len(commands) == len(replayed[stamp]), stamp
        for command, velocities in zip(commands, replayed[stamp], strict=True):
            np.testing.assert_allclose(velocities, command.velocities, rtol=0, atol=1e-9)
            moving += bool(np.any(np.abs(velocities) > 1e-3))
    assert len(recorded) >= 50 and moving >= 40  # a real motion, not a robot at rest
