"""Schemas, keys, registry and settings: pure, no processes."""

from __future__ import annotations

import json

import pytest
from pydantic import ValidationError

from shared.bus.keys import Keys
from shared.bus.mcap_log import json_schema
from shared.bus.messages import (
    MESSAGE_TYPES,
    ControllerStatus,
    EndEffectorPose,
    Header,
    JointState,
    JointVelocityCommand,
    ModelEvent,
    ObjectPose,
    Perturbation,
    Pose,
    Quaternion,
    SceneDescription,
    SceneRobot,
    SceneShape,
    SimClock,
    TargetPose,
    TickStatistics,
    Vector3,
)
from shared.bus.registry import Registry
from shared.bus.settings import BusSettings
from shared.foxglove.messages import FOXGLOVE_TYPES

H = Header(stamp_ns=1_700_000_000_123_456_789, seq=7, frame_id="iiwa_base")

EXAMPLES = [
    JointState(header=H, names=["a", "b"], position=[0.1, -0.2], velocity=[0.0, 1.0]),
    EndEffectorPose(
        header=H, pose=Pose(position=Vector3(x=0.5, z=0.3), orientation=Quaternion(z=1, w=0))
    ),
    TargetPose(header=H),
    JointVelocityCommand(
        header=H, names=["a"], velocities=[0.3], state_stamp_ns=5, model="reach@3"
    ),
    Perturbation(
        header=H, kind="push", link="lbr_iiwa_link_7", force=Vector3(x=20), duration_s=0.2
    ),
    Perturbation(header=H, kind="displace", joint_names=["a"], joint_offsets=[0.1]),
    ControllerStatus(header=H, robot="iiwa", state="running", distance_to_target=0.02),
    ControllerStatus(
        header=H,
        robot="katana",
        state="fallback",
        since_ns=5,
        confident=False,
        outside_policy="fallback",
        invalid_inputs=2,
        ticks=TickStatistics(ticks=10, missed=1, window=10, compute_p99_s=2e-4),
    ),
    ModelEvent(
        header=H, name="reach", version=3, event="published", key="attractor/models/reach/3"
    ),
    SimClock(header=H, sim_time_ns=1_000_000, step=1, dt_s=0.001),
    ObjectPose(header=H, pose=Pose(position=Vector3(x=1.0, z=0.02))),
    SceneDescription(
        header=H.model_copy(update={"frame_id": "world"}),
        robots=[SceneRobot(name="katana", kind="katana", base=Pose(position=Vector3(y=1.5)))],
        objects=[
            SceneShape(name="brick", shape="box", size=[0.04, 0.04, 0.03], pose=Pose(), mass=0.05),
            SceneShape(name="ball", shape="sphere", size=[0.02], pose=Pose(), colour=[1, 0, 0, 1]),
            SceneShape(name="can", shape="cylinder", size=[0.03, 0.1], pose=Pose()),
        ],
    ),
]


@pytest.mark.parametrize("message", EXAMPLES, ids=lambda m: type(m).__name__)
def test_json_round_trip(message):
    again = type(message).model_validate_json(message.model_dump_json())
    assert again == message


def test_every_type_is_registered_and_has_a_schema():
    registry = Registry()
    registered = {r.message_type for r in registry.routes}
    assert registered == set(MESSAGE_TYPES) | set(FOXGLOVE_TYPES)
    for t in registered:
        schema = json.loads(json_schema(t))
        if t.mcap_schema_name().startswith("foxglove."):  # Foxglove's own, as shipped
            assert schema["title"] == t.mcap_schema_name()
        else:
            assert "header" in schema["properties"]


def test_poses_are_shaped_as_foxglove_pose_in_frame():
    pose = EXAMPLES[1]
    wire = json.loads(pose.model_dump_json())
    assert wire["timestamp"] == {"sec": 1_700_000_000, "nsec": 123_456_789}
    assert wire["frame_id"] == "iiwa_base"
    assert wire["pose"]["position"] == {"x": 0.5, "y": 0.0, "z": 0.3}
    assert wire["pose"]["orientation"] == {"x": 0.0, "y": 0.0, "z": 1.0, "w": 0.0}
    assert EndEffectorPose.mcap_schema_name() == "foxglove.PoseInFrame"
    assert TargetPose.mcap_schema_name() == "foxglove.PoseInFrame"
    assert JointState.mcap_schema_name() == "attractor.JointState"
    schema = json.loads(json_schema(EndEffectorPose))
    assert {"timestamp", "frame_id", "pose"} <= set(schema["properties"])
    assert schema["title"] == "foxglove.PoseInFrame"  # the official schema, not ours


