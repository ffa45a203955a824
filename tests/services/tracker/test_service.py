"""The tracker as a service: rate, shifts on time (wall and simulation clock), camera."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from shared.bus.lifecycle import wait_for_services
from tests.support.commander import Commander
from tests.support.commands import assert_one_clear_line, run

SHIFTS = ["--scenario", "shifts", "--positions", "0,0,0;1,0,0;2,0,0", "--times", "0,0.4,0.8"]


def collect(inbox, count: int, timeout_s: float = 10.0) -> list:
    out = []
    while len(out) < count:
        message = inbox.get(timeout=timeout_s)
        assert message is not None, f"only {len(out)} poses"
        out.append(message)
    return out


def first_stamp_at(poses: list, x: float) -> int:
    return next(p.header.stamp_ns for p in poses if p.pose.position.x == x)


def test_shifts_publish_at_50_hz_and_jump_on_time(procs, env, bus, hub):
    poses = bus.inbox(bus.keys.target_pose("cup"))
    tracker = procs.spawn(["-m", "services.tracker", *SHIFTS, "--target", "cup"], env, "tracker")
    assert wait_for_services(bus, ["tracker"], timeout_s=30), procs.log("tracker")
    got = collect(poses, 60)
    stamps = np.array([p.header.stamp_ns for p in got])
    assert got[0].header.frame_id == "world"
    # Each pose is stamped with the time it describes: the start's wall clock plus t, on a
    # 20 ms grid (the first few may have been missed while the subscription was matched).
    assert abs(stamps[-1] / 1e9 - time.time()) < 1.0
    ticks = (stamps - stamps[0]) / 20_000_000
    assert np.allclose(ticks, np.round(ticks), atol=1e-4) and np.all(np.diff(ticks) >= 1)
    t0 = stamps[0] - 20_000_000 * got[0].header.seq
    assert abs(first_stamp_at(got, 1.0) - t0 - 400_000_000) <= 1
    assert abs(first_stamp_at(got, 2.0) - t0 - 800_000_000) <= 1
    took = tracker.stop()
    assert tracker.returncode == 0 and took < 2.0


def test_with_the_simulation_clock_shifts_happen_at_exact_simulation_times(procs, env, bus, hub):
    poses = bus.inbox(bus.keys.target_pose("target"))
    procs.spawn(["-m", "services.tracker", *SHIFTS, "--clock", "sim"], env, "tracker")
    assert wait_for_services(bus, ["tracker"], timeout_s=30), procs.log("tracker")
    procs.spawn(["-m", "services.simulator", "--robot", "hoap3", "--lockstep"], env, "sim")
    assert wait_for_services(bus, ["simulator"], timeout_s=30), procs.log("sim")
    Commander(bus, "hoap3").run(lambda s: [0.0] * 4, ticks=60)  # drives t = 0 .. 1.18 s
    got = collect(poses, 59)
    stamps = [p.header.stamp_ns for p in got]
    assert stamps == sorted(set(stamps))  # one pose per tick, simulation time
    xs = {p.header.stamp_ns: p.pose.position.x for p in got}
    assert max(s for s, x in xs.items() if x == 0.0) < 400_000_000
    assert first_stamp_at(got, 1.0) == 400_000_000  # tick 20 ends exactly at 0.4 s
    assert first_stamp_at(got, 2.0) == 800_000_000


def test_the_camera_finds_the_simulated_ball(procs, env, bus, hub, tmp_path: Path):
    scene = tmp_path / "scene.yaml"
    scene.write_text(
        "objects:\n"
        "  - {name: ball, shape: sphere, size: [0.02], position: [0.5, 0.3, 0.25],"
        " colour: [1.0, 0.5, 0.0, 1.0]}\n"
    )
    poses = bus.inbox(bus.keys.target_pose("target"))
    arrivals: list[int] = []  # when each pose arrived, against the frame's stamp
    subscriber = bus.subscribe(  # noqa: F841 - kept alive for the test
        bus.keys.target_pose("target"),
        lambda m: arrivals.append(time.time_ns() - m.header.stamp_ns),
    )
    truth = bus.inbox(bus.keys.object_pose("ball"))
    procs.spawn(["-m", "services.simulator", "--scene", str(scene)], env, "sim")
    procs.spawn(
        ["-m", "services.tracker", "--source", "camera", "--scene", str(scene), "--latency", "0.1"],
        env,
        "tracker",
    )
    assert wait_for_services(bus, ["simulator", "tracker"], timeout_s=30), procs.log("tracker")
    ball = collect(truth, 1)[0].pose.position
    got = collect(poses, 10)
    for pose in got:
        p = pose.pose.position
        error = np.linalg.norm([p.x - ball.x, p.y - ball.y, p.z - ball.z])
        assert error < 0.01, (error, procs.log("tracker"))
    # published no sooner than 0.1 s after the frame was taken, stamped with the frame's
    # time (later by up to a frame's time: rendering takes 25-90 ms here)
    assert min(arrivals) / 1e9 >= 0.1, arrivals


def test_a_scenario_file_with_a_missing_field_is_one_line(tmp_path: Path):
    path = tmp_path / "shifts.yaml"
    path.write_text("kind: shifts\npositions: [[0, 0, 0], [1, 0, 0]]\n")
    result = run(["-m", "shared.cli", "tracker", "--scenario", str(path)])
    assert_one_clear_line(result, str(path), "missing field 'times'")


def test_an_unknown_scenario_names_the_known_ones():
    result = run(["-m", "shared.cli", "tracker", "--scenario", "zigzag"])
    assert_one_clear_line(result, "unknown scenario 'zigzag'", "static, shifts, line")
