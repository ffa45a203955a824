"""Commands and perturbations as they arrive, without a bus."""

from __future__ import annotations

import numpy as np
from pydantic import ValidationError

from shared.bus.messages import Header, JointVelocityCommand, Perturbation
from shared.robots.catalogue import get_robot
from shared.sim.intake import Intake
from shared.sim.lockstep import Lockstep
from shared.sim.world import World


def command(names, velocities, stamp=0):
    return JointVelocityCommand(
        header=Header(stamp_ns=1), names=names, velocities=velocities, state_stamp_ns=stamp
    )


def test_a_bad_command_holds_at_once_and_a_good_one_runs_until_its_timeout():
    spec = get_robot("hoap3")
    names = list(spec.joint_names)
    with World([spec]) as world:
        intake = Intake(world, command_timeout_ns=100_000_000)
        intake.command("hoap3", command(names, [0.3] * 4), issued_ns=0)
        assert not intake.slots["hoap3"].holding(100_000_000)
        assert intake.slots["hoap3"].holding(100_000_001)
        intake.command("hoap3", command(names, [float("nan")] + [0.3] * 3), issued_ns=0)
        intake.command("hoap3", command(names[:3], [0.3] * 3), issued_ns=0)
        intake.command("hoap3", command([*names[:3], "x"], [0.3] * 4), issued_ns=0)
        try:
            JointVelocityCommand.model_validate_json(b'{"names": ["a"]}')
        except ValidationError as exc:
            intake.bad_command("hoap3", exc)
        assert intake.slots["hoap3"].holding(0)
        assert intake.counts() == {"hoap3": {"accepted": 1, "rejected": 4}}
        intake.apply(0)
        world.advance()
        assert np.abs(world.joint_state("hoap3")[1]).max() < 1e-2


def test_in_lock_step_a_command_is_issued_at_the_state_it_answers():
    spec = get_robot("hoap3")
    with World([spec]) as world:
        intake, gate = Intake(world, command_timeout_ns=100_000_000), Lockstep(["hoap3"])
        gate.begin(40_000_000)
        intake.command(
            "hoap3", command(list(spec.joint_names), [0.3] * 4, 40_000_000), 60_000_000, gate
        )
        assert gate.complete
        assert not intake.slots["hoap3"].holding(140_000_000)
        assert intake.slots["hoap3"].holding(140_000_001)


def test_perturbations_naming_unknown_parts_are_ignored():
    spec = get_robot("hoap3")
    with World([spec]) as world:
        intake = Intake(world, command_timeout_ns=100_000_000)
        bad = Perturbation(
            header=Header(stamp_ns=0), kind="displace", joint_names=["x"], joint_offsets=[0.1]
        )
        intake.perturbation("hoap3", bad)
        good = bad.model_copy(update={"joint_names": [spec.joint_names[0]]})
        intake.perturbation("hoap3", good)
        assert intake.perturbations == 1
