"""Bad input to the services: one clear line on stderr, exit code 2, no traceback."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from bench.harness.procs import REPO, bus_env, free_port

BROKEN_ROBOT = """
import sys
from pathlib import Path
from shared.robots import catalogue
entry = catalogue.CATALOGUE["kuka_iiwa"]
catalogue.CATALOGUE["broken"] = catalogue.RobotEntry(
    urdf=lambda: Path(sys.argv[1]), joints=entry.joints, ee_link=entry.ee_link,
    home=entry.home, source="a test's broken copy")
from services.simulator.main import main
sys.exit(main(["--robot", "broken"]))
"""


def run(args: list[str]) -> subprocess.CompletedProcess[str]:
    env = bus_env(f"tcp/127.0.0.1:{free_port()}")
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


def test_unknown_robot_names_the_known_ones():
    result = run(["-m", "cli", "simulator", "--robot", "kuka_iiwa,r2d2"])
    assert_one_clear_line(result, "unknown robot 'r2d2'", "known robots:", "kuka_iiwa", "panda")


def test_unknown_task_names_the_known_ones():
    result = run(["-m", "cli", "simulator", "--task", "juggling"])
    assert_one_clear_line(result, "unknown task 'juggling'; known tasks:", "katana_brick")


@pytest.mark.parametrize(
    "text, message",
    [
        ("objects:\n  - {name: ball, shape: sphere, size: [0.02]}\n", "missing position"),
        ("things: []\n", "missing field 'objects'"),
        ("objects: [\n", "not valid yaml"),
    ],
)
def test_a_bad_scene_file_is_one_line(tmp_path: Path, text: str, message: str):
    scene = tmp_path / "scene.yaml"
    scene.write_text(text)
    result = run(["-m", "cli", "simulator", "--scene", str(scene)])
    assert_one_clear_line(result, str(scene), message)


def test_a_urdf_that_does_not_load_is_one_line(tmp_path: Path):
    # Valid XML with every joint the catalogue names, which PyBullet still refuses.
    source = Path(__import__("pybullet_data").getDataPath()) / "kuka_iiwa/model.urdf"
    broken = tmp_path / "broken.urdf"
    broken.write_text(source.read_text().replace('<link name="lbr_iiwa_link_3">', "<link>"))
    result = run(["-c", BROKEN_ROBOT, str(broken)])
    assert_one_clear_line(result, "robot 'broken'", "broken.urdf")
