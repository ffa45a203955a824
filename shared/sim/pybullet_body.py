"""A catalogue robot loaded alone in a PyBullet DIRECT client: what our kinematics are
checked and benchmarked against (no physics, no bus)."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

import pybullet as p

from shared.robots import RobotSpec


@dataclass
class Body:
    client: int
    body: int
    infos: dict[str, tuple]  # getJointInfo by joint name

    @property
    def links(self) -> dict[str, int]:
        return {info[12].decode(): info[0] for info in self.infos.values()}


@contextmanager
def loaded(spec: RobotSpec) -> Iterator[Body]:
    client = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(
            str(spec.urdf),
            spec.base_position,
            spec.base_orientation,
            useFixedBase=True,
            physicsClientId=client,
        )
        infos = [
            p.getJointInfo(body, j, physicsClientId=client)
            for j in range(p.getNumJoints(body, physicsClientId=client))
        ]
        yield Body(client, body, {info[1].decode(): info for info in infos})
    finally:
        p.disconnect(client)
