"""The simulator's scene description on a real bus: robots' bases and a task's objects,
recorded by the real recorder and played back into the viewer's world."""

from __future__ import annotations

import threading

import numpy as np

from shared.bus.lifecycle import wait_for_services
from shared.bus.mcap_log import LogReader
from shared.bus.messages import SceneDescription
from shared.robots.catalogue import get_robot
from shared.robots.tasks import get_task
from shared.viewer.feeds import play_log
from shared.viewer.world import WorldState
from tests.services.simulator.test_service import start_simulator


def test_scene_names_bases_and_task_objects_and_is_recorded(procs, env, bus, hub, tmp_path):
    scenes = bus.inbox(bus.keys.sim_scene())
    out = tmp_path / "scene.mcap"
    recorder = procs.spawn(["-m", "shared.cli", "record", "--out", str(out)], env, "recorder")
    assert wait_for_services(bus, ["recorder"], timeout_s=20), procs.log("recorder")
    # The katana second: it stands 1.5 m along y and its task's objects move with it.
    sim = start_simulator(
        procs, env, bus, "--robot", "panda,katana", "--task", "katana_brick", "--duration", "2.5"
    )
    first = scenes.get(timeout=10)
    assert first is not None, procs.log("simulator")
    second = scenes.get(timeout=3)  # about once a second
    assert second is not None and second.header.seq == first.header.seq + 1
    assert first.header.frame_id == "world"
    assert [(r.name, r.kind) for r in first.robots] == [("panda", "panda"), ("katana", "katana")]
    for i, robot in enumerate(first.robots):
        base = get_robot(robot.kind).base_position
        p = robot.base.position
        np.testing.assert_allclose([p.x, p.y, p.z], [base[0], base[1] + 1.5 * i, base[2]])
    task = {o.name: o for o in get_task("katana_brick").objects}
    assert sorted(o.name for o in first.objects) == sorted(task)
    brick = next(o for o in first.objects if o.name == "brick")
    assert (brick.shape, brick.size, brick.mass) == ("box", [0.04, 0.04, 0.03], 0.05)
    assert brick.colour == list(task["brick"].colour)
    at = brick.pose.position
    x, y, _ = task["brick"].position
    np.testing.assert_allclose([at.x, at.y], [x, y + 1.5], atol=0.01)  # resting, shifted
    sim.wait(20)
    assert sim.returncode == 0, procs.log("simulator")
    recorder.stop()
    assert recorder.returncode == 0, procs.log("recorder")

    recorded = [
        m.message
        for m in LogReader(out).messages([bus.keys.sim_scene()])
        if isinstance(m.message, SceneDescription)
    ]
    assert len(recorded) >= 2 and recorded[0].robots == first.robots
    world = WorldState()
    played = play_log(out, world, threading.Event(), keys=bus.keys, rate=20.0, loop=False)
    assert played > 0
    snapshot = world.snapshot()
    assert snapshot.scene is not None and len(snapshot.scene.objects) == len(task)
    assert set(snapshot.objects) == set(task)  # the state-rate poses came along