def test_validators_reject_inconsistent_messages():
    with pytest.raises(ValidationError):
        JointState(header=H, names=["a", "b"], position=[0.1])
    with pytest.raises(ValidationError):
        JointVelocityCommand(header=H, names=["a"], velocities=[], state_stamp_ns=0)
    with pytest.raises(ValidationError):
        Perturbation(header=H, kind="push", link="", duration_s=0.1)
    with pytest.raises(ValidationError):
        Perturbation(header=H, kind="displace", joint_names=["a"], joint_offsets=[])
    with pytest.raises(ValidationError):
        Header(stamp_ns=-1)


def test_keys_and_registry_agree():
    keys = Keys("lab1")
    registry = Registry()
    expected = {
        keys.joint_state("iiwa"): JointState,
        keys.ee_pose("iiwa"): EndEffectorPose,
        keys.command("iiwa"): JointVelocityCommand,
        keys.perturbation("iiwa"): Perturbation,
        keys.target_pose("cup"): TargetPose,
        keys.controller_status("iiwa"): ControllerStatus,
        keys.model_events("reach"): ModelEvent,
        keys.sim_clock(): SimClock,
        keys.object_pose("ball"): ObjectPose,
    }
    for key, message_type in expected.items():
        assert key.startswith("lab1/")
        route = registry.route(keys.relative(key))
        assert route is not None and route.message_type is message_type, key
    assert registry.route("robots/iiwa/unknown") is None
    assert registry.route("robots/iiwa/command").lossless
    assert not registry.route("robots/iiwa/joint_state").lossless
    assert keys.relative("other/robots/x/command") is None
    assert keys.alive("recorder") == "lab1/alive/recorder/*"
    with pytest.raises(ValueError):
        keys.joint_state("a/b")
    with pytest.raises(ValueError):
        keys.command("*")


def test_settings_from_environment_and_flags():
    env = {
        "ATTRACTOR_ZENOH_CONNECT": "tcp/10.0.0.2:7447, tcp/10.0.0.3:7447",
        "ATTRACTOR_PREFIX": "lab1",
        "ATTRACTOR_HUB_FALLBACK": "0",
    }
    s = BusSettings.from_env(env)
    assert s.connect == ["tcp/10.0.0.2:7447", "tcp/10.0.0.3:7447"]
    assert s.prefix == "lab1" and not s.hub_fallback
    s = BusSettings.from_env(env, prefix="lab2", connect="tcp/127.0.0.1:1234", listen=None)
    assert s.prefix == "lab2" and s.connect == ["tcp/127.0.0.1:1234"]
    assert BusSettings.from_env({}).connect == ["tcp/127.0.0.1:7447"]


def test_controller_status_extensions_are_optional():
    # An older publisher's status (without the controller's new fields) still parses.
    old = '{"header": {"stamp_ns": 1}, "robot": "iiwa", "state": "stopped"}'
    status = ControllerStatus.model_validate_json(old)
    assert status.ticks is None and status.invalid_inputs == 0 and status.outside_policy is None


@pytest.mark.parametrize(
    "fields",
    [
        {"shape": "box", "size": [0.1, 0.1]},  # a box needs three edges
        {"shape": "sphere", "size": [0.0]},  # sizes are positive
        {"shape": "cone", "size": [0.1]},
        {"shape": "sphere", "size": [0.1], "colour": [1, 0, 0]},  # RGBA
    ],
)
def test_scene_shapes_reject_wrong_sizes(fields):
    with pytest.raises(ValidationError):
        SceneShape(name="x", pose=Pose(), **fields)


def test_scene_key_and_route():
    keys = Keys("lab")
    assert keys.sim_scene() == "lab/sim/scene"
    assert Registry().route("sim/scene").message_type is SceneDescription
