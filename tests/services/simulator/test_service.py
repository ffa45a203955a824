"""The simulator as a service on a real bus: rates, holding, rejection, lock-step."""

from __future__ import annotations

import json
import math
import time

import numpy as np

from shared.bus.lifecycle import wait_for_services
from shared.bus.messages import Perturbation, SimClock, Vector3
from shared.robots.catalogue import get_robot
from tests.support.commander import Commander, nan_command


def start_simulator(procs, env, bus, *args: str, name: str = "simulator"):
    proc = procs.spawn(["-m", "services.simulator", *args], env, name)
    assert wait_for_services(bus, ["simulator"], timeout_s=30), procs.log(name)
    return proc


def test_real_time_states_commands_hold_push_and_sigterm(procs, env, bus, hub):
    spec = get_robot("kuka_iiwa")
    commander = Commander(bus, "kuka_iiwa")
    ee = bus.inbox(bus.keys.ee_pose("kuka_iiwa"))
    push = bus.publisher(bus.keys.perturbation("kuka_iiwa"))
    sim = start_simulator(procs, env, bus, "--robot", "kuka_iiwa")

    states = commander.run(lambda s: [0.3] * spec.dof, ticks=25)
    assert states[0].names == list(spec.joint_names)
    stamps = np.array([s.header.stamp_ns for s in states]) / 1e9
    assert 0.012 < np.median(np.diff(stamps)) < 0.028  # 50 Hz, wall-clock stamps
    assert abs(stamps[-1] - time.time()) < 1.0
    assert np.allclose(states[-1].velocity, 0.3, atol=0.02)
    pose = ee.get(timeout=2)
    assert pose is not None and pose.header.frame_id == "world"

    # No command for 100 ms: the robot holds still.
    time.sleep(0.3)
    commander.skip_queued()
    held = commander.run(lambda s: None, ticks=5)
    assert all(np.abs(s.velocity).max() < 1e-2 for s in held), held[-1].velocity

    # A push changes the state.
    before = np.array(held[-1].position)
    commander.skip_queued()
    push.put(
        Perturbation(
            header=push.header(),
            kind="push",
            link="lbr_iiwa_link_7",
            force=Vector3(y=1500.0),
            duration_s=0.2,
        )
    )
    after = commander.run(lambda s: None, ticks=15)
    assert np.abs(np.array(after[-1].position) - before).max() > 0.005

    took = sim.stop()
    assert sim.returncode == 0 and took < 2.0, procs.log("simulator")


def wave(state) -> list[float]:
    # Deterministic in the state alone, and past the velocity limits at its peaks.
    t = state.header.stamp_ns / 1e9
    return [3.0 * math.sin(2.0 * t + j) for j in range(len(state.names))]


def test_lock_step_runs_are_identical_bit_for_bit(procs, env, bus, hub):
    runs = []
    for run in range(2):
        commander = Commander(bus, "katana")
        clock = bus.inbox(bus.keys.sim_clock())
        sim = start_simulator(
            procs, env, bus, "--robot", "katana", "--lockstep", "--duration", "2", name=f"sim{run}"
        )
        states = commander.run(wave, ticks=101)  # t = 0 .. 2 s
        sim.wait(20)
        assert sim.returncode == 0, procs.log(f"sim{run}")
        ticks: dict[int, SimClock] = {}  # a paused tick is re-sent: keep each step once
        while len(ticks) < 101 and (c := clock.get(timeout=2)) is not None:
            ticks.setdefault(c.step, c)
        assert list(ticks) == list(range(101))
        assert [c.sim_time_ns for c in ticks.values()] == [s.header.stamp_ns for s in states]
        # the whole message as published, header and all: identical bytes
        runs.append([s.model_dump_json() for s in states])
        stamps = [s.header.stamp_ns for s in states]
        velocities = [s.velocity for s in states]
    assert stamps == [20_000_000 * k + d for k, d in enumerate(stamp_offsets())]
    assert runs[0] == runs[1]
    v_max = np.array([j.velocity for j in get_robot("katana").joints])
    assert np.all(np.abs(velocities) <= v_max)
    assert np.abs(velocities).max(axis=0).min() > 0.5 * v_max.min()  # every joint moved


