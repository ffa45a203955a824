"""Playing a joint path on PyBullet (the simulator's world, no bus): the end effector stays
on the Cartesian path; the move to a path's start respects the joints' speeds."""

from __future__ import annotations

import numpy as np
import pybullet as p

from shared.robots import Kinematics, get_robot
from shared.robots.demo_paths import PathNoise
from shared.robots.reach import joint_path
from shared.robots.tasks import get_task
from shared.sim.world import World
from shared.teach.follow import MOVE_SPEED_FRACTION, PathPlayer, move_to
from shared.teach.paths import resample


def test_the_played_path_stays_within_half_a_millimetre() -> None:
    task = get_task("hoap3_box")
    spec = get_robot(task.robot)
    demo = task.demonstrations(n_demos=1, noise=PathNoise(sample=0.0))[0]
    t, x = resample(demo, 0.02)
    Q = joint_path(Kinematics(spec), x)
    player = PathPlayer(t, Q, 0.02, np.array([j.velocity for j in spec.joints]))
    with World([spec]) as world:
        robot = world.robots[spec.name]
        for index, q in zip(robot.indices, Q[0], strict=True):
            p.resetJointState(robot.body, index, q, 0.0, physicsClientId=world.client)
        distances = []
        while (now := world.time_ns / 1e9) < t[-1]:
            q, _ = world.joint_state(spec.name)
            ee = np.array(world.ee_pose(spec.name).position)
            reference = np.array([np.interp(now, t, column) for column in x.T])
            distances.append(np.linalg.norm(ee - reference))
            world.command(spec.name, player.command(now, q))
            world.advance()
    assert max(distances) < 0.5e-3


def test_move_to_a_start_peaks_at_half_the_speed_limits() -> None:
    v_max = np.array([1.0, 2.0, 0.5])
    q0, q1 = np.zeros(3), np.array([1.0, -0.5, 0.8])
    path = move_to(q0, q1, 0.02, v_max)
    np.testing.assert_allclose(path[[0, -1]], [q0, q1])
    speeds = np.abs(np.diff(path, axis=0)) / 0.02
    assert np.all(speeds.max(axis=0) <= MOVE_SPEED_FRACTION * v_max * 1.01)
