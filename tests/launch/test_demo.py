"""End to end: `attractor demo --headless --lockstep` reaches the shifted target for each
of the paper's arms, leaves no process behind, and its recording holds what it counts."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from shared.bus.mcap_log import read_log
from shared.launch.environment import child_env
from shared.launch.ports import free_endpoint, free_port
from shared.launch.supervisor import Supervisor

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
