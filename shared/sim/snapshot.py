"""The bus messages describing the world at one instant, stamped as the caller says."""

from __future__ import annotations

from shared.bus.messages import (
    EndEffectorPose,
    Header,
    JointState,
    ObjectPose,
    Pose,
    Quaternion,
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
