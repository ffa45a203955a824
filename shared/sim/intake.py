"""What arrives for the robots (commands, perturbations) and what it does to the world.

Commands are checked and put in force per robot (`CommandSlot`); a rejected one holds its
robot at once; perturbations go to the world. Complaints are logged at most once a second
per robot and kind. In lock-step the gate learns who answered which state.
"""

from __future__ import annotations

import logging

from shared.bus.messages import JointVelocityCommand, Perturbation
from shared.bus.ratelog import RateLimitedLog
from shared.bus.session import describe_error
from shared.sim.commands import CommandRejectedError, CommandSlot, command_velocities
from shared.sim.lockstep import Lockstep, issued_at
from shared.sim.perturbations import PerturbationRejectedError
from shared.sim.world import World

log = logging.getLogger(__name__)


class Intake:
    def __init__(self, world: World, command_timeout_ns: int) -> None:
        self.world = world
        self.slots = {
            name: CommandSlot(robot.spec.dof, command_timeout_ns)
            for name, robot in world.robots.items()
        }
        self.perturbations = 0
        self._ratelog = RateLimitedLog(log)

    def command(
        self,
        robot: str,
        message: JointVelocityCommand,
        issued_ns: int,
        gate: Lockstep | None = None,
    ) -> None:
        """A decoded command; `issued_ns` in the mode's clock (lock-step: the state's)."""
        if gate is not None:
            gate.on_command(robot, message.state_stamp_ns)
            issued_ns = issued_at(message.state_stamp_ns, issued_ns)
        try:
            velocities = command_velocities(self.world.robots[robot].spec.joint_names, message)
        except CommandRejectedError as exc:
            self._reject(robot, str(exc))
            return
        self.slots[robot].accept(velocities, issued_ns)

    def bad_command(self, robot: str, error: Exception, gate: Lockstep | None = None) -> None:
        """A command payload that did not parse."""
        if gate is not None:
            gate.on_command(robot, None)
        self._reject(robot, f"malformed: {describe_error(error)}")

    def perturbation(self, robot: str, message: Perturbation) -> None:
        try:
            self.world.perturb(robot, message)
        except PerturbationRejectedError as exc:
            self._ratelog.warning(
                f"perturbation/{robot}", "robot %s: perturbation ignored: %s", robot, exc
            )
            return
        self.perturbations += 1
        log.info(
            "robot %s: %s perturbation at t=%.3f s", robot, message.kind, self.world.time_ns / 1e9
        )

    def bad_perturbation(self, robot: str, error: Exception) -> None:
        self._ratelog.warning(
            f"perturbation/{robot}",
            "robot %s: malformed perturbation ignored: %s",
            robot,
            describe_error(error),
        )

    def apply(self, now_ns: int) -> None:
        """Set every robot's velocity targets for the next tick (zeros where it holds)."""
        for name, slot in self.slots.items():
            self.world.command(name, slot.velocities(now_ns))

    def counts(self) -> dict[str, dict[str, int]]:
        return {n: {"accepted": s.accepted, "rejected": s.rejected} for n, s in self.slots.items()}

    def _reject(self, robot: str, why: str) -> None:
        slot = self.slots[robot]
        slot.reject()
        self._ratelog.warning(
            f"command/{robot}",
            "robot %s: command rejected (%s); holding; %d rejected so far",
            robot,
            why,
            slot.rejected,
        )
