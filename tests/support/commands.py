"""A command run as a user runs it, on a bus of its own, and the one-clear-line check of
bad input (exit 2, one line, no traceback)."""

from __future__ import annotations

import subprocess
import sys

from shared.launch.environment import REPO, child_env
from shared.launch.ports import free_endpoint


def run(args: list[str]) -> subprocess.CompletedProcess[str]:
    env = child_env(free_endpoint(), isolated=True)
    return subprocess.run(
        [sys.executable, *args], env=env, cwd=REPO, capture_output=True, text=True, timeout=60
    )


def assert_one_clear_line(result: subprocess.CompletedProcess[str], *expected: str) -> None:
    assert result.returncode == 2, result.stderr
    lines = [line for line in (result.stdout + result.stderr).splitlines() if line.strip()]
    assert len(lines) == 1, lines
    assert "Traceback" not in lines[0]
    for text in expected:
        assert text in lines[0], lines[0]
