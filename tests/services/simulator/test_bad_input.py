"""Bad input to the services: one clear line on stderr, exit code 2, no traceback."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.support.commands import assert_one_clear_line, run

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


def test_unknown_robot_names_the_known_ones():
    result = run(["-m", "shared.cli", "simulator", "--robot", "kuka_iiwa,r2d2"])
    assert_one_clear_line(result, "unknown robot 'r2d2'", "known robots:", "kuka_iiwa", "panda")


def test_unknown_task_names_the_known_ones():
    result = run(["-m", "shared.cli", "simulator", "--task", "juggling"])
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
    result = run(["-m", "shared.cli", "simulator", "--scene", str(scene)])
    assert_one_clear_line(result, str(scene), message)


def test_a_urdf_that_does_not_load_is_one_line(tmp_path: Path):
    # Valid XML with every joint the catalogue names, which PyBullet still refuses.
    source = Path(__import__("pybullet_data").getDataPath()) / "kuka_iiwa/model.urdf"
    broken = tmp_path / "broken.urdf"
    broken.write_text(source.read_text().replace('<link name="lbr_iiwa_link_3">', "<link>"))
    result = run(["-c", BROKEN_ROBOT, str(broken)])
    assert_one_clear_line(result, "robot 'broken'", "broken.urdf")
