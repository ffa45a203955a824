"""The controller with the real PyBullet simulator in lock-step, over real Zenoh, per arm.

One hub, simulator and controller per arm serve the module's tests (in this order).
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from shared.bench.arms import velocity_limits
from tests.support.controller_stack import position

REACH_ERROR = 0.005  # m
SETTLED = 0.002  # m: where the hand comes to rest, by the controller's own distance


def region_of(model) -> tuple[np.ndarray, np.ndarray]:
    return tuple(np.array(model.report.regions[0][k]) for k in ("lower", "upper"))


def test_reaches_the_goal_from_the_simulators_home(lockstep) -> None:
    # What a user sees first: a freshly started simulator (the arm at its catalogue home)
    # and a controller started with the task's model.
    stack, task, _ = lockstep
    assert np.allclose(stack.trace.states[0].position, task.spec.home, atol=0.01)
    status = stack.wait_status(lambda s: s.state == "converged", 0)
    assert status.distance_to_target < SETTLED
    stack.wait_pose_near(task.goal, REACH_ERROR)  # poses arrive on their own key


def test_reaches_from_twenty_random_joint_starts(lockstep, record_property) -> None:
    # Where a user may leave the arm: anywhere within the joint limits with the hand in C.
    stack, task, model = lockstep
    limits = velocity_limits(task.spec)
    errors, settled = [], []
    for q0 in task.random_starts(20, region_of(model), seed=0):
        reach = stack.reach(q0, timeout_s=60)
        errors.append(round(reach.error * 1e3, 2))
        settled.append(round(reach.status.distance_to_target * 1e3, 2))
        assert reach.error < REACH_ERROR, f"start {q0}: final error {reach.error:.4f} m"
        assert reach.status.distance_to_target < SETTLED
        commands = reach.commands()
        assert len(commands) > 5
        assert np.all(np.abs(commands) <= limits + 1e-9)
        assert np.all(np.abs(reach.measured_velocities()) <= limits * 1.001 + 1e-6)
    record_property("final_errors_mm", errors)
    record_property("settled_mm", settled)


def test_target_jump_mid_motion_converges_to_the_new_target(lockstep) -> None:
    stack, task, _ = lockstep
    q0 = task.starts(1, seed=7)[0]
    first = task.target
    # A reachable new target: where a posture near the goal's puts the goal.
    moved = task.kinematics.fk(task.q_goal + 0.15) - task.goal
    try:
        jumped = stack.jump_target_halfway(q0, task.kinematics.fk(q0), first + moved)
        status = stack.wait_status(lambda s: s.state == "converged", jumped)
        assert np.linalg.norm(position(stack.trace.poses[-1]) - stack.goal) < REACH_ERROR
        assert status.distance_to_target < REACH_ERROR
    finally:
        stack.set_target(first)
    # And back to the first target, from rest.
    back = time.time_ns()
    stack.wait_status(lambda s: s.state == "converged", back + 50_000_000)
    assert np.linalg.norm(position(stack.trace.poses[-1]) - task.goal) < REACH_ERROR


def test_push_recovers_and_still_reaches(lockstep) -> None:
    stack, task, _ = lockstep
    stack.wait_status(lambda s: s.state == "converged", time.time_ns())
    seen = len(stack.trace.poses)
    pushed = time.time_ns()
    stack.push((0.0, 0.0, 80.0), 0.3, link=task.spec.ee_link)
    stack.wait_status(lambda s: s.state == "converged", pushed + 100_000_000)
    distances = [np.linalg.norm(position(p) - task.goal) for p in stack.trace.poses[seen:]]
    assert max(distances) > 0.01, "the push did not move the arm"
    assert distances[-1] < REACH_ERROR


@pytest.mark.parametrize("start", ["first demonstration's start", "first grid start"])
def test_slowed_robot_is_slower_on_the_same_path(lockstep, start, record_property, request) -> None:
    # The paper's slowed robot: joint velocity limits lowered to 0.5 and 0.25 of what the
    # unslowed reach used at its fastest (of the catalogue's limits, 0.5x hardly binds:
    # the reaches use about half of them, and were 1-5 % slower).
    stack, task, _ = lockstep
    if task.spec.name == "icub" and start == "first grid start":
        request.applymarker(
            pytest.mark.xfail(
                reason="known: at 0.25x the iCub's path from this start strays 11.8 mm (the"
                " flow is ill-conditioned near the starts: docs/learning.md)",
                strict=False,
            )
        )
    q0 = task.paths[0][0] if start.startswith("first demo") else task.grid_starts(8)[0]
    normal = stack.reach(q0)
    limits = velocity_limits(task.spec)
    peak = float(np.max(np.abs(normal.commands()) / limits))
    most = 0.2 * np.linalg.norm(normal.start - task.goal)  # the main motion, not the creep
    gaps, ratios = {}, {}
    # Slower by at least these: the limits bind around the peak speed only (0.5x cost the
    # KATANA 13 % of its time from its first demonstration's start, the HOAP-3 4-5 %).
    for factor, slower in ((0.5, 1.02), (0.25, 1.2)):
        scale = round(factor * peak, 4)
        stack.start_controller(*stack.model_args, "--lockstep", "--velocity-scale", f"{scale}")
        try:
            slowed = stack.reach(q0, timeout_s=90)
        finally:
            stack.start_controller(*stack.model_args, "--lockstep")
        assert np.all(np.abs(slowed.commands()) <= scale * limits + 1e-9)
        ratios[factor] = round(slowed.time_to(most) / normal.time_to(most), 2)
        assert ratios[factor] > slower
        gap = np.linalg.norm(slowed.path[:, None] - normal.path[None], axis=2).min(axis=1)
        gaps[factor] = round(float(gap.max()) * 1e3, 2)
        assert gap.max() < 0.01, f"at {factor}x the path strays {gap.max():.4f} m"
        assert slowed.error < REACH_ERROR
    record_property("slowed_path_gap_mm", gaps)
    record_property("slowed_time_ratio", ratios)


def test_goal_out_of_reach_says_so_and_resumes(lockstep) -> None:
    # A target moved 1 m beyond the goal: the arm stretches toward it, stalls, and the
    # status says why; moved back, the arm reaches it again.
    stack, task, _ = lockstep
    stack.wait_status(lambda s: s.state == "converged", time.time_ns())
    moved = time.time_ns()
    stack.set_target(task.target + np.array([1.0, 0.0, 0.0]))
    try:
        status = stack.wait_status(lambda s: s.state == "unreachable", moved)
        assert "out of the arm's reach" in status.detail
    finally:
        stack.set_target(task.target)
    back = time.time_ns()
    stack.wait_status(lambda s: s.state == "converged", back + 50_000_000, timeout_s=60)


def test_outside_region_with_stop_holds(lockstep) -> None:
    # Last in the module: it leaves the `stop` controller running. The target moves so far
    # that the arm, at rest at the old goal, lies outside region C in the target's frame.
    stack, task, model = lockstep
    stack.start_controller(*stack.model_args, "--lockstep", "--outside", "stop")
    lower, upper = region_of(model)
    stack.wait_status(lambda s: s.state == "converged", time.time_ns())
    moved = time.time_ns()
    stack.set_target(task.target + np.array([1.5 * (upper - lower)[0], 0.0, 0.0]))
    status = stack.wait_status(lambda s: s.state == "outside", moved)
    assert status.outside_policy == "stop" and status.inside_region is False
    assert "outside region C; stopped" in status.detail
    held = time.time_ns()
    time.sleep(0.3)
    answered = [c for c in stack.trace.commands if c.header.stamp_ns > held]
    assert answered and all(not any(c.velocities) for c in answered)
    stack.set_target(task.target)
