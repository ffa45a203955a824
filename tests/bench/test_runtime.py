"""`attractor bench runtime --quick` as a user runs it: real processes, every section."""

import json
import os
import subprocess
import sys

from shared.launch.environment import REPO

PIECES = ("state decode", "FK + Jacobian", "frame transform", "IK solve (ik_step)")


def test_bench_runtime_quick(tmp_path):
    out, png = tmp_path / "runtime.json", tmp_path / "scaling.png"
    # One BLAS thread: on a shared machine the baselines' threads otherwise cost minutes.
    env = {k: v for k, v in os.environ.items() if not k.startswith("ATTRACTOR_")}
    env.update(PYTHONPATH=str(REPO), OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    run = subprocess.run(
        [sys.executable, "-m", "shared.cli", "bench", "runtime", "--quick", "--shape", "Line"]
        + ["--json", str(out), "--png", str(png)],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=480,
    )
    assert run.returncode == 0, run.stderr[-3000:]
    result = json.loads(out.read_text())
    assert {"inference", "training", "loop", "scaling", "bus", "trainer"} <= set(result)
    names = [row["name"] for row in result["inference"]]
    assert names[:2] == ["velocity, one point"] * 2
    training = [row["name"] for row in result["training"]]
    assert "whole fit (Table III + region), one LASA shape" in training
    for row in result["inference"] + result["training"]:
        assert row["ours_s"] > 0 and row["baseline_s"] > 0
        assert row["ratio"] == row["baseline_s"] / row["ours_s"]

    loop = result["loop"]
    assert loop["ticks"] > 0 and loop["baseline_sleep_timer"]["ticks"] > 0
    assert loop["lateness_p99_ms"] >= 0 and loop["missed_ticks"] >= 0
    assert loop["state_to_command_ms"]["count"] > 0
    assert all(loop["runs"][r]["state_to_command_ms"]["count"] > 0 for r in loop["runs"])
    for piece in PIECES:
        assert loop["tick_cost"][piece]["ours_s"]["median"] > 0
    assert loop["tick_cost"]["IK solve (ik_step)"]["baseline"] == "np.linalg.pinv(J) @ v"

    scaling = result["scaling"]
    batched = {p["batch"] for p in scaling["points"]}
    assert batched == {True, False}
    counts = {p["robots"] for p in scaling["points"]}
    assert scaling["max_robots_at_50hz"] in counts | {0}
    for point in scaling["points"]:
        assert point["ticks"] > 0 and point["running"] > 0
        assert point["state_to_command_ms"]["count"] > 0
    assert result["bus"]["recorder"]["lost"] == 0
    assert result["trainer"]["throughput"]["succeeded"] == result["trainer"]["throughput"]["jobs"]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "scaling" in run.stdout and "Traceback" not in run.stderr
