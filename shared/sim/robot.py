"""One catalogue robot in a PyBullet client: loading, velocity control, state, pushes.

The controlled joints are velocity-controlled (PyBullet's VELOCITY_CONTROL with the
URDF's effort as the force), every other movable joint is held at its `fixed_joints`
value by a position motor. PyBullet does not enforce URDF velocity limits: commands are
clipped to them, and after each physics step a joint that still moves faster (inertial
coupling when every joint reverses at once, a push) is capped, as a drive's velocity
limiter would.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from shared.robots.catalogue import RobotSpec
from shared.robots.urdf_limits import URDFError
from shared.sim.pybullet_quiet import native_output_captured, p

log = logging.getLogger(__name__)

# Holding force of a non-controlled joint whose URDF gives no effort, N m.
DEFAULT_HOLD_FORCE = 1000.0


@dataclass(frozen=True)
class LinkPose:
    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]  # x, y, z, w


class SimRobot:
    """A robot loaded into client `client` at `base_position` (world frame)."""

    def __init__(
        self,
        spec: RobotSpec,
        client: int,
        base_position: tuple[float, float, float] | None = None,
    ) -> None:
        unlimited = [j.name for j in spec.joints if j.velocity <= 0 or j.effort <= 0]
        if unlimited:
            # Zero would mean "cannot move" to the clip and "no force" to the motor.
            raise URDFError(
                f"robot {spec.name!r}: joint {', '.join(unlimited)} has no velocity or effort "
                "limit in the catalogue (the URDF gives none); give one in the catalogue entry"
            )
        self.spec = spec
        self.client = client
        self.base_position = tuple(base_position or spec.base_position)
        with native_output_captured() as chatter:
            try:
                self.body = p.loadURDF(
                    str(spec.urdf),
                    basePosition=self.base_position,
                    baseOrientation=spec.base_orientation,
                    useFixedBase=True,
                    physicsClientId=client,
                )
            except p.error:
                self.body = -1
        if self.body < 0:
            said = "; ".join(chatter.lines())
            raise URDFError(
                f"robot {spec.name!r}: PyBullet cannot load {spec.urdf}"
                + (f" ({said[:400]})" if said else "")
            )
        for line in chatter.lines():
            log.debug("PyBullet loading %s: %s", spec.name, line)
        self._joint_index: dict[str, int] = {}
        self._link_index: dict[str, int] = {
            p.getBodyInfo(self.body, physicsClientId=client)[0].decode(): -1
        }
        movable: list[tuple[int, str, float]] = []
        for i in range(p.getNumJoints(self.body, physicsClientId=client)):
            info = p.getJointInfo(self.body, i, physicsClientId=client)
            name, kind, effort = info[1].decode(), info[2], info[10]
            self._joint_index[name] = i
            self._link_index[info[12].decode()] = i
            if kind != p.JOINT_FIXED:
                movable.append((i, name, effort))
        missing = [n for n in spec.joint_names if n not in self._joint_index]
        if missing or spec.ee_link not in self._link_index:
            lacking = ", ".join(missing or [spec.ee_link])
            raise URDFError(f"robot {spec.name!r}: PyBullet's model lacks {lacking}")
        self.indices = [self._joint_index[n] for n in spec.joint_names]
        self.ee_index = self._link_index[spec.ee_link]
        self.v_max = np.array([j.velocity for j in spec.joints])
        self.effort = np.array([j.effort for j in spec.joints])
        self._held = [(i, n, e) for i, n, e in movable if n not in spec.joint_names]
        self.reset()

    @property
    def link_names(self) -> list[str]:
        return sorted(self._link_index)

    def link_index(self, name: str) -> int:
        return self._link_index[name]

    def joint_index(self, name: str) -> int:
        return self._joint_index[name]

    def reset(self) -> None:
        """Home posture, zero velocity, every other movable joint at its fixed value."""
        for i, q in zip(self.indices, self.spec.home, strict=True):
            p.resetJointState(self.body, i, q, 0.0, physicsClientId=self.client)
        for i, name, effort in self._held:
            q = self.spec.fixed_joints.get(name, 0.0)
            p.resetJointState(self.body, i, q, 0.0, physicsClientId=self.client)
            p.setJointMotorControl2(
                self.body,
                i,
                p.POSITION_CONTROL,
                targetPosition=q,
                force=effort if effort > 0 else DEFAULT_HOLD_FORCE,
                physicsClientId=self.client,
            )
        self.command(np.zeros(self.spec.dof))

    def command(self, velocities: np.ndarray) -> np.ndarray:
        """Set the joint velocity targets (clipped to the limits); returns what was set."""
        target = np.clip(velocities, -self.v_max, self.v_max)
        p.setJointMotorControlArray(
            self.body,
            self.indices,
            p.VELOCITY_CONTROL,
            targetVelocities=target.tolist(),
            forces=self.effort.tolist(),
            physicsClientId=self.client,
        )
        return target

    def joint_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Positions and velocities of the controlled joints, catalogue order."""
        states = p.getJointStates(self.body, self.indices, physicsClientId=self.client)
        return np.array([s[0] for s in states]), np.array([s[1] for s in states])

    def joint_efforts(self) -> np.ndarray:
        """Torques the motors applied in the last physics step, catalogue order (N m)."""
        states = p.getJointStates(self.body, self.indices, physicsClientId=self.client)
        return np.array([s[3] for s in states])

    def cap_velocities(self) -> int:
        """Cap joints moving faster than their limit (after a physics step); how many."""
        q, v = self.joint_state()
        over = np.flatnonzero(np.abs(v) > self.v_max)
        for k in over:
            capped = float(np.clip(v[k], -self.v_max[k], self.v_max[k]))
            p.resetJointState(self.body, self.indices[k], q[k], capped, physicsClientId=self.client)
        return len(over)

    def link_pose(self, link: int) -> LinkPose:
        """World pose of a link's URDF frame (not its centre of mass)."""
        if link == -1:
            pos, orn = p.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
        else:
            state = p.getLinkState(
                self.body, link, computeForwardKinematics=True, physicsClientId=self.client
            )
            pos, orn = state[4], state[5]
        return LinkPose(tuple(pos), tuple(orn))

    def ee_pose(self) -> LinkPose:
        return self.link_pose(self.ee_index)

    def push(self, link: int, force: tuple[float, float, float]) -> None:
        """Apply a world-frame force at a link's centre of mass for the next physics step."""
        if link == -1:
            at = p.getBasePositionAndOrientation(self.body, physicsClientId=self.client)[0]
        else:
            at = p.getLinkState(
                self.body, link, computeForwardKinematics=True, physicsClientId=self.client
            )[0]
        p.applyExternalForce(self.body, link, force, at, p.WORLD_FRAME, physicsClientId=self.client)

    def displace(self, offsets: dict[int, float]) -> None:
        """Move controlled joints (catalogue positions) by offsets, within position limits."""
        q, v = self.joint_state()
        for k, offset in offsets.items():
            joint = self.spec.joints[k]
            target = q[k] + offset
            if joint.lower < joint.upper:
                target = float(np.clip(target, joint.lower, joint.upper))
            p.resetJointState(self.body, self.indices[k], target, v[k], physicsClientId=self.client)