def stamp_offsets() -> list[int]:
    # Tick k ends at the 240 Hz step nearest k * 20 ms, so stamps sit up to 2 ms off.
    from shared.sim.schedule import StepSchedule

    s = StepSchedule(rate_hz=50)
    return [s.time_ns(s.steps_at(k)) - 20_000_000 * k for k in range(101)]


def test_lock_step_nan_is_rejected_and_a_silent_commander_is_held(procs, env, bus, hub, tmp_path):
    moving, silent = Commander(bus, "kuka_iiwa"), Commander(bus, "panda")
    sim = start_simulator(
        procs,
        env,
        bus,
        "--robot",
        "kuka_iiwa,panda",
        "--lockstep",
        "--lockstep-timeout",
        "1.0",
        "--json",
        str(tmp_path / "run.json"),
    )
    for _ in range(10):
        moving.answer(moving.next_state(), [0.5] * 7)
        silent.answer(silent.next_state(), [0.5] * 7)
    # tick 10: a NaN command for the iiwa (held at once, not after 100 ms), panda goes quiet
    moving.answer(moving.next_state(), nan_command(moving.states[-1]))
    silent.next_state()
    after_nan = moving.next_state()
    assert np.abs(after_nan.velocity).max() < 1e-2, after_nan.velocity
    assert np.abs(moving.states[-2].velocity).min() > 0.4  # it was moving before
    for _ in range(10):
        moving.answer(moving.states[-1], [0.5] * 7)
        moving.next_state()
    assert np.allclose(moving.states[-1].velocity, 0.5, atol=0.02)  # still serving
    # pydantic sends NaN as null: a malformed command, rejected the same way
    moving.answer(moving.states[-1], [float("nan")] * 7)
    assert np.abs(moving.next_state().velocity).max() < 1e-2
    panda = silent.states[-1]
    while silent.next_state(timeout_s=1) is not None:
        panda = silent.states[-1]
    # The panda's last command (answering t = 0.18 s) expired 100 ms later: it holds.
    assert panda.header.stamp_ns > 300_000_000
    assert np.abs(panda.velocity).max() < 1e-2, panda.velocity
    log = procs.log("simulator")
    assert "command rejected (non-finite velocity for lbr_iiwa_joint_1)" in log
    dropped = [line for line in log.splitlines() if "no answer to t=" in line]
    assert dropped and "panda" in dropped[0] and "t=0.200 s" in dropped[0], dropped
    sim.stop()
    counts = json.loads((tmp_path / "run.json").read_text())["commands"]
    assert counts["kuka_iiwa"] == {"accepted": 20, "rejected": 2}
    assert counts["panda"] == {"accepted": 10, "rejected": 0}


def test_the_papers_arms_run_side_by_side_as_one_service(procs, env, bus, hub):
    arms = ["katana", "hoap3", "icub"]
    states = {a: bus.inbox(bus.keys.joint_state(a)) for a in arms}
    poses = {a: bus.inbox(bus.keys.ee_pose(a)) for a in arms}
    sim = start_simulator(procs, env, bus, "--robot", "katana", "--robot", "hoap3,icub")
    seen = []
    for arm in arms:
        spec = get_robot(arm)
        state, pose = states[arm].get(timeout=5), poses[arm].get(timeout=5)
        assert state is not None and pose is not None, procs.log("simulator")
        assert state.names == list(spec.joint_names)
        np.testing.assert_allclose(state.position, spec.home, atol=0.01)
        assert pose.header.frame_id == "world"
        seen.append(pose.pose.position.y - spec.base_position[1])
    # placed 1.5 m apart along y, in the order given
    assert np.all(np.diff(seen) > 1.0), seen
    took = sim.stop()
    assert sim.returncode == 0 and took < 2.0
