"""Our pinocchio kinematics against PyBullet's on the same URDF and posture."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from shared.robots import Kinematics, get_robot, robot_names
from shared.sim.pybullet_body import loaded


def pybullet_fk_jacobian(spec, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    with loaded(spec) as b:
        client, body = b.client, b.body
        by_joint = {name: info[0] for name, info in b.infos.items()}
        for name, value in [*zip(spec.joint_names, q, strict=True), *spec.fixed_joints.items()]:
            p.resetJointState(body, by_joint[name], value, physicsClientId=client)
        movable = sorted(info[0] for info in b.infos.values() if info[2] != p.JOINT_FIXED)
        q_all = [p.getJointState(body, j, physicsClientId=client)[0] for j in movable]
        ee = b.links[spec.ee_link]
        state = p.getLinkState(body, ee, computeForwardKinematics=True, physicsClientId=client)
        zeros = [0.0] * len(q_all)
        J, _ = p.calculateJacobian(body, ee, [0, 0, 0], q_all, zeros, zeros, physicsClientId=client)
        columns = [movable.index(by_joint[name]) for name in spec.joint_names]
        # PyBullet gives J in its base frame, which is the root link's inertial frame.
        _, base_orientation = p.getBasePositionAndOrientation(body, physicsClientId=client)
        R = np.array(p.getMatrixFromQuaternion(base_orientation)).reshape(3, 3)
        return np.array(state[4]), R @ np.array(J)[:, columns]


@pytest.mark.parametrize("name", robot_names())
def test_fk_and_jacobian_match_pybullet(name: str) -> None:
    spec = get_robot(name)
    kinematics = Kinematics(spec)
    rng = np.random.default_rng(0)
    lower = np.array([j.lower for j in spec.joints])
    upper = np.array([j.upper for j in spec.joints])
    for _ in range(3):
        q = rng.uniform(lower, upper)
        position, J = kinematics.fk_jacobian(q)
        expected_position, expected_J = pybullet_fk_jacobian(spec, q)
        np.testing.assert_allclose(position, expected_position, atol=1e-6)
        np.testing.assert_allclose(J, expected_J, atol=1e-6)


def test_unknown_robot_names_the_known_ones() -> None:
    with pytest.raises(ValueError, match="known robots: .*kuka_iiwa"):
        get_robot("r2d2")
