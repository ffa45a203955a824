"""`attractor inspect`'s reading of a recording: a written one whose story is known, the
committed replay fixture, and the same cut short as a crash leaves it."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from shared.bus.inspection import format_summary, inspect_recording
from shared.bus.keys import Keys
from shared.bus.mcap_log import LogWriter
from shared.bus.messages import (
    ControllerEvent,
    ControllerStatus,
    Header,
    LoopHealth,
    ModelProvenance,
    Pose,
    TargetPose,
    Vector3,
)
from shared.foxglove.messages import Log

FIXTURE = Path(__file__).parents[1] / "data" / "replay_katana_lockstep.mcap"
S = 1_000_000_000
T0 = 1_800_000_000 * S


def _write(path: Path) -> None:
    """10 s: reach@2 from 1 s, the target shifts 3 cm at 4 s, reached 1.5 s later, one
    second of the loop with 3 missed ticks and a stale period at 6 s; the controller logs
    two info lines and a warning, the simulator an error."""
    keys = Keys()
    provenance = ModelProvenance(name="reach", version=2, ref="production", dataset="abc123")
    with LogWriter(path) as log:

        def put(key: str, message, t_s: float) -> None:
            stamp = T0 + round(t_s * S)
            log.write(
                key,
                message.model_dump_json().encode(),
                log_time_ns=stamp,
                publish_time_ns=stamp,
                message_type=type(message),
            )

        put(
            keys.controller_events("arm"),
            ControllerEvent(
                header=Header(stamp_ns=T0 + S),
                robot="arm",
                event="model_swap",
                model="reach@2",
                provenance=provenance,
            ),
            1.0,
        )
        for i in range(100):  # 10 Hz
            t = i / 10
            x = 0.3 if t < 4.0 else 0.33
            put(
                keys.target_pose("goal"),
                TargetPose(header=Header(stamp_ns=T0), pose=Pose(position=Vector3(x=x))),
                t,
            )
            if t < 1.0:
                state, distance = "idle", None
            elif t < 3.0 or 4.0 <= t < 5.5:
                state, distance = "running", 0.02
            elif 6.0 <= t < 6.3:
                state, distance = "stale", 0.001
            else:
                state, distance = "converged", 0.001
            put(
                keys.controller_status("arm"),
                ControllerStatus(
                    header=Header(stamp_ns=T0),
                    robot="arm",
                    state=state,
                    model="reach@2" if t >= 1.0 else "",
                    target="goal",
                    distance_to_target=distance,
                ),
                t + 0.01,
            )
        for t, service, level, text in (
            (0.5, "controller", 2, "started"),
            (1.0, "controller", 2, "model reach@2"),
            (6.0, "controller", 3, "no joint state for 0.1 s: stale"),
            (6.1, "simulator", 4, "physics step failed"),
        ):
            line = Log(header=Header(stamp_ns=T0), level=level, message=text, name=service)
            put(keys.log(service), line, t)
        for second in range(1, 10):
            put(
                keys.controller_health("arm"),
                LoopHealth(
                    header=Header(stamp_ns=T0),
                    robot="arm",
                    window_s=1.0,
                    ticks=50,
                    rate_hz=50.0,
                    missed=3 if second == 6 else 0,
                    lateness_p50_s=1e-4,
                    lateness_p99_s=5e-3 if second == 6 else 5e-4,
                    lateness_max_s=9e-3 if second == 6 else 6e-4,
                    compute_p99_s=3e-4,
                    stale_ticks=15 if second == 6 else 0,
                    stale_periods=1 if second == 6 else 0,
                ),
                float(second) + 0.05,
            )


def test_a_known_story_is_told_back(tmp_path):
    path = tmp_path / "story.mcap"
    _write(path)
    s = inspect_recording(path)
    assert not s.damaged and s.duration_s == pytest.approx(9.91)
    (arm,) = s.robots
    (use,) = arm.models
    assert (use.model, use.from_s, use.provenance.ref) == ("reach@2", 1.0, "production")
    assert [c.state for c in arm.states] == ["idle", "running", "converged", "running",
                                             "converged", "stale", "converged"]  # fmt: skip
    assert arm.motion_started_at_s == pytest.approx(1.01)
    (target,) = s.targets
    assert [round(x.at_s, 2) for x in target.shifts] == [4.0]
    assert target.shifts[0].moved_m == pytest.approx(0.03)
    (reach,) = arm.reaches
    assert reach.seconds == pytest.approx(1.51) and reach.since_motion_start_s == pytest.approx(4.5)
    h = arm.health
    assert (h.source, h.seconds, h.ticks, h.missed, h.stale_ticks) == ("health", 9, 450, 3, 15)
    assert h.lateness_p99_s == 5e-3 and h.worst_second_at_s == pytest.approx(6.05)
    text = format_summary(s)
    assert "model reach@2 (from production), data abc123" in text
    assert "reached in 1.51 s (4.50 s from the motion's start)" in text
    assert "3 missed" in text and "worst second at 6.05 s" in text
    lines = {g.service: (g.lines, g.by_level) for g in s.logs}
    assert lines == {"controller": (3, {"INFO": 2, "WARNING": 1}), "simulator": (1, {"ERROR": 1})}
    assert [(x.service, x.level) for x in s.notable_logs] == [
        ("controller", "WARNING"),
        ("simulator", "ERROR"),
    ]
    assert "logs: controller 3 (1 warning), simulator 1 (1 error)" in text
    assert "6.10 s  simulator ERROR: physics step failed" in text


def test_the_replay_fixture_without_events_falls_back_to_the_commands():
    s = inspect_recording(FIXTURE)
    topics = {t.topic: t for t in s.topics}
    assert topics["attractor/robots/katana/joint_state"].schema_name == "attractor.JointState"
    assert topics["attractor/targets/target/pose"].rate_hz == pytest.approx(50.0, rel=0.05)
    (katana,) = s.robots
    assert [m.model for m in katana.models] == ["replay_katana_model.json"]


def test_a_crash_cut_recording_is_read_up_to_the_cut(tmp_path):
    cut = tmp_path / "cut.mcap"
    shutil.copy(FIXTURE, cut)
    whole = inspect_recording(FIXTURE).messages
    with open(cut, "r+b") as f:
        f.truncate(cut.stat().st_size * 2 // 3)
    s = inspect_recording(cut)
    assert s.damaged and 0 < s.messages < whole
    assert "damaged" in format_summary(s)
