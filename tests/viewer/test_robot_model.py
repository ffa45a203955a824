"""Robot geometry from URDFs: every catalogue arm loads, links sit where PyBullet puts them,
a mesh that cannot load is a box."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pybullet as p
import pytest

from shared.robots.catalogue import JointSpec, RobotSpec, get_robot, robot_names
from shared.robots.kinematics import Kinematics
from shared.sim.pybullet_body import loaded
from shared.viewer.robot_model import MAX_FACES_PER_MESH, RobotModel, resolve_mesh_path


@pytest.mark.parametrize("name", robot_names())
def test_catalogue_robot_loads_every_mesh(name: str) -> None:
    model = RobotModel(get_robot(name))
    assert model.failed_meshes == []
    assert model.parts and all(len(p.faces) > 0 for p in model.parts)
    assert not any(p.fallback for p in model.parts)
    # Simplified when larger (the decimation lands within a few per cent of its target).
    assert all(len(p.faces) <= 1.1 * MAX_FACES_PER_MESH for p in model.parts)


@pytest.mark.parametrize("name", robot_names())
def test_every_link_is_where_pybullet_puts_it(name: str) -> None:
    spec = get_robot(name)
    model = RobotModel(spec)
    rng = np.random.default_rng(0)
    q = np.array([rng.uniform(j.lower, j.upper) for j in spec.joints])
    poses = model.link_poses(dict(zip(spec.joint_names, q, strict=True)))
    with loaded(spec) as b:
        by_joint = {joint: info[0] for joint, info in b.infos.items()}
        for joint, value in [*zip(spec.joint_names, q, strict=True), *spec.fixed_joints.items()]:
            p.resetJointState(b.body, by_joint[joint], value, physicsClientId=b.client)
        compared = 0
        for link, T in poses.items():
            if link not in b.links:  # the root: PyBullet's base, placed by the spec
                continue
            state = p.getLinkState(
                b.body, b.links[link], computeForwardKinematics=True, physicsClientId=b.client
            )
            np.testing.assert_allclose(T[:3, 3], state[4], atol=1e-6, err_msg=link)
            R = np.array(p.getMatrixFromQuaternion(state[5])).reshape(3, 3)
            np.testing.assert_allclose(T[:3, :3], R, atol=1e-6, err_msg=link)
            compared += 1
    assert compared >= spec.dof
    np.testing.assert_allclose(model.ee_position(), Kinematics(spec).fk(q), atol=1e-9)


def test_base_pose_and_placement_by_end_effector() -> None:
    spec = get_robot("kuka_iiwa")
    model = RobotModel(spec)
    q = dict(zip(spec.joint_names, spec.home, strict=True))
    before = model.link_poses(q)
    measured = model.ee_position() + np.array([0.0, 1.5, 0.0])  # placed 1.5 m along y
    assert model.place_by_end_effector(measured)
    after = model.link_poses(q)
    for link in before:
        np.testing.assert_allclose(after[link][:3, 3] - before[link][:3, 3], [0, 1.5, 0], atol=1e-9)
    assert not model.place_by_end_effector(measured)  # already there


def test_package_paths_resolve_without_ros(tmp_path: Path) -> None:
    (tmp_path / "pkg" / "meshes").mkdir(parents=True)
    (tmp_path / "pkg" / "meshes" / "a.stl").write_bytes(b"")
    urdf = tmp_path / "pkg" / "urdf" / "robot.urdf"
    urdf.parent.mkdir()
    assert resolve_mesh_path("package://pkg/meshes/a.stl", urdf) == tmp_path / "pkg/meshes/a.stl"
    assert resolve_mesh_path("package://meshes/a.stl", urdf) == tmp_path / "pkg/meshes/a.stl"
    assert resolve_mesh_path("package://pkg/meshes/none.stl", urdf) is None


BROKEN_URDF = """<?xml version="1.0"?>
<robot name="broken">
  <link name="base">
    <visual><geometry><box size="0.2 0.2 0.1"/></geometry></visual>
  </link>
  <link name="arm">
    <visual><geometry><mesh filename="package://nowhere/arm.stl"/></geometry></visual>
  </link>
  <link name="tip">
    <visual><geometry><mesh filename="garbage.stl"/></geometry></visual>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="arm"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
  <joint name="j2" type="fixed">
    <parent link="arm"/><child link="tip"/><origin xyz="0 0 0.5"/>
  </joint>
</robot>
"""


def test_mesh_that_cannot_load_becomes_a_box_with_one_warning(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    urdf = tmp_path / "broken.urdf"
    urdf.write_text(BROKEN_URDF)
    (tmp_path / "garbage.stl").write_bytes(b"this is not an STL file")
    spec = RobotSpec(
        name="broken",
        urdf=urdf,
        joints=(JointSpec("j1", -1, 1, 1, 1),),
        ee_link="tip",
        home=(0.0,),
    )
    with caplog.at_level(logging.WARNING, logger="shared.viewer.robot_model"):
        model = RobotModel(spec)
    warnings = [r.getMessage() for r in caplog.records if r.levelno == logging.WARNING]
    assert len(warnings) == 2  # one per mesh that would not load
    assert "package://nowhere/arm.stl" in warnings[0] and "box" in warnings[0]
    assert "garbage.stl" in warnings[1]
    fallback = {p.link: p for p in model.parts if p.fallback}
    assert set(fallback) == {"arm", "tip"}
    # The arm's box spans its origin and its child joint 0.5 m up.
    extent = fallback["arm"].vertices.max(axis=0) - fallback["arm"].vertices.min(axis=0)
    np.testing.assert_allclose(extent, [0.04, 0.04, 0.5], atol=1e-6)
    poses = model.link_poses({"j1": 0.3})
    np.testing.assert_allclose(poses["tip"][:3, 3], [0, 0, 0.6], atol=1e-9)
