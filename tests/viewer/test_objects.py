"""The simulator's scene description in the viewer: shapes, their Meshcat drawing on a
real server, and robots standing where the scene says."""

from __future__ import annotations

import numpy as np
import pytest

from shared.bus.messages import (
    Header,
    JointState,
    ObjectPose,
    Pose,
    Quaternion,
    SceneDescription,
    SceneRobot,
    SceneShape,
    Vector3,
)
from shared.robots.catalogue import get_robot
from shared.viewer.objects import object_shapes, robot_bases
from shared.viewer.painter import Painter
from shared.viewer.scene import MeshcatScene
from shared.viewer.world import WorldState, merged_scene
from tests.viewer.test_painter import draw_until, scene  # noqa: F401

H = Header(stamp_ns=1, frame_id="world")
TURN_Z = Quaternion(z=np.sin(np.pi / 4), w=np.cos(np.pi / 4))  # a quarter turn about z


def description(**brick) -> SceneDescription:
    return SceneDescription(
        header=H,
        robots=[SceneRobot(name="kuka_iiwa", kind="kuka_iiwa", base=Pose(position=Vector3(y=1.5)))],
        objects=[
            SceneShape(
                name="brick",
                shape="box",
                size=[0.04, 0.02, 0.03],
                pose=Pose(position=Vector3(x=0.3, z=0.015), orientation=TURN_Z),
                colour=[0.8, 0.6, 0.3, 1.0],
                **brick,
            ),
            SceneShape(
                name="ball", shape="sphere", size=[0.02], pose=Pose(), colour=[1, 0, 0, 0.5]
            ),
            SceneShape(name="can", shape="cylinder", size=[0.03, 0.1], pose=Pose()),
        ],
    )


def test_shapes_carry_sizes_colours_and_poses():
    brick, ball, can = object_shapes(description())
    assert brick.geometry.lengths == [0.04, 0.02, 0.03]
    assert brick.color == 0xCC994C and brick.opacity == 1.0
    assert np.allclose(brick.pose[:3, 3], [0.3, 0.0, 0.015])
    assert np.allclose(brick.pose[:3, 0], [0.0, 1.0, 0.0], atol=1e-12)  # x turned onto y
    assert ball.geometry.radius == 0.02 and ball.color == 0xFF0000 and ball.opacity == 0.5
    # Meshcat's cylinder stands along y: the offset puts its axis on the object's z.
    assert (can.geometry.radiusTop, can.geometry.height) == (0.03, 0.1)
    assert np.allclose(can.offset[:3, :3] @ [0, 1, 0], [0, 0, 1])
    assert np.allclose(robot_bases(description())["kuka_iiwa"][:3, 3], [0, 1.5, 0])
    assert robot_bases(None) == {}


def test_state_rate_object_poses_win_over_the_description():
    moved = ObjectPose(header=H, pose=Pose(position=Vector3(x=0.5, y=0.1, z=0.2)))
    brick = object_shapes(description(), {"brick": moved})[0]
    assert np.allclose(brick.pose[:3, 3], [0.5, 0.1, 0.2])
    assert np.allclose(brick.pose[:3, :3], np.eye(3))


def test_objects_are_drawn_once_then_only_moved(scene: MeshcatScene):  # noqa: F811
    shapes = object_shapes(description())
    assert scene.set_objects(shapes) == 6  # geometry and pose of each
    assert scene.objects == ["ball", "brick", "can"]
    assert scene.set_objects(shapes) == 0  # nothing changed, nothing sent
    moved = ObjectPose(header=H, pose=Pose(position=Vector3(x=0.5)))
    assert scene.set_objects(object_shapes(description(), {"ball": moved})) == 1
    assert scene.set_objects(shapes[:1]) == 2  # the ball (back) and the can go
    assert scene.objects == ["brick"]
    with pytest.raises(ValueError):  # what Meshcat would be asked for must be valid
        description(mass=-1.0)


def test_robot_stands_where_the_scene_says(scene: MeshcatScene):  # noqa: F811
    spec = get_robot("kuka_iiwa")
    world = WorldState()
    painter = Painter(scene, get_robot, None)
    try:
        state = JointState(header=H, names=list(spec.joint_names), position=[0.0] * spec.dof)
        world.update("robots/kuka_iiwa/joint_state", state)
        world.update("sim/scene", description())
        draw_until(painter, world, lambda: scene.has_robot("kuka_iiwa"))
        painter.draw(world.snapshot())
        model = painter._robots["kuka_iiwa"]
        assert np.allclose(model.base[:3, 3], [0.0, 1.5, 0.0])
        assert scene.objects == ["ball", "brick", "can"]
    finally:
        painter.close()


def test_two_simulators_scenes_are_merged_and_a_restart_replaces_its_own():
    world = WorldState()
    world.update("sim/scene", description())
    other = SceneDescription(
        header=Header(stamp_ns=2),
        robots=[SceneRobot(name="icub", kind="icub", base=Pose())],
        objects=[SceneShape(name="ball", shape="sphere", size=[0.5], pose=Pose())],
    )
    world.update("sim/scene", other)
    merged = world.snapshot().scene
    assert [r.name for r in merged.robots] == ["kuka_iiwa", "icub"]
    assert [o.name for o in merged.objects] == ["brick", "ball", "can"]  # the first ball
    assert merged.header.stamp_ns == 2
    # The iiwa's simulator restarted without objects: its brick and can are gone.
    world.update("sim/scene", description().model_copy(update={"objects": []}))
    assert [o.name for o in world.snapshot().scene.objects] == ["ball"]
    assert world.snapshot().scene.objects[0].size == [0.5]
    assert merged_scene([]) is None
