"""The recorder as a real process: record then read, malformed and unknown keys, kill -9."""

from __future__ import annotations

import json
import signal
import time

import pytest
from mcap.reader import make_reader

from shared.bus.lifecycle import wait_for_services
from shared.bus.mcap_log import LogWriter, read_log
from shared.bus.messages import (
    ControllerStatus,
    EndEffectorPose,
    JointState,
    JointVelocityCommand,
    Pose,
    SimClock,
    Vector3,
)


def _start_recorder(procs, env, bus, out, *extra):
    recorder = procs.spawn(
        ["-m", "shared.cli", "record", "--out", str(out), *extra], env, "recorder"
    )
    assert wait_for_services(bus, ["recorder"], timeout_s=20), procs.log("recorder")
    return recorder


def test_record_then_read_returns_equal_messages(procs, env, bus, hub, tmp_path):
    out, counts = tmp_path / "log.mcap", tmp_path / "counts.json"
    recorder = _start_recorder(procs, env, bus, out, "--json", str(counts))
    k = bus.keys
    pubs = {
        k.command("iiwa"): bus.publisher(k.command("iiwa")),
        k.controller_status("iiwa"): bus.publisher(k.controller_status("iiwa")),
        k.ee_pose("iiwa"): bus.publisher(k.ee_pose("iiwa"), lossless=True),
        k.sim_clock(): bus.publisher(k.sim_clock()),
    }
    sent: dict[str, list] = {key: [] for key in pubs}
    for i in range(40):
        for key, pub in pubs.items():
            h = pub.header(frame_id="base")
            if pub.message_type is JointVelocityCommand:
                m = JointVelocityCommand(header=h, names=["a"], velocities=[i], state_stamp_ns=i)
            elif pub.message_type is ControllerStatus:
                m = ControllerStatus(header=h, robot="iiwa", state="running", rate_hz=100.0)
            elif pub.message_type is EndEffectorPose:
                m = EndEffectorPose(header=h, pose=Pose(position=Vector3(x=i * 0.01)))
            else:
                m = SimClock(header=h, sim_time_ns=i * 1000, step=i, dt_s=1e-6)
            pub.put(m)
            sent[key].append(m)
    bus.session.put(k.command("iiwa"), b'{"header": {"stamp_ns": 1}}')  # malformed: dropped
    bus.session.put(k.key("custom/thing"), b'{"header": {"stamp_ns": 42}, "v": 1}')
    time.sleep(0.5)
    recorder.stop()
    assert recorder.returncode == 0, procs.log("recorder")

    messages, report = read_log(out)
    assert not report.damaged and report.undecodable == 0
    for key, expected in sent.items():
        assert [m.message for m in messages if m.topic == key] == expected
    custom = [m for m in messages if m.topic == k.key("custom/thing")]
    assert len(custom) == 1 and custom[0].message is None and custom[0].publish_time_ns == 42
    assert [m.log_time_ns for m in messages] == sorted(m.log_time_ns for m in messages)
    stats = json.loads(counts.read_text())
    # Beside what was sent: the recorder's own log lines (foxglove.Log), recorded too.
    own_log = [m for m in messages if m.topic == k.log("recorder")]
    assert own_log and all(m.schema_name == "foxglove.Log" for m in own_log)
    assert stats["malformed"] == 1 and stats["written"] == 4 * 40 + 1 + len(own_log)

    # Foxglove's conventions: a complete, indexed file; jsonschema + json; their names.
    with open(out, "rb") as f:
        summary = make_reader(f).get_summary()
    channels = {c.topic: c for c in summary.channels.values()}
    pose = channels[k.ee_pose("iiwa")]
    assert pose.message_encoding == "json"
    assert summary.schemas[pose.schema_id].name == "foxglove.PoseInFrame"
    assert summary.schemas[pose.schema_id].encoding == "jsonschema"
    assert channels[k.key("custom/thing")].schema_id == 0
    first_pose = next(m for m in messages if m.topic == k.ee_pose("iiwa"))
    assert first_pose.publish_time_ns == first_pose.message.header.stamp_ns
    assert json.loads(first_pose.data)["timestamp"]["sec"] > 0


def test_kill_9_loses_at_most_the_last_chunk(procs, env, bus, hub, tmp_path):
    out = tmp_path / "crash.mcap"
    recorder = _start_recorder(procs, env, bus, out, "--flush-interval", "0.2")
    pub = bus.publisher(bus.keys.command("iiwa"))
    sent = []

    def burst(n: int) -> None:
        for _ in range(n):
            m = JointVelocityCommand(
                header=pub.header(), names=["a"], velocities=[1.0], state_stamp_ns=0
            )
            pub.put(m)
            sent.append(m)

    burst(300)
    time.sleep(1.2)  # several flush intervals: these 300 are on disk in closed chunks
    burst(300)
    recorder.stop(signal.SIGKILL)

    messages, report = read_log(out)
    recovered = [m.message for m in messages if m.topic == pub.key]  # not its own log lines
    assert report.damaged, "a killed recorder cannot have written the summary"
    assert len(recovered) >= 300
    assert recovered == sent[: len(recovered)]  # a prefix: nothing out of order or invented
    with pytest.raises(Exception), open(out, "rb") as f:  # noqa: B017 - any error will do
        list(make_reader(f).iter_messages())


def _write_log(path, n: int) -> list[JointState]:
    written = []
    with LogWriter(path, chunk_bytes=2048) as writer:
        for i in range(n):
            m = JointState(header={"stamp_ns": 1000 + i, "seq": i}, names=["a"], position=[i])
            writer.write(
                "attractor/robots/r/joint_state",
                m.model_dump_json().encode(),
                log_time_ns=2000 + i,
                publish_time_ns=1000 + i,
                message_type=JointState,
                sequence=i,
            )
            written.append(m)
    return written


@pytest.mark.parametrize("damage", ["truncate", "corrupt"])
def test_reader_recovers_everything_before_the_damage(tmp_path, damage):
    path = tmp_path / "damaged.mcap"
    written = _write_log(path, 2000)
    data = bytearray(path.read_bytes())
    middle = len(data) // 2
    if damage == "truncate":
        data = data[:middle]
    else:
        data[middle : middle + 64] = bytes(64)
    path.write_bytes(bytes(data))
    messages, report = read_log(path)
    assert report.damaged and report.error
    recovered = [m.message for m in messages]
    assert 0 < len(recovered) < len(written)
    assert recovered == written[: len(recovered)]
    assert report.messages == len(recovered)
