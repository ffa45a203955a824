"""`attractor bench runtime --quick` as a user runs it: a real process, every row timed."""

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_bench_runtime_quick(tmp_path):
    out = tmp_path / "runtime.json"
    # One BLAS thread: on a shared machine the baselines' threads otherwise cost minutes.
    env = {**os.environ, "PYTHONPATH": str(ROOT), "OMP_NUM_THREADS": "1"}
    env["OPENBLAS_NUM_THREADS"] = "1"
    run = subprocess.run(
        [sys.executable, "-m", "cli", "bench", "runtime", "--quick", "--shape", "Line"]
        + ["--json", str(out)],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=240,
    )
    assert run.returncode == 0, run.stderr
    rows = json.loads(out.read_text())
    names = [row["name"] for row in rows]
    assert names[:2] == ["velocity, one point"] * 2
    assert "whole fit (Table III + region), one LASA shape" in names
    for row in rows:
        assert row["ours_s"] > 0 and row["baseline_s"] > 0
        assert row["ratio"] == row["baseline_s"] / row["ours_s"]
    assert "whole fit" in run.stdout and "Traceback" not in run.stderr
