"""The viewer's world state, its trail, its status lines, and the MCAP log feed."""

from __future__ import annotations

import io
import threading
from pathlib import Path

import numpy as np
from PIL import Image

from shared.bus.keys import Keys
from shared.bus.messages import (
    ControllerStatus,
    EndEffectorPose,
    Header,
    JointState,
    LoopHealth,
    Pose,
    TargetPose,
    Vector3,
)
from shared.viewer.feeds import play_log
from shared.viewer.status import StatusLines, panel_height, render_png
from shared.viewer.trail import Trail
from shared.viewer.world import WorldState
from tests.support.recordings import record_joint_states


def ee(t: float, x: float) -> EndEffectorPose:
    return EndEffectorPose(
        header=Header(stamp_ns=int(t * 1e9), frame_id="world"),
        pose=Pose(position=Vector3(x=x, y=0.0, z=0.5)),
    )


def test_trail_keeps_the_last_seconds_and_skips_standstill() -> None:
    trail = Trail(window_s=1.05, min_step=0.01)
    for i in range(30):
        trail.add(i * 0.1, [i * 0.02, 0.0, 0.0])
    assert len(trail) == 11  # samples from t = 1.9 s to 2.9 s
    trail.add(3.0, [0.581, 0.0, 0.0])  # 1 mm: standing still, no new point
    assert len(trail) == 10  # ... but time moved on: the oldest aged out
    np.testing.assert_allclose(trail.points()[-1], [0.58, 0.0, 0.0])
    trail.add(0.5, [0.0, 0.0, 0.0])  # time went back (a replay restarted)
    assert len(trail) == 1


def test_world_files_messages_by_key() -> None:
    world = WorldState(trail_seconds=2.0)
    world.update(
        "robots/kuka_iiwa/joint_state",
        JointState(header=Header(stamp_ns=1), names=["a"], position=[0.1]),
    )
    for i in range(5):
        world.update("robots/kuka_iiwa/ee_pose", ee(i * 0.1, i * 0.01))
    world.update("targets/target/pose", TargetPose(header=Header(stamp_ns=1)))
    world.update(
        "controllers/kuka_iiwa/status",
        ControllerStatus(header=Header(stamp_ns=1), robot="kuka_iiwa", state="running"),
    )
    snap = world.snapshot()
    view = snap.robots["kuka_iiwa"]
    assert view.joint_state.position == [0.1]
    assert view.trail.shape == (5, 3) and view.status.state == "running"
    np.testing.assert_allclose(view.ee_position, [0.04, 0.0, 0.5])
    assert list(snap.targets) == ["target"] and snap.messages == 8


def test_status_lines_say_when_no_robot_is_there() -> None:
    lines = StatusLines().lines()
    assert any("no robot on the bus yet" in line for line in lines)
    status = ControllerStatus(
        header=Header(stamp_ns=1),
        robot="panda",
        state="converged",
        model="reach@3",
        distance_to_target=0.0123,
    )
    lines = StatusLines(["panda"], {"panda": status}, ["model x@1: cannot fetch"]).lines()
    assert "panda: converged, model reach@3, distance 0.012 m" in lines
    assert lines[-1] == "model x@1: cannot fetch"
    image = Image.open(io.BytesIO(render_png(lines)))
    assert image.size == (900, panel_height(len(lines)))


def test_status_lines_show_the_loop_health_of_the_last_second() -> None:
    status = ControllerStatus(header=Header(stamp_ns=1), robot="panda", state="running")
    health = LoopHealth(
        header=Header(stamp_ns=1),
        robot="panda",
        window_s=1.0,
        ticks=50,
        rate_hz=50.0,
        missed=1,
        lateness_p99_s=0.00054,
        lateness_max_s=0.0021,
        stale_ticks=3,
    )
    world = WorldState()
    world.update("controllers/panda/health", health)
    assert world.snapshot().robots["panda"].health == health
    lines = StatusLines(["panda"], {"panda": status}, health={"panda": health}).lines()
    assert lines[-1] == "loop: 50 Hz, lateness p99 0.54 ms (max 2.10), 1 missed, 3 stale ticks"


def test_play_log_feeds_a_recording_with_its_timing(tmp_path: Path) -> None:
    positions = [[i / 10] for i in range(20)]  # 100 Hz for 0.2 s
    path = record_joint_states(tmp_path / "run.mcap", "panda", ["a"], positions, 10_000_000)
    world = WorldState()
    stop = threading.Event()
    fed = play_log(path, world, stop, keys=Keys(), loop=False)
    assert fed == 20
    assert world.snapshot().robots["panda"].joint_state.position == [1.9]
