"""Start-up bad input of `attractor controller`: one clear line, exit code 2, no traceback."""

from __future__ import annotations

import subprocess
import sys

from shared.launch.environment import REPO, child_env
from shared.launch.ports import free_endpoint


def assert_start_up_error(args: list[str], expected: str) -> None:
    """`attractor controller ARGS` exits 2 with one ERROR line that contains `expected`."""
    run = subprocess.run(
        [sys.executable, "-m", "shared.cli", "controller", *args],
        cwd=REPO,
        env=child_env(free_endpoint(), isolated=True),
        capture_output=True,
        text=True,
        timeout=60,
    )
    out = run.stdout + run.stderr
    assert run.returncode == 2, f"{expected}: exit {run.returncode}\n{out}"
    errors = [line for line in out.splitlines() if " ERROR " in line]
    assert len(errors) == 1 and expected in errors[0], out
    assert "Traceback" not in out
