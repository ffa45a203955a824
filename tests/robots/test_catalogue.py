"""Every catalogue robot loads in PyBullet and pinocchio with the DOF and limits it states."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pybullet as p
import pytest

from shared.launch.environment import REPO
from shared.robots import Kinematics, get_robot, robot_names
from shared.robots.catalogue import CATALOGUE, RobotEntry, build_spec
from shared.robots.urdf_limits import URDFError, read_joints
from shared.sim.pybullet_body import loaded


@pytest.mark.parametrize("name", robot_names())
def test_robot_loads_in_pybullet_with_the_catalogue_limits(name: str) -> None:
    spec = get_robot(name)
    with loaded(spec) as body:
        infos, links = body.infos, body.links
    assert spec.ee_link in links
    in_urdf = read_joints(spec.urdf)
    for joint in spec.joints:
        info = infos[joint.name]
        assert info[2] == p.JOINT_REVOLUTE
        assert (info[8], info[9]) == pytest.approx((joint.lower, joint.upper))
        # Velocity and effort are the URDF's unless an override says why they differ.
        entry = CATALOGUE[name]
        assert joint.effort == pytest.approx(entry.effort_override.get(joint.name) or info[10])
        assert joint.lower < joint.upper and joint.velocity > 0
        assert joint.velocity == pytest.approx(
            entry.velocity_override.get(joint.name) or in_urdf[joint.name].velocity
        )
    home = np.array(spec.home)
    assert np.all((home >= spec_lower(spec)) & (home <= spec_upper(spec)))


def spec_lower(spec) -> np.ndarray:
    return np.array([j.lower for j in spec.joints])


def spec_upper(spec) -> np.ndarray:
    return np.array([j.upper for j in spec.joints])


@pytest.mark.parametrize("name", robot_names())
def test_robot_loads_in_pinocchio_with_the_catalogue_dof_and_limits(name: str) -> None:
    spec = get_robot(name)
    kinematics = Kinematics(spec)
    assert kinematics.model.nq == spec.dof
    order = kinematics._q_index
    np.testing.assert_allclose(kinematics.model.lowerPositionLimit[order], spec_lower(spec))
    np.testing.assert_allclose(kinematics.model.upperPositionLimit[order], spec_upper(spec))


def test_the_papers_arms_have_the_papers_joint_counts() -> None:
    assert get_robot("icub").dof == 7
    assert get_robot("hoap3").dof == 4
    katana = get_robot("katana")
    assert katana.dof == 5  # + the gripper, held: 6 as the paper counts them
    assert "katana_r_finger_joint" in katana.fixed_joints


def test_a_urdf_that_does_not_load_is_one_clear_error(tmp_path: Path) -> None:
    broken = tmp_path / "broken.urdf"
    broken.write_text("<robot name='x'><link name='a'/><joint name='j' type='revolute'>")
    entry = RobotEntry(urdf=lambda: broken, joints=("j",), ee_link="a", home=(0.0,), source="")
    with pytest.raises(URDFError, match="broken.urdf: cannot read the URDF"):
        build_spec("broken", entry)
    # Well-formed XML that pinocchio refuses (a joint whose child link is missing).
    bad = tmp_path / "bad.urdf"
    bad.write_text(
        "<robot name='x'><link name='a'/><joint name='j' type='revolute'><parent link='a'/>"
        "<child link='nowhere'/><axis xyz='0 0 1'/>"
        "<limit lower='-1' upper='1' velocity='1' effort='1'/></joint></robot>"
    )
    spec = build_spec(
        "bad", RobotEntry(urdf=lambda: bad, joints=("j",), ee_link="a", home=(0.0,), source="")
    )
    with pytest.raises(URDFError, match="pinocchio cannot load") as info:
        Kinematics(spec)
    assert "\n" not in str(info.value)


def test_cli_prints_the_table_and_writes_the_json(tmp_path: Path) -> None:
    out = tmp_path / "robots.json"
    result = subprocess.run(
        [sys.executable, "-m", "shared.cli", "robots", "--json", str(out)],
        cwd=REPO,
        capture_output=True,
        text=True,
        check=True,
    )
    for name in ("katana", "hoap3", "icub"):
        assert f"{name}:" in result.stdout
    entries = json.loads(out.read_text())
    assert [e["name"] for e in entries] == robot_names()
    katana = next(e for e in entries if e["name"] == "katana")
    assert set(katana) == {"name", "dof", "joints", "ee_link", "urdf", "source"}
    assert set(katana["joints"][0]) == {"name", "lower", "upper", "velocity", "effort"}
    assert "uos/katana_driver" in katana["source"]


def test_cli_unknown_robot_names_the_known_ones() -> None:
    result = subprocess.run(
        [sys.executable, "-m", "shared.cli", "robots", "--robot", "r2d2"],
        cwd=REPO,
        capture_output=True,
        text=True,
    )
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        "attractor robots: error: argument --robot: unknown robot 'r2d2'; known robots: "
        + ", ".join(robot_names())
        + " (see attractor robots --help)"
    ]
