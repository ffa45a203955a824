"""`fk_jacobian_batch` gives each robot the bits `fk_jacobian` gives it alone."""

from __future__ import annotations

import dataclasses

import numpy as np

from shared.robots import Kinematics, get_robot
from shared.robots.ik import JointLimits
from shared.robots.kinematics import fk_jacobian_batch


def test_a_mixed_batch_equals_robot_by_robot() -> None:
    """Two kinds interleaved (two layouts), each robot on its own base, as the controller
    service builds them; and a batch of one."""
    rng = np.random.default_rng(0)
    kinematics, Q = [], []
    for i in range(12):
        spec = get_robot("icub" if i % 3 else "katana")
        x, y, z = spec.base_position
        spec = dataclasses.replace(spec, base_position=(x, y + 1.5 * i, z))
        limits = JointLimits.of(spec)
        kinematics.append(Kinematics(spec))
        Q.append(rng.uniform(limits.lower, limits.upper))
    for robots in (slice(None), slice(0, 1)):
        X, J = fk_jacobian_batch(kinematics[robots], Q[robots])
        assert X.shape == (len(J), 3)
        for k, q, x, J_row in zip(kinematics[robots], Q[robots], X, J, strict=True):
            x_alone, J_alone = k.fk_jacobian(q)
            assert np.array_equal(x, x_alone) and np.array_equal(J_row, J_alone)
