"""The viewer in a real browser: the simulator and the viewer on a real bus, headless
Chromium screenshots of the viewer's page.

The robot is drawn (pixels differ from the empty scene's where the robot stands), the
scene fills in when the robot appears after the viewer, and the picture changes when
the robot moves (a displacement through the simulator).
"""

from __future__ import annotations

import os
import re
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from shared.bus.messages import Perturbation
from shared.bus.session import Bus
from shared.launch.supervisor import Supervisor
from shared.robots.catalogue import get_robot
from shared.viewer.browser import find_chromium, screenshot
from tests.support.recordings import record_joint_states

SIZE = (960, 640)
# Where the arm stands in the default view (fractions of width and height); the status
# panel, whose text changes too, lies above and to the left of it.
ROBOT_BOX = (0.35, 0.24, 0.65, 0.56)


def wait_for(predicate, timeout_s: float, what: str, procs: Supervisor, name: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f"{what} within {timeout_s:.0f} s; {name} log:\n{procs.log(name)}")
        time.sleep(0.1)


def changed_fraction(a: Path, b: Path, box=ROBOT_BOX) -> float:
    """Share of the pixels in `box` whose colour differs noticeably between two shots."""
    A = np.asarray(Image.open(a).convert("RGB"), dtype=int)
    B = np.asarray(Image.open(b).convert("RGB"), dtype=int)
    h, w = A.shape[:2]
    x0, y0, x1, y1 = int(box[0] * w), int(box[1] * h), int(box[2] * w), int(box[3] * h)
    diff = np.abs(A[y0:y1, x0:x1] - B[y0:y1, x0:x1]).sum(axis=2)
    return float((diff > 40).mean())


@pytest.fixture(scope="module", autouse=True)
def chromium() -> None:
    if find_chromium() is None:
        pytest.fail("no chromium on PATH: `apt-get install chromium` (`make test` installs it)")


def test_robot_drawn_and_moving_in_chromium(
    procs: Supervisor, env: dict[str, str], bus: Bus, hub: None, tmp_path: Path
) -> None:
    viewer = procs.spawn(["-m", "shared.cli", "viewer", "--rate", "20"], env, "viewer")
    url: list[str] = []

    def url_printed() -> bool:
        url[:] = re.findall(r"^(http://127\.0\.0\.1:\d+/static/)$", procs.log("viewer"), re.M)
        return bool(url)

    wait_for(url_printed, 30, "the viewer printed no URL", procs, "viewer")
    server_pid = int(re.search(r"meshcat server pid (\d+)", procs.log("viewer")).group(1))

    empty = screenshot(url[0], tmp_path / "empty.png", size=SIZE)

    procs.spawn(["-m", "shared.cli", "simulator", "--robot", "kuka_iiwa"], env, "simulator")
    wait_for(
        lambda: "first robot drawn" in procs.log("viewer"),
        30,
        "the robot was not drawn",
        procs,
        "viewer",
    )
    time.sleep(0.5)  # a few frames
    drawn = screenshot(url[0], tmp_path / "drawn.png", size=SIZE)
    assert changed_fraction(empty, drawn) > 0.05, "no robot where it stands"

    push = bus.publisher(bus.keys.perturbation("kuka_iiwa"))
    push.put(
        Perturbation(
            header=push.header(),
            kind="displace",
            joint_names=["lbr_iiwa_joint_1", "lbr_iiwa_joint_2"],
            joint_offsets=[1.2, 0.5],
        )
    )
    time.sleep(1.0)  # the simulator applies it; the viewer draws it at 20 Hz
    moved = screenshot(url[0], tmp_path / "moved.png", size=SIZE)
    assert changed_fraction(drawn, moved) > 0.03, "the picture did not change as the arm moved"

    assert viewer.stop() < 5 and viewer.returncode == 0, procs.log("viewer")
    with pytest.raises(ProcessLookupError):
        os.kill(server_pid, 0)  # the viewer stopped its Meshcat server
    assert "Traceback" not in procs.log("viewer")


def test_viewer_refuses_bad_flags(procs: Supervisor, env: dict[str, str], tmp_path: Path) -> None:
    (tmp_path / "bad.json").write_text("not a model")
    (tmp_path / "bad.csv").write_text("demo,t,x1\n")
    for args, message in (
        (["--rate", "50"], "argument --rate: must be a finite number >= 10 and <= 30, got '50'"),
        (["--log", str(tmp_path / "none.mcap")], "no such file"),
        (["--model-file", str(tmp_path / "none.json")], "no such file"),
        (["--model-file", str(tmp_path / "bad.json")], "not JSON"),
        (["--demos", str(tmp_path / "bad.csv")], "bad.csv: no samples"),
    ):
        name = f"bad{len(procs.running)}"
        proc = procs.spawn(["-m", "shared.cli", "viewer", *args], env, name)
        assert proc.wait(30) == 2
        log = procs.log(name)
        assert message in log and "Traceback" not in log


def test_viewer_plays_a_recording(procs: Supervisor, env: dict[str, str], tmp_path: Path) -> None:
    """`--log REC.mcap`: the robot of a recording is drawn and shot, no bus needed."""
    spec = get_robot("kuka_iiwa")
    positions = [[spec.home[0] + i * 0.01, *spec.home[1:]] for i in range(100)]  # 2 s, 50 Hz
    path = record_joint_states(
        tmp_path / "run.mcap", "kuka_iiwa", list(spec.joint_names), positions, 20_000_000
    )
    shot = tmp_path / "replay.png"
    args = ["--log", str(path), "--screenshot", str(shot), "--screenshot-delay", "0.5"]
    proc = procs.spawn(["-m", "shared.cli", "viewer", *args], env, "replay")
    assert proc.wait(90) == 0, procs.log("replay")
    log = procs.log("replay")
    assert "first robot drawn" in log and "Traceback" not in log
    assert Image.open(shot).size == SIZE
