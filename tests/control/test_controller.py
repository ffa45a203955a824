"""The control law and its safety rules on the KUKA iiwa's real kinematics."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from shared.control import (
    Controller,
    ControllerOptions,
    DSPolicy,
    Mode,
    Observation,
    TargetFrame,
    step_batch,
)
from shared.robots import Kinematics, get_robot
from tests.support.reaching import DEMO_START, OFFSET_ATTRACTOR, posture_at, run_plant

TARGET = TargetFrame.at(np.array([0.55, 0.1, 0.35]))
# Starts spread around the demonstrated one, in the target's frame.
STARTS = DEMO_START + np.array(
    [[0.0, 0.0, 0.0], [0.05, -0.04, 0.03], [-0.05, 0.03, -0.04], [0.04, 0.05, 0.05]]
)


def controller_for(spec, kinematics, model, **options) -> Controller:
    outside = options.pop("outside", "fallback")
    controller = Controller(spec, ControllerOptions(**options), kinematics)
    controller.set_policy(DSPolicy(model, "reach@1", outside=outside))
    return controller


@pytest.mark.parametrize("start", range(len(STARTS)))
def test_reaches_the_target_within_limits(iiwa, iiwa_kinematics, reach_model, start) -> None:
    controller = controller_for(iiwa, iiwa_kinematics, reach_model)
    q0 = posture_at(iiwa_kinematics, TARGET.to_world(STARTS[start]))
    run = run_plant(controller, q0, TARGET, ticks=1000)
    assert run.outputs[-1].mode == Mode.CONVERGED
    assert np.linalg.norm(run.path[-1] - TARGET.position) < 0.005
    limits = np.array([j.velocity for j in iiwa.joints])
    assert np.all(np.abs(run.velocities) <= limits + 1e-9)
    assert run.outputs[-1].model == "reach@1"


def test_rotated_target_rotates_the_motion(iiwa, iiwa_kinematics, reach_model) -> None:
    turned = TargetFrame.from_pose(
        TARGET.position, Rotation.from_euler("z", 30, degrees=True).as_quat()
    )
    controller = controller_for(iiwa, iiwa_kinematics, reach_model)
    q0 = posture_at(iiwa_kinematics, turned.to_world(DEMO_START))
    run = run_plant(controller, q0, turned, ticks=1000)
    assert np.linalg.norm(run.path[-1] - TARGET.position) < 0.005
    # The path in the turned frame is the path the model gives in its own frame.
    rollout = reach_model.rollout(DEMO_START, dt=0.02, steps=400)
    local = turned.to_local(run.path)
    gap = np.linalg.norm(local[:, None] - rollout[None], axis=2).min(axis=1)
    assert gap.max() < 0.01


def test_a_goal_beside_the_target_is_reached_beside_it(iiwa, iiwa_kinematics, offset_model) -> None:
    # Demonstrations that ended at an offset from the target (a release point above a
    # container, say): the arm stops at that offset, in the target's (turned) frame.
    turned = TargetFrame.from_pose(
        TARGET.position, Rotation.from_euler("z", -40, degrees=True).as_quat()
    )
    controller = controller_for(iiwa, iiwa_kinematics, offset_model)
    q0 = posture_at(iiwa_kinematics, turned.to_world(OFFSET_ATTRACTOR + DEMO_START))
    run = run_plant(controller, q0, turned, ticks=1000)
    assert run.outputs[-1].mode == Mode.CONVERGED
    goal = turned.to_world(OFFSET_ATTRACTOR)
    assert np.linalg.norm(run.path[-1] - goal) < 0.005
    assert run.outputs[-1].distance == pytest.approx(np.linalg.norm(run.path[-1] - goal), abs=1e-9)


def test_converged_holds_then_follows_a_moved_target(iiwa, iiwa_kinematics, reach_model) -> None:
    controller = controller_for(iiwa, iiwa_kinematics, reach_model)
    q0 = posture_at(iiwa_kinematics, TARGET.to_world(DEMO_START))
    run = run_plant(controller, q0, TARGET, ticks=1000)
    q = run.q[-1]
    held = controller.step(Observation(q=q, state_stamp_ns=1, target=TARGET))
    assert held.mode == Mode.CONVERGED and not held.velocities.any()
    moved = TargetFrame.at(TARGET.position + np.array([0.0, -0.08, 0.03]))
    again = run_plant(controller, q, moved, ticks=1000)
    assert again.outputs[0].mode in (Mode.RUNNING, Mode.FALLBACK)
    assert again.outputs[-1].mode == Mode.CONVERGED
    assert np.linalg.norm(again.path[-1] - moved.position) < 0.005


def test_stale_state_gives_zero_and_resumes(iiwa, iiwa_kinematics, reach_model) -> None:
    controller = controller_for(iiwa, iiwa_kinematics, reach_model)
    q = posture_at(iiwa_kinematics, TARGET.to_world(DEMO_START))
    fresh = Observation(q=q, state_stamp_ns=5, state_age_s=0.01, target=TARGET)
    assert controller.step(fresh, 1).mode == Mode.RUNNING
    old = Observation(q=q, state_stamp_ns=5, state_age_s=0.061, target=TARGET)
    out = controller.step(old, 2)
    assert out.mode == Mode.STALE and not out.velocities.any() and out.state_stamp_ns == 5
    assert "no joint state for 61 ms" in out.detail
    assert controller.step(fresh, 3).mode == Mode.RUNNING
    assert controller.events == [
        "idle -> running: ",
        "running -> stale: no joint state for 61 ms",
        "stale -> running: ",
    ]


def test_invalid_inputs_hold_and_are_counted_once_each(iiwa, iiwa_kinematics, reach_model) -> None:
    controller = controller_for(iiwa, iiwa_kinematics, reach_model)
    q = posture_at(iiwa_kinematics, TARGET.to_world(DEMO_START))
    bad = q.copy()
    bad[2] = np.nan
    for _ in range(3):  # the same bad state seen on three ticks
        out = controller.step(Observation(q=bad, state_stamp_ns=7, target=TARGET))
        assert out.mode == Mode.INVALID and not out.velocities.any()
    assert "non-finite position" in out.detail
    out = controller.step(Observation(q=q[:3], state_stamp_ns=8, target=TARGET))
    assert out.mode == Mode.INVALID and "3 positions for 7 joints" in out.detail
    out = controller.step(
        Observation(q=q, state_stamp_ns=9, target_error="pose has a non-finite value")
    )
    assert out.mode == Mode.INVALID and "invalid target" in out.detail
    assert controller.invalid_inputs == 3
    assert controller.step(Observation(q=q, state_stamp_ns=10, target=TARGET)).mode == Mode.RUNNING


def test_no_state_no_model_no_target_hold(iiwa, iiwa_kinematics, reach_model) -> None:
    controller = Controller(iiwa, kinematics=iiwa_kinematics)
    out = controller.step(Observation())
    assert out.mode == Mode.IDLE and not out.answer
    q = np.array(iiwa.home)
    out = controller.step(Observation(q=q, state_stamp_ns=1, target=TARGET))
    assert out.mode == Mode.IDLE and out.detail == "waiting for a model" and out.answer
    controller.set_model_error("model reach@2 does not load: not JSON")
    out = controller.step(Observation(q=q, state_stamp_ns=2, target=TARGET))
    assert out.mode == Mode.ERROR and "does not load" in out.detail
    controller.set_policy(DSPolicy(reach_model, "reach@1"))
    out = controller.step(Observation(q=q, state_stamp_ns=3))
    assert out.mode == Mode.IDLE and out.detail == "waiting for a target pose"
    assert not out.velocities.any()


FAR = DEMO_START + np.array([0.0, 0.25, 0.15])  # out of region C (the demos' box + 50 %)


def test_outside_region_stop_holds(iiwa, iiwa_kinematics, reach_model) -> None:
    controller = controller_for(iiwa, iiwa_kinematics, reach_model, outside="stop")
    q0 = posture_at(iiwa_kinematics, TARGET.to_world(FAR))
    run = run_plant(controller, q0, TARGET, ticks=20)
    assert all(o.mode == Mode.OUTSIDE for o in run.outputs)
    assert not run.velocities.any()
    assert run.outputs[0].inside is False and "outside region C; stopped" in run.outputs[0].detail


def test_outside_region_fallback_drives_in_and_hands_over(
    iiwa, iiwa_kinematics, reach_model
) -> None:
    controller = controller_for(iiwa, iiwa_kinematics, reach_model, outside="fallback")
    q0 = posture_at(iiwa_kinematics, TARGET.to_world(FAR))
    run = run_plant(controller, q0, TARGET, ticks=1000)
    modes = [o.mode for o in run.outputs]
    assert modes[0] == Mode.FALLBACK and Mode.RUNNING in modes and modes[-1] == Mode.CONVERGED
    assert controller.events[:2] == [
        "idle -> fallback: outside region C; attractor's linear system",
        "fallback -> running: ",
    ]
    assert np.linalg.norm(run.path[-1] - TARGET.position) < 0.005


def test_slowed_robot_is_slower_on_the_same_path(iiwa, iiwa_kinematics, reach_model) -> None:
    q0 = posture_at(iiwa_kinematics, TARGET.to_world(DEMO_START))
    normal = run_plant(controller_for(iiwa, iiwa_kinematics, reach_model), q0, TARGET, 2000)
    slowed = run_plant(
        controller_for(iiwa, iiwa_kinematics, reach_model, velocity_scale=0.03), q0, TARGET, 4000
    )
    assert len(slowed.outputs) > 1.5 * len(normal.outputs)
    limits = 0.03 * np.array([j.velocity for j in iiwa.joints])
    assert np.all(np.abs(slowed.velocities) <= limits + 1e-9)
    gap = np.linalg.norm(slowed.path[:, None] - normal.path[None], axis=2).min(axis=1)
    assert gap.max() < 0.01
    assert np.linalg.norm(slowed.path[-1] - TARGET.position) < 0.005


def test_max_speed_and_speed_factor(iiwa, iiwa_kinematics, reach_model) -> None:
    q0 = posture_at(iiwa_kinematics, TARGET.to_world(DEMO_START))
    for options in ({"max_speed": 0.05}, {"speed_factor": 0.3}):
        run = run_plant(
            controller_for(iiwa, iiwa_kinematics, reach_model, **options), q0, TARGET, 3000
        )
        speeds = np.linalg.norm(np.diff(run.path, axis=0), axis=1) / 0.02
        if "max_speed" in options:
            assert speeds.max() < 0.05 * 1.05
        assert run.outputs[-1].mode == Mode.CONVERGED


def test_batch_equals_one_by_one(iiwa, iiwa_kinematics, reach_model) -> None:
    policy = DSPolicy(reach_model, "reach@1")
    controllers = [Controller(iiwa, kinematics=iiwa_kinematics) for _ in range(3)]
    singles = [Controller(iiwa, kinematics=iiwa_kinematics) for _ in range(3)]
    for c in controllers + singles:
        c.set_policy(policy)
    observations = [
        Observation(
            q=posture_at(iiwa_kinematics, TARGET.to_world(s)), state_stamp_ns=i, target=TARGET
        )
        for i, s in enumerate(STARTS[:3])
    ]
    batch = step_batch(controllers, observations)
    for single, observation, out in zip(singles, observations, batch, strict=True):
        np.testing.assert_allclose(out.velocities, single.step(observation).velocities)
        assert out.state_stamp_ns == observation.state_stamp_ns


@pytest.mark.parametrize("outside", ["fallback", "stop"])
def test_a_model_that_stalls_away_from_its_goal_hands_over(
    iiwa, iiwa_kinematics, reach_model, outside
) -> None:
    # A stall speed above anything the model gives: every point farther than the stall
    # radius counts as a spurious attractor.
    controller = Controller(iiwa, ControllerOptions(), iiwa_kinematics)
    controller.set_policy(DSPolicy(reach_model, "reach@1", outside=outside, stall_speed=10.0))
    q0 = posture_at(iiwa_kinematics, TARGET.to_world(DEMO_START))
    run = run_plant(controller, q0, TARGET, ticks=1000)
    first = run.outputs[0]
    assert "the model stalls here (a spurious attractor)" in first.detail
    assert "model stalls 2" in controller.events[0]  # about 240 mm from the goal
    if outside == "stop":
        assert first.mode == Mode.OUTSIDE and not run.velocities.any()
        return
    modes = [o.mode for o in run.outputs]
    assert first.mode == Mode.FALLBACK and modes[-1] == Mode.CONVERGED
    # The fallback drives until within stall_release, then the model finishes.
    handover = modes.index(Mode.RUNNING)
    assert run.outputs[handover].distance <= 0.03 < run.outputs[handover - 1].distance


def test_a_stall_inside_stall_release_is_reported_once_and_still_converges(
    iiwa, iiwa_kinematics, reach_model
) -> None:
    # 20 mm from the goal: farther than the stall radius (10 mm), closer than the release
    # (30 mm). The fallback hands back at half the stall's distance, not at once.
    controller = Controller(iiwa, ControllerOptions(), iiwa_kinematics)
    controller.set_policy(DSPolicy(reach_model, "reach@1", stall_speed=10.0))
    goal = controller.policy.goal
    q0 = posture_at(iiwa_kinematics, TARGET.to_world(goal + np.array([0.0, 0.02, 0.0])))
    run = run_plant(controller, q0, TARGET, ticks=1000)
    stalls = [e for e in controller.events if e.startswith("model stalls")]
    assert len(stalls) == 1, controller.events
    assert run.outputs[-1].mode == Mode.CONVERGED


def test_a_mixed_batch_equals_one_by_one(iiwa, iiwa_kinematics, reach_model) -> None:
    """Two kinds of arm, slowed and sped-up robots, each its own rotated target, one joint
    pressed on its limit: the batched speed limits and IK group the robots correctly."""
    xarm = get_robot("xarm6")
    xarm_kinematics = Kinematics(xarm)
    rotated = [
        TargetFrame(TARGET.position, Rotation.from_euler("z", a).as_matrix())
        for a in (0.0, 0.3, -0.4, 0.2, 0.0)
    ]
    arms = [
        (iiwa, iiwa_kinematics, {}),
        (iiwa, iiwa_kinematics, {"velocity_scale": 0.4}),
        (xarm, xarm_kinematics, {"speed_factor": 2.0, "max_speed": 0.5}),
        (iiwa, iiwa_kinematics, {}),
        (xarm, xarm_kinematics, {}),
    ]
    observations = []
    for i, ((spec, kinematics, _), frame) in enumerate(zip(arms, rotated, strict=True)):
        q = posture_at(kinematics, frame.to_world(STARTS[i % len(STARTS)]))
        if i == 3:
            q[3] = spec.joints[3].lower + 0.05  # on the limit less the margin
        observations.append(Observation(q=q, state_stamp_ns=i, target=frame))

    def build() -> list[Controller]:
        return [controller_for(s, k, reach_model, **o) for s, k, o in arms]

    batch = step_batch(build(), observations)
    for single, observation, out in zip(build(), observations, batch, strict=True):
        alone = single.step(observation)
        assert (out.mode, out.detail, out.distance) == (alone.mode, alone.detail, alone.distance)
        assert out.mode in (Mode.RUNNING, Mode.FALLBACK)  # driving: through the IK
        np.testing.assert_allclose(out.velocities, alone.velocities, rtol=0, atol=1e-9)
        assert out.velocities.shape == observation.q.shape
