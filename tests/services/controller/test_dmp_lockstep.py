"""`attractor controller --policy dmp`: the DMP baseline driving the real controller process
against the real PyBullet simulator in lock-step over real Zenoh, on the iCub's ping-pong
task; and its start-up checks."""

from __future__ import annotations

import numpy as np
import pytest

from shared.bench.arms import ArmTask
from shared.ds import Demonstration
from shared.ds.dmp import fit_dmp
from tests.services.controller.startup import assert_start_up_error
from tests.support.controller_stack import ControllerStack, position

REACH_ERROR = 0.005  # m


@pytest.fixture(scope="module")
def icub_dmp(tmp_path_factory):
    task = ArmTask.of("icub")
    demos = [Demonstration(t=d.t, x=task.frame.to_local(d.x)) for d in task.world_demos]
    dmp = fit_dmp(demos, demo=0)
    path = tmp_path_factory.mktemp("dmp") / "icub_dmp.json"
    dmp.save(path)
    return task, dmp, path


@pytest.fixture(scope="module")
def dmp_stack(tmp_path_factory, icub_dmp):
    task, dmp, path = icub_dmp
    with ControllerStack("icub", tmp_path_factory.mktemp("dmp-lockstep")) as stack:
        stack.start_hub()
        stack.start_simulator("--lockstep")
        stack.displace_to(task.q_goal)
        stack.goal_offset = task.frame.to_world(dmp.goal_) - task.target
        stack.set_target(task.target)
        stack.start_controller("--policy", "dmp", "--model-file", str(path), "--lockstep")
        yield stack, task, dmp


def test_the_dmp_reproduces_its_demonstration_through_the_real_loop(dmp_stack) -> None:
    stack, task, dmp = dmp_stack
    reach = stack.reach(task.paths[0][0])
    assert reach.error < REACH_ERROR, f"final error {reach.error:.4f} m"
    assert reach.status.model == "icub_dmp.json"
    demo = task.world_demos[0].x
    gap = np.linalg.norm(reach.path[:, None] - demo[None], axis=2).min(axis=1)
    assert gap.max() < 0.02, f"the DMP strays {gap.max():.4f} m from its demonstration"
    # Time-indexed: it takes about the demonstration's duration, not less.
    assert reach.time_to(0.01) > 0.6 * dmp.tau_


def test_the_dmp_follows_a_target_jump_mid_motion(dmp_stack) -> None:
    stack, task, _ = dmp_stack
    q0 = task.paths[1][0]
    first = task.target
    try:
        new = first + np.array([0.0, 0.03, 0.02])
        jumped = stack.jump_target_halfway(q0, task.kinematics.fk(q0), new)
        status = stack.wait_status(lambda s: s.state == "converged", jumped)
        assert np.linalg.norm(position(stack.trace.poses[-1]) - stack.goal) < REACH_ERROR
        assert status.distance_to_target < REACH_ERROR
    finally:
        stack.set_target(first)


def test_bad_dmp_start_up_input_exits_2_with_one_line(arm_models) -> None:
    _, _, learned = arm_models["icub"]  # a learned stable DS, not a DMP
    cases = {
        "--policy dmp reads a DMP file: give --model-file DMP.json": ["--model", "ball@prod"],
        "not an Attractor DMP file (format 'attractor.stable-ds')": [
            "--model-file",
            str(learned),
        ],
    }
    for expected, args in cases.items():
        assert_start_up_error(["--robot", "icub", "--policy", "dmp", *args], expected)
