"""`attractor bench tasks --quick`: the robot experiments through the real services.

One task (hoap3_box) on its own hub, trainer, lock-step simulator, tracker, controller and
recorder, as processes; the test checks the JSON's shape and what it says, the figures,
the recordings, and that no process is left behind.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import uuid
from pathlib import Path

import psutil

from shared.bus.mcap_log import read_log
from shared.eval.table_iv import METRIC_NAMES
from shared.launch.environment import REPO


def _bench(*args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "shared.cli", "bench", "tasks", *args],
        cwd=REPO,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )


def _tagged(tag: str) -> list[int]:
    """Processes started with ATTRACTOR_TEST_TAG=tag in their environment."""
    found = []
    for proc in psutil.process_iter():
        try:
            if proc.environ().get("ATTRACTOR_TEST_TAG") == tag:
                found.append(proc.pid)
        except (psutil.NoSuchProcess, psutil.AccessDenied, psutil.ZombieProcess):
            continue
    return found


def test_bench_tasks_quick_runs_the_experiments_through_the_services(tmp_path):
    """--quick, with the recordings that the full run makes (--record)."""
    tag = uuid.uuid4().hex
    env = {k: v for k, v in os.environ.items() if not k.startswith("ATTRACTOR_")}
    env.update(PYTHONPATH=str(REPO), ATTRACTOR_TEST_TAG=tag)
    out, result_path = tmp_path / "out", tmp_path / "tasks.json"
    done = _bench("--quick", "--record", "--out-dir", str(out), "--json", str(result_path), env=env)
    assert done.returncode == 0, done.stderr[-3000:]
    assert _tagged(tag) == [], "the bench left processes behind"

    result = json.loads(result_path.read_text())
    (entry,) = result["tasks"]
    assert (entry["robot"], entry["task"], entry["n_demos"]) == ("hoap3", "hoap3_box", 4)
    assert entry["K"] >= 1 and set(entry["metrics"]) == set(METRIC_NAMES)
    assert all(value >= 0 for value in entry["metrics"].values())
    assert entry["paper"]["K"] == 5 and entry["paper"]["MPP"] == 0.42
    assert entry["all_reached"] and len(entry["reproductions"]) == 4
    assert all(r["final_error_mm"] < 5 for r in entry["reproductions"])
    g = entry["generalisation"]
    assert g["starts"] >= 3 and 0 <= g["reached_fraction"] <= 1 and g["median_time_s"] > 0
    shifts = entry["shifts"]
    assert len(shifts["times_s"]) == 3 and len(shifts["targets"]) == 4
    assert shifts["reached_all"] == all(t is not None for t in shifts["times_s"])
    assert isinstance(entry["push"]["reached"], bool)
    assert entry["push"]["deviation_m"] > 0.005  # the push moved the hand off its path
    home, random = entry["from_home"], entry["random_starts"]
    assert home["reached"] and home["final_error_mm"] < 5
    assert random["starts"] == 3 and random["reached_fraction"] == 1.0
    assert set(entry["slowed"]) == {"0.5", "0.25"}
    for slowed in entry["slowed"].values():
        assert slowed["starts"] >= 2 and slowed["reached_fraction"] == 1.0
        assert 0 <= slowed["max_deviation_m"] < 0.01
        for run in slowed["runs"]:  # lowered limits did not speed anything up
            assert run["time_to_target_s"] >= 0.95 * run["unperturbed_time_s"]

    for figure in entry["figures"]:
        assert Path(figure).stat().st_size > 5_000, figure
    assert {Path(f).name for f in entry["figures"]} == {
        f"hoap3_box_{name}.png"
        for name in ("learning", "generalisation", "shifts", "perturbations")
    }
    assert len(entry["recordings"]) == 6  # teaching and each of the five sections
    for recording in entry["recordings"]:
        _messages, report = read_log(recording)
        assert report.per_topic.get("attractor/robots/hoap3/ee_pose", 0) > 50, recording
    assert "hoap3_box" in done.stdout and "paper" in done.stdout


def test_bad_input_is_one_line_and_exit_2(tmp_path):
    for args, words in (
        (["--tasks", "juggling"], "unknown task 'juggling'"),
        (["--sections", "learning,dancing"], "unknown section(s) dancing"),
    ):
        done = _bench(*args, "--out-dir", str(tmp_path / "out"))
        assert done.returncode == 2, done.stderr
        assert words in done.stderr and "Traceback" not in done.stderr
        assert len(done.stderr.strip().splitlines()) == 1, done.stderr
