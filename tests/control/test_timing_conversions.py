"""Absolute deadlines, tick statistics, and the bus messages the controller reads and writes."""

from __future__ import annotations

import numpy as np
import pytest

from shared.bus.messages import (
    ControllerStatus,
    Header,
    JointState,
    Pose,
    Quaternion,
    TargetPose,
    Vector3,
)
from shared.control import Controller, Deadlines, DSPolicy, Mode, Observation, TickRecorder
from shared.control.conversions import (
    command_message,
    joint_positions,
    status_message,
    target_frame,
)

H = Header(stamp_ns=1_000, seq=3)


def test_deadlines_do_not_drift_and_count_skipped_ones() -> None:
    deadlines = Deadlines(period_s=0.02, start_s=10.0)
    for k in range(1, 1001):
        assert deadlines.advance(now_s=deadlines.next_s + 0.005) == pytest.approx(10.0 + 0.02 * k)
    assert deadlines.missed == 0
    # A tick that ends 2.5 periods after its deadline: the next two have passed, skipped.
    late = deadlines.next_s + 0.05
    assert deadlines.advance(now_s=late) == pytest.approx(10.0 + 0.02 * 1003)
    assert deadlines.missed == 2


def test_tick_recorder_percentiles_over_its_window() -> None:
    recorder = TickRecorder(window=100)
    for k in range(150):
        recorder.record(start_s=0.02 * k, lateness_s=1e-4 * (k % 100), compute_s=2e-4)
    s = recorder.summary()
    assert s["ticks"] == 150 and s["window"] == 100
    assert s["period_mean_s"] == pytest.approx(0.02)
    assert s["compute_p99_s"] == pytest.approx(2e-4)
    assert s["lateness_max_s"] == pytest.approx(99e-4)
    assert TickRecorder().summary() == {"ticks": 0, "missed": 0, "window": 0}


def test_joint_positions_by_name_in_catalogue_order() -> None:
    state = JointState(header=H, names=["b", "a", "c"], position=[2.0, 1.0, 3.0])
    q, why = joint_positions(state, ("a", "b"))
    np.testing.assert_array_equal(q, [1.0, 2.0])
    assert why == ""
    assert joint_positions(state, ("a", "z")) == (None, "no position for z")


def test_nan_in_a_json_state_reaches_the_controller_as_invalid(iiwa, iiwa_kinematics) -> None:
    names = iiwa.joint_names
    payload = JointState(header=H, names=list(names), position=[0.0] * 7).model_dump_json()
    state = JointState.model_validate_json(payload.replace("0.0]", "NaN]"))
    q, _ = joint_positions(state, names)
    out = Controller(iiwa, kinematics=iiwa_kinematics).step(Observation(q=q, state_stamp_ns=1))
    assert out.mode == Mode.INVALID


def test_target_pose_to_frame_and_bad_quaternion() -> None:
    pose = TargetPose(
        header=H, pose=Pose(position=Vector3(x=0.5), orientation=Quaternion(z=1, w=0))
    )
    frame, why = target_frame(pose)
    np.testing.assert_allclose(frame.to_local([0.6, 0.0, 0.0]), [-0.1, 0.0, 0.0], atol=1e-12)
    bad = TargetPose(header=H, pose=Pose(orientation=Quaternion(w=0.5)))
    assert target_frame(bad) == (None, "orientation quaternion has norm 0.5, not 1")


def test_command_and_status_messages(iiwa, iiwa_kinematics, reach_model) -> None:
    controller = Controller(iiwa, kinematics=iiwa_kinematics)
    controller.set_policy(DSPolicy(reach_model, "reach@4", outside="stop"))
    out = controller.step(Observation(q=np.array(iiwa.home), state_stamp_ns=42), now_ns=7)
    command = command_message(H, iiwa.joint_names, out)
    assert command.state_stamp_ns == 42 and command.model == "reach@4"
    assert command.velocities == [0.0] * 7
    recorder = TickRecorder()
    recorder.record(0.0, 1e-4, 2e-4)
    status = status_message(H, controller, "target", 50.0, recorder.summary())
    again = ControllerStatus.model_validate_json(status.model_dump_json())
    assert again == status
    assert again.state == "idle" and again.outside_policy == "stop" and again.since_ns == 7
    assert again.ticks.ticks == 1 and again.ticks.compute_p50_s == pytest.approx(2e-4)
