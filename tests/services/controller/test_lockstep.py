"""The controller with the real PyBullet simulator in lock-step, over real Zenoh, per arm.

One hub, simulator and controller per arm serve the module's tests (in this order).
"""

from __future__ import annotations

import time

import numpy as np

from shared.bench.arms import velocity_limits
from tests.support.controller_stack import position

REACH_ERROR = 0.005  # m


def test_reaches_the_goal_from_the_simulators_home(lockstep) -> None:
    # What a user sees first: a freshly started simulator (the arm at its catalogue home)
    # and a controller started with the task's model.
    stack, task, _ = lockstep
    assert np.allclose(stack.trace.states[0].position, task.spec.home, atol=0.01)
    status = stack.wait_status(lambda s: s.state == "converged", 0)
    assert status.distance_to_target < REACH_ERROR
    stack.wait_pose_near(task.goal, REACH_ERROR)  # poses arrive on their own key


def test_reaches_from_ten_starts_within_joint_limits(lockstep, record_property) -> None:
    stack, task, model = lockstep
    limits = velocity_limits(task.spec)
    errors = []
    for q0 in task.starts(10, model=model):
        reach = stack.reach(q0)
        errors.append(round(reach.error * 1e3, 2))
        assert reach.error < REACH_ERROR, f"start {q0}: final error {reach.error:.4f} m"
        commands = reach.commands()
        assert len(commands) > 5
        assert np.all(np.abs(commands) <= limits + 1e-9)
        assert np.all(np.abs(reach.measured_velocities()) <= limits * 1.001 + 1e-6)
    record_property("final_errors_mm", errors)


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
    stack.push((0.0, 0.0, 40.0), 0.3, link=task.spec.ee_link)
    stack.wait_status(lambda s: s.state == "converged", pushed + 100_000_000)
    distances = [np.linalg.norm(position(p) - task.goal) for p in stack.trace.poses[seen:]]
    assert max(distances) > 0.01, "the push did not move the arm"
    assert distances[-1] < REACH_ERROR


def test_slowed_robot_is_slower_on_the_same_path(lockstep, record_property) -> None:
    stack, task, model = lockstep
    # From where the model's own streamline is well conditioned: near the demonstrations'
    # starts a 1 mm difference can become centimetres of path (see well_conditioned_start).
    q0, sensitivity = task.well_conditioned_start(model)
    record_property("streamline_sensitivity_mm", round(sensitivity * 1e3, 2))
    assert sensitivity < 0.005, f"no well-conditioned start: {sensitivity:.4f} m per mm"
    normal = stack.reach(q0)
    limits = velocity_limits(task.spec)
    # Limits at a third of what the unslowed reach needs on a typical driving tick: they
    # bind for most of the way. Held ticks (zero commands) are left out: in one run of
    # five the reach's trace held zeros on more than half its ticks, and the median was 0.
    need = np.max(np.abs(normal.commands()) / limits, axis=1)
    assert (need > 0).sum() > 10, f"the unslowed reach hardly moved: {need}"
    scale = np.median(need[need > 0]) / 3
    stack.start_controller(*stack.model_args, "--lockstep", "--velocity-scale", f"{scale:.4f}")
    try:
        slowed = stack.reach(q0, timeout_s=60)
    finally:
        stack.start_controller(*stack.model_args, "--lockstep")
    assert np.all(np.abs(slowed.commands()) <= round(scale, 4) * limits + 1e-9)
    most = 0.2 * np.linalg.norm(normal.start - task.goal)  # the main motion, not the final creep
    assert slowed.time_to(most) > 1.5 * normal.time_to(most)
    gap = np.linalg.norm(slowed.path[:, None] - normal.path[None], axis=2).min(axis=1)
    record_property("slowed_path_gap_mm", round(float(gap.max()) * 1e3, 2))
    assert gap.max() < 0.01, f"slowed path strays {gap.max():.4f} m from the unslowed one"
    assert slowed.error < REACH_ERROR


def test_outside_region_with_stop_holds(lockstep) -> None:
    # Last in the module: it leaves the `stop` controller running. The target moves so far
    # that the arm, at rest at the old goal, lies outside region C in the target's frame.
    stack, task, model = lockstep
    stack.start_controller(*stack.model_args, "--lockstep", "--outside", "stop")
    lower, upper = (np.array(model.report.regions[0][k]) for k in ("lower", "upper"))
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
