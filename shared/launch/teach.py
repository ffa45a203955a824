"""The demo's teaching step: `attractor teach` on the running simulator, then the
demonstrations in the target's frame from its recording (`attractor demos-from-log`).

Both are the robots' own commands, run as processes so that the demo teaches exactly as
a user would; their output goes to the demo's log.
"""

from __future__ import annotations

import logging
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Mapping
from pathlib import Path

from shared.ds.demos import Demonstration, load_demos

log = logging.getLogger("launch.demo")

TIMEOUT_S = 300.0


class TeachError(RuntimeError):
    """Teaching or the extraction failed; the message holds the command's last lines."""


def _run(argv: list[str], env: Mapping[str, str], stop: threading.Event, what: str) -> None:
    log.info("%s: attractor %s", what, " ".join(argv))
    proc = subprocess.Popen(
        [sys.executable, "-m", "shared.cli", *argv],
        env=dict(env),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    deadline = time.monotonic() + TIMEOUT_S
    while True:
        try:
            output, _ = proc.communicate(timeout=0.5)
            break
        except subprocess.TimeoutExpired:
            if stop.is_set() or time.monotonic() > deadline:
                proc.kill()
                proc.communicate()
                raise TeachError(f"{what} stopped (Ctrl-C or {TIMEOUT_S:.0f} s)") from None
    for line in output.splitlines():
        log.info("%s | %s", what, line)
    if proc.returncode != 0 or stop.is_set():
        tail = "\n".join(output.splitlines()[-10:])
        raise TeachError(f"{what} exited with code {proc.returncode}:\n{tail}")


def teach(
    robot: str,
    task: str,
    env: Mapping[str, str],
    stop: threading.Event,
    target: str = "target",
    demos: int | None = None,
) -> list[Demonstration]:
    """The task taught on the simulator that is running on the bus, as demonstrations
    (`demos` of them: default, one per start the task has)."""
    how_many = ["--demos", str(demos)] if demos is not None else []
    with tempfile.TemporaryDirectory(prefix="attractor-teach-") as tmp:
        recording, csv = Path(tmp) / "teach.mcap", Path(tmp) / "demos.csv"
        _run(
            [
                "teach",
                "--task",
                task,
                "--robot",
                robot,
                "--target",
                target,
                "--out",
                str(recording),
                *how_many,
            ],
            env,
            stop,
            "teach",
        )
        _run(
            ["demos-from-log", str(recording), "--robot", robot, "--target-frame", target]
            + ["--out", str(csv)],
            env,
            stop,
            "demos-from-log",
        )
        return load_demos(csv)
