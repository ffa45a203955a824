"""The simulated world without a bus: loading, limits, holding, pushes, determinism."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from shared.bus.messages import Header, JointVelocityCommand, Perturbation, Vector3
from shared.robots.catalogue import get_robot, robot_names
from shared.robots.kinematics import Kinematics
from shared.robots.tasks import get_task, task_names
from shared.robots.urdf_limits import URDFError
from shared.sim.commands import CommandRejectedError, CommandSlot, command_velocities
from shared.sim.perturbations import PerturbationRejectedError
from shared.sim.scene import task_objects
from shared.sim.schedule import StepSchedule
from shared.sim.world import World

H = Header(stamp_ns=0)


def loadable() -> list[str]:
    return robot_names()


@pytest.mark.parametrize("name", loadable())
def test_every_catalogue_robot_loads_with_its_dof_and_home(name):
    spec = get_robot(name)
    with World([spec]) as world:
        robot = world.robots[name]
        q, v = world.joint_state(name)
        assert q.shape == v.shape == (spec.dof,)
        np.testing.assert_allclose(q, spec.home, atol=1e-9)
        np.testing.assert_array_equal(robot.v_max, [j.velocity for j in spec.joints])
        # Our kinematics and the simulator agree on where the end effector is.
        ee = np.array(world.ee_pose(name).position)
        np.testing.assert_allclose(Kinematics(spec).fk(q), ee, atol=1e-6)


@pytest.mark.parametrize("name", loadable())
def test_no_joint_ever_exceeds_its_velocity_limit(name):
    spec = get_robot(name)
    with World([spec]) as world:
        v_max = world.robots[name].v_max
        peak = np.zeros(spec.dof)
        for tick in range(120):
            # 100x the limit, every joint reversing together every 0.25 s (the inertial
            # coupling of a reversal pushes joints past a plain velocity motor's target).
            sign = 1.0 if (tick // 12) % 2 == 0 else -1.0
            world.command(name, sign * 100.0 * v_max)
            world.advance()
            peak = np.maximum(peak, np.abs(world.joint_state(name)[1]))
        assert np.all(peak <= v_max), (peak / v_max).round(4)
        assert np.all(peak >= 0.5 * v_max)  # and it did move, close to the limits


def test_ticks_follow_the_240_hz_physics_without_drift():
    s = StepSchedule(rate_hz=50)
    assert [s.steps_at(k) for k in range(6)] == [0, 5, 10, 14, 19, 24]
    assert s.time_ns(s.steps_at(50)) == 1_000_000_000
    assert StepSchedule(rate_hz=240).steps_at(7) == 7
    with pytest.raises(ValueError, match="control rate"):
        StepSchedule(rate_hz=241)


def test_commands_are_checked_and_reordered():
    names = ("a", "b", "c")

    def cmd(n, v):
        return JointVelocityCommand(header=H, names=n, velocities=v, state_stamp_ns=0)

    out = command_velocities(names, cmd(["c", "a", "b"], [3.0, 1.0, 2.0]))
    np.testing.assert_array_equal(out, [1.0, 2.0, 3.0])
    for bad, why in [
        (cmd(["a", "b"], [0.0, 0.0]), "2 joints named"),
        (cmd(["a", "b", "x"], [0.0, 0.0, 0.0]), "not the robot's"),
        (cmd(["a", "a", "b"], [0.0, 0.0, 0.0]), "not the robot's"),
        (cmd(["a", "b", "c"], [0.0, float("nan"), 0.0]), "non-finite velocity for b"),
        (cmd(["a", "b", "c"], [float("inf"), 0.0, 0.0]), "non-finite velocity for a"),
    ]:
        with pytest.raises(CommandRejectedError, match=why):
            command_velocities(names, bad)


def test_a_command_holds_for_100_ms_and_a_rejection_holds_at_once():
    slot = CommandSlot(dof=2)
    np.testing.assert_array_equal(slot.velocities(0), [0.0, 0.0])
    slot.accept(np.array([1.0, -1.0]), issued_ns=1_000_000_000)
    np.testing.assert_array_equal(slot.velocities(1_100_000_000), [1.0, -1.0])
    assert slot.holding(1_100_000_001)
    slot.accept(np.array([1.0, -1.0]), issued_ns=2_000_000_000)
    slot.reject()
    assert slot.holding(2_000_000_000) and (slot.accepted, slot.rejected) == (2, 1)


def test_a_robot_without_commands_holds_still():
    spec = get_robot("kuka_iiwa")
    with World([spec]) as world:
        for _ in range(25):
            world.command("kuka_iiwa", np.full(spec.dof, 0.5))
            world.advance()
        q_moving = world.joint_state("kuka_iiwa")[0]
        assert np.abs(q_moving - spec.home).max() > 0.1
        for _ in range(25):
            world.command("kuka_iiwa", np.zeros(spec.dof))
            world.advance()
        q, v = world.joint_state("kuka_iiwa")
        assert np.abs(v).max() < 1e-3
        np.testing.assert_allclose(q, q_moving, atol=0.02)  # it stopped, under gravity


def test_a_push_moves_the_arm_and_a_displacement_moves_joints():
    spec = get_robot("kuka_iiwa")
    with World([spec]) as world:
        world.advance()
        before = np.array(world.ee_pose("kuka_iiwa").position)
        push = Perturbation(
            header=H, kind="push", link="lbr_iiwa_link_7", force=Vector3(y=1500.0), duration_s=0.2
        )
        world.perturb("kuka_iiwa", push)
        for _ in range(10):
            world.advance()
        moved = np.array(world.ee_pose("kuka_iiwa").position) - before
        assert moved[1] > 0.005, moved
        q0 = world.joint_state("kuka_iiwa")[0]
        shift = Perturbation(
            header=H, kind="displace", joint_names=["lbr_iiwa_joint_2"], joint_offsets=[0.2]
        )
        world.perturb("kuka_iiwa", shift)
        q1 = world.joint_state("kuka_iiwa")[0]
        assert q1[1] - q0[1] == pytest.approx(0.2)
        with pytest.raises(PerturbationRejectedError, match="no link 'hand'"):
            world.perturb("kuka_iiwa", push.model_copy(update={"link": "hand"}))
        with pytest.raises(PerturbationRejectedError, match="no controlled joint"):
            world.perturb("kuka_iiwa", shift.model_copy(update={"joint_names": ["elbow"]}))


def test_several_robots_stand_apart():
    specs = [get_robot("kuka_iiwa"), get_robot("panda")]
    with World(specs, spacing=1.5) as world:
        assert world.robots["panda"].base_position[1] == specs[1].base_position[1] + 1.5
        for _ in range(50):
            world.command("kuka_iiwa", np.full(7, 1.0))
            world.command("panda", np.full(7, -1.0))
            world.advance()
        a = np.array(world.ee_pose("kuka_iiwa").position)
        b = np.array(world.ee_pose("panda").position)
        assert np.linalg.norm(a - b) > 0.3


def test_two_worlds_given_the_same_commands_agree_bit_for_bit():
    spec = get_robot("panda")

    def run() -> list[bytes]:
        out = []
        with World([spec]) as world:
            for tick in range(60):
                q, v = world.joint_state("panda")
                out.append(q.tobytes() + v.tobytes())
                world.command("panda", np.sin(0.1 * tick + np.arange(7)) * 3.0)
                world.advance()
        return out

    assert run() == run()


def test_a_urdf_that_does_not_load_is_one_clear_error(tmp_path: Path):
    broken = tmp_path / "broken.urdf"
    broken.write_text('<robot name="b"><link name="a"/><joint name="j" type="revolute">')
    spec = dataclasses.replace(get_robot("kuka_iiwa"), urdf=broken)
    with pytest.raises(URDFError, match="PyBullet cannot load .*broken.urdf"):
        World([spec])


@pytest.mark.parametrize("task", task_names())
def test_every_task_scene_builds_with_its_robot(task):
    definition = get_task(task)
    spec = get_robot(definition.robot)
    objects = task_objects(task, [spec])
    with World([spec], objects=objects) as world:
        for _ in range(50):
            world.advance()
        for obj in objects:
            settled = world.object_pose(obj.name).position
            # static parts stay put; loose ones (the brick) settle where they were put
            np.testing.assert_allclose(settled, obj.position, atol=2e-3 if obj.mass else 1e-9)


def test_task_objects_move_with_their_robot_when_it_is_not_first():
    specs = [get_robot("panda"), get_robot("katana")]
    alone = task_objects("katana_brick", specs[1:])
    second = task_objects("katana_brick", specs, spacing=1.5)
    for a, b in zip(alone, second, strict=True):
        assert np.allclose(np.subtract(b.position, a.position), (0.0, 1.5, 0.0))
