"""The bus messages describing the world at one instant, stamped as the caller says."""

from __future__ import annotations

from shared.bus.messages import (
    EndEffectorPose,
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
from shared.sim.robot import LinkPose
from shared.sim.world import World

WORLD_FRAME = "world"


def as_pose(pose: LinkPose) -> Pose:
    x, y, z = pose.position
    qx, qy, qz, qw = pose.orientation
    return Pose(position=Vector3(x=x, y=y, z=z), orientation=Quaternion(x=qx, y=qy, z=qz, w=qw))


def joint_state(world: World, robot: str, header: Header) -> JointState:
    q, v = world.joint_state(robot)
    return JointState(
        header=header,
        names=list(world.robots[robot].spec.joint_names),
        position=q.tolist(),
        velocity=v.tolist(),
    )


def ee_pose(world: World, robot: str, header: Header) -> EndEffectorPose:
    return EndEffectorPose(header=header, pose=as_pose(world.ee_pose(robot)))


def object_pose(world: World, name: str, header: Header) -> ObjectPose:
    return ObjectPose(header=header, pose=as_pose(world.object_pose(name)))


def scene_description(world: World, header: Header) -> SceneDescription:
    """The robots where they stand and the objects where they are now, with their shapes."""
    robots = [
        SceneRobot(
            name=name,
            kind=robot.spec.name,
            base=as_pose(LinkPose(robot.base_position, robot.spec.base_orientation)),
        )
        for name, robot in world.robots.items()
    ]
    objects = [
        SceneShape(
            name=name,
            shape=spec.shape,
            size=list(spec.size),
            pose=as_pose(world.object_pose(name)),
            colour=list(spec.colour),
            mass=spec.mass,
        )
        for name, spec in world.object_specs.items()
    ]
    return SceneDescription(header=header, robots=robots, objects=objects)
