"""The kinematics bench runs and writes its figures (no timing is asserted)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from shared.launch.environment import REPO


def test_bench_kinematics_quick_writes_json(tmp_path: Path) -> None:
    out = tmp_path / "kin.json"
    subprocess.run(
        [sys.executable, "-m", "shared.cli", "bench", "kinematics", "--quick", "--robots", "katana",
         "--json", str(out)],
        cwd=REPO, check=True, capture_output=True,
    )  # fmt: skip
    rows = json.loads(out.read_text())["rows"]
    assert [r["robot"] for r in rows] == ["katana"]
    assert rows[0]["fk_jacobian_s"] > 0 and rows[0]["pybullet_s"] > 0
