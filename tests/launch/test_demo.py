"""End to end: `attractor demo --headless --lockstep` reaches the shifted target for each
of the paper's arms, leaves no process behind, and its recording holds what it counts."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema_rs
import pytest

from shared.bus.mcap_log import read_log
from shared.foxglove.model_scene import DEMO_COLOUR
from shared.foxglove.schemas_files import official_schema
from shared.launch.environment import child_env
from shared.launch.ports import free_endpoint, free_port
from shared.launch.supervisor import Supervisor
from shared.robots.catalogue import get_robot
from shared.viewer.robot_model import RobotModel

ROBOTS = ["katana", "hoap3", "icub"]
_RUNS: dict[str, tuple[dict, str]] = {}


def _run(robot: str, procs: Supervisor, tmp: Path) -> tuple[dict, str]:
    if robot not in _RUNS:
        summary_path = tmp / f"{robot}.json"
        proc = procs.spawn(
            ["-m", "shared.cli", "demo", "--robot", robot, "--headless", "--lockstep"]
            + ["--record", str(tmp / f"{robot}.mcap"), "--json", str(summary_path)]
            + ["--trainer-port", str(free_port()), "--data-dir", str(tmp / "trainer")],
            child_env(free_endpoint(), isolated=True),
            f"demo-{robot}",
        )
        proc.wait(300)
        log = procs.log(f"demo-{robot}")
        assert summary_path.exists(), log
        _RUNS[robot] = (json.loads(summary_path.read_text()), log)
        print(summary_path.read_text())  # the figures, with pytest -s
    return _RUNS[robot]


@pytest.mark.parametrize("robot", ROBOTS)
def test_demo_reaches_the_shifted_target(robot, module_procs):
    summary, log = _run(robot, module_procs, module_procs.log_dir)
    assert summary["robot"] == robot
    assert summary["model"]["version"] >= 1 and summary["model"]["K"] >= 2
    assert summary["target_shifts"] == 1, log
    assert summary["reached"], log
    assert summary["final_error_m"] < 0.005
    assert summary["time_to_target_s"] > 0
    assert summary["ticks"] > 0 and summary["missed_ticks"] == 0
    assert summary["viewer_url"] is None  # headless
    assert "SIGKILL" not in log and "left behind" not in log, log


def test_the_demo_recording_holds_every_topic_the_summary_counts(module_procs):
    summary, _log = _run("katana", module_procs, module_procs.log_dir)
    counted = summary["recording"]["messages_per_topic"]
    messages, report = read_log(summary["recording"]["path"])  # the tolerant reader
    assert not report.damaged
    assert report.per_topic == counted
    for topic in (
        "attractor/robots/katana/joint_state",
        "attractor/robots/katana/command",
        "attractor/targets/target/pose",
        "attractor/controllers/katana/status",
        "attractor/models/katana_brick/events",
    ):
        assert counted.get(topic, 0) > 0, topic
    assert all(m.message is not None for m in messages if m.type_name)


# -- the recording tells the whole story (Foxglove-native, who was in control, health) --


_READ: dict[str, list] = {}  # each recording read once for the tests below


def _recording(robot: str, module_procs):
    summary, _log = _run(robot, module_procs, module_procs.log_dir)
    if robot not in _READ:
        messages, report = read_log(summary["recording"]["path"])
        assert not report.damaged
        _READ[robot] = messages
    return summary, _READ[robot]


@pytest.mark.parametrize("robot", ROBOTS)
def test_every_foxglove_message_validates_against_the_official_schema(robot, module_procs):
    _summary, messages = _recording(robot, module_procs)
    validators = {}
    checked: dict[str, int] = {}
    for m in messages:
        if not (m.schema_name or "").startswith("foxglove."):
            continue
        schema = official_schema(m.schema_name)
        assert schema is not None, m.schema_name
        if m.schema_name not in validators:
            validators[m.schema_name] = jsonschema_rs.validator_for(json.loads(schema))
        validators[m.schema_name].validate(json.loads(m.data))  # raises on the first miss
        checked[m.schema_name] = checked.get(m.schema_name, 0) + 1
    for name in ("FrameTransforms", "JointStates", "SceneUpdate", "Log", "PoseInFrame"):
        assert checked.get(f"foxglove.{name}", 0) > 0, (name, checked)


@pytest.mark.parametrize("robot", ROBOTS)
def test_the_recording_draws_the_robot_and_the_model(robot, module_procs):
    _summary, messages = _recording(robot, module_procs)
    links = RobotModel(get_robot(robot)).all_links
    frames = {
        t.child_frame_id
        for m in messages
        if m.topic == "attractor/sim/transforms"
        for t in m.message.transforms
    }
    assert {f"{robot}/base", *(f"{robot}/{link}" for link in links)} <= frames
    visuals = [m.message for m in messages if m.topic == f"attractor/robots/{robot}/visuals"]
    assert visuals, "no link geometry"
    drawn = {e.frame_id for e in visuals[0].entities}
    assert drawn and drawn <= frames and all(e.models for e in visuals[0].entities)
    joints = [m.message for m in messages if m.topic == f"attractor/robots/{robot}/joints"]
    assert joints and [j.name for j in joints[-1].joints] == list(get_robot(robot).joint_names)
    scene = [m.message for m in messages if m.topic == f"attractor/controllers/{robot}/scene"]
    assert scene and scene[0].entities[0].frame_id == f"{robot}/model"
    assert scene[0].entities[0].lines, "no region C or streamlines"
    taught = [m for m in messages if m.topic == f"attractor/teach/{robot}/demo"]
    n_demos = sum(m.message.event == "start" for m in taught)
    drawn_demos = [line for line in scene[0].entities[0].lines if line.color == DEMO_COLOUR]
    assert n_demos > 0 and len(drawn_demos) == n_demos  # fetched from the trainer by hash
    model_frames = [m for m in messages if m.topic == f"attractor/controllers/{robot}/frames"]
    assert model_frames, "the model's frame is never placed"


@pytest.mark.parametrize("robot", ROBOTS)
def test_the_recording_says_who_was_in_control_and_how_the_loop_ran(robot, module_procs):
    summary, messages = _recording(robot, module_procs)
    label = f"{summary['model']['name']}@{summary['model']['version']}"
    commands = [m.message for m in messages if m.topic == f"attractor/robots/{robot}/command"]
    driven = [c for c in commands if c.model == label]
    assert driven and all(c.provenance is not None for c in driven)
    provenance = driven[-1].provenance
    assert provenance.name == summary["model"]["name"]
    assert provenance.version == summary["model"]["version"]
    assert provenance.ref == "production" and len(provenance.dataset) > 8
    events = [m.message for m in messages if m.topic == f"attractor/controllers/{robot}/events"]
    assert [e.model for e in events if e.event == "model_swap"][-1] == label
    health = [m.message for m in messages if m.topic == f"attractor/controllers/{robot}/health"]
    assert len(health) >= 2 and sum(h.ticks for h in health) > 0
    assert all(0.9 < h.window_s < 3.0 for h in health), [h.window_s for h in health]
    logged = {m.topic.rsplit("/", 1)[-1] for m in messages if m.topic.startswith("attractor/logs/")}
    assert {"controller", "simulator", "trainer", "tracker", "recorder"} <= logged, logged


@pytest.mark.parametrize("robot", ROBOTS)
def test_inspect_agrees_with_the_demo_summary(robot, module_procs):
    summary, _messages = _recording(robot, module_procs)
    out = module_procs.log_dir / f"inspect-{robot}.json"
    proc = module_procs.spawn(
        ["-m", "shared.cli", "inspect", summary["recording"]["path"], "--json", str(out)],
        child_env(free_endpoint(), isolated=True),
        f"inspect-{robot}",
    )
    assert proc.wait(120) == 0, module_procs.log(f"inspect-{robot}")
    printed = module_procs.log(f"inspect-{robot}")
    inspected = json.loads(out.read_text())
    (mine,) = [r for r in inspected["robots"] if r["robot"] == robot]
    label = f"{summary['model']['name']}@{summary['model']['version']}"
    assert mine["models"][-1]["model"] == label
    assert mine["models"][-1]["provenance"]["ref"] == "production"
    assert "converged" in [s["state"] for s in mine["states"]] or summary["final_error_m"] < 0.005
    assert mine["health"]["source"] == "health" and mine["health"]["missed"] == 0
    last = [r for r in mine["reaches"] if r["reached_at_s"] is not None][-1]
    # Both read the same status stream by receipt time: the demo live, inspect as recorded.
    assert last["since_motion_start_s"] == pytest.approx(summary["time_to_target_s"], abs=0.3)
    topics = {t["topic"]: t for t in inspected["topics"]}
    assert topics[f"attractor/robots/{robot}/joints"]["schema_name"] == "foxglove.JointStates"
    assert label in printed and "reached in" in printed
