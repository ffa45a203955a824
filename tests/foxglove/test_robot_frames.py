"""The recording's frames are where PyBullet has the links: the same URDF, posed by the
kinematics (pinocchio) from the joint state alone, at random postures within the limits."""

from __future__ import annotations

import json

import jsonschema_rs
import numpy as np
import pybullet as p
import pytest
from scipy.spatial.transform import Rotation

from shared.bus.messages import Header
from shared.foxglove.messages import FrameTransforms
from shared.foxglove.schemas_files import official_schema
from shared.foxglove.sim_feed import SimFeed
from shared.robots.catalogue import get_robot
from shared.sim.scene import scene_objects
from shared.sim.world import World

ARMS = {"katana": "katana_brick", "hoap3": "hoap3_box", "icub": "icub_pingpong"}


def _matrix(t) -> np.ndarray:
    T = np.eye(4)
    r, x = t.rotation, t.translation
    T[:3, :3] = Rotation.from_quat([r.x, r.y, r.z, r.w]).as_matrix()
    T[:3, 3] = [x.x, x.y, x.z]
    return T


@pytest.mark.parametrize("robot", ARMS)
def test_every_link_frame_agrees_with_pybullet(robot):
    spec = get_robot(robot)
    with World([spec], None, scene_objects(ARMS[robot], None, [spec], 0.0), 0.0) as world:
        feed = SimFeed(world)
        sim = world.robots[robot]
        lower = np.array([j.lower for j in spec.joints])
        upper = np.array([j.upper for j in spec.joints])
        rng = np.random.default_rng(7)
        worst_m, worst_rad = 0.0, 0.0
        for _ in range(5):
            for i, q in zip(sim.indices, rng.uniform(lower, upper), strict=True):
                p.resetJointState(sim.body, i, q, 0.0, physicsClientId=world.client)
            payload = feed.transforms(Header(stamp_ns=1))
            frames = FrameTransforms.model_validate_json(payload)
            by_child = {t.child_frame_id: t for t in frames.transforms}
            base = _matrix(by_child[f"{robot}/base"])
            for link in sim.link_names:
                index = sim.link_index(link)
                if index == -1:  # PyBullet's base pose is its centre of mass, not the frame
                    continue
                T = base @ _matrix(by_child[f"{robot}/{link}"])
                pose = sim.link_pose(index)
                worst_m = max(worst_m, float(np.linalg.norm(T[:3, 3] - pose.position)))
                R = Rotation.from_quat(pose.orientation).as_matrix()
                worst_rad = max(worst_rad, Rotation.from_matrix(R.T @ T[:3, :3]).magnitude())
            for name in world.objects:  # objects sit in their frames too
                pose = world.object_pose(name)
                assert _matrix(by_child[f"objects/{name}"])[:3, 3] == pytest.approx(pose.position)
        assert worst_m < 1e-6 and worst_rad < 1e-6, (worst_m, worst_rad)
        schema = jsonschema_rs.validator_for(
            json.loads(official_schema("foxglove.FrameTransforms"))
        )
        schema.validate(json.loads(payload))


@pytest.mark.parametrize("robot", ARMS)
def test_the_geometry_and_joint_states_validate_as_foxglove_messages(robot):
    spec = get_robot(robot)
    with World([spec], None, scene_objects(ARMS[robot], None, [spec], 0.0), 0.0) as world:
        feed = SimFeed(world)
        header = Header(stamp_ns=2_000_000_001)
        for name, message in (
            ("SceneUpdate", feed.visuals(robot, header)),
            ("SceneUpdate", feed.objects(header)),
            ("JointStates", feed.joint_states(robot, header)),
        ):
            wire = json.loads(message.model_dump_json())
            schema = json.loads(official_schema(f"foxglove.{name}"))
            jsonschema_rs.validator_for(schema).validate(wire)
        visuals = feed.visuals(robot, header)
        assert all(
            m.media_type == "model/stl" and m.data for e in visuals.entities for m in e.models
        )
        assert len(feed.objects(header).entities) == len(world.objects)


def _rss_kib() -> int:
    with open("/proc/self/status") as status:
        return int(next(line for line in status if line.startswith("VmRSS:")).split()[1])


def test_the_frames_of_many_ticks_do_not_grow_the_process():
    """The simulator builds these every tick: pinocchio's matrix-to-quaternion once leaked
    about 80 bytes a call, 1.4 KB a KATANA tick, 250 MB an hour at 50 Hz."""
    spec = get_robot("katana")
    with World([spec], None, scene_objects("katana_brick", None, [spec], 0.0), 0.0) as world:
        feed = SimFeed(world)
        header = Header(stamp_ns=1)
        for _ in range(1_000):  # allocator warm-up
            feed.transforms(header)
        before = _rss_kib()
        for _ in range(8_000):  # 160 s at 50 Hz; the leak grew 10.6 MiB here
            feed.transforms(header)
        grown = _rss_kib() - before
    assert grown < 2_048, f"{grown} KiB grown over 8,000 ticks"
