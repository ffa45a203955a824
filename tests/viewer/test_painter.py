"""The painter on a real Meshcat server and a real bus: robots appear when they publish,
models come through the trainer's queryable, and what cannot be fetched is said."""

from __future__ import annotations

import time
from collections.abc import Iterator

import pytest

from shared.bus.messages import ControllerStatus, Header, JointState, TargetPose
from shared.bus.session import Bus
from shared.bus.settings import BusSettings
from shared.distribution import serve_models
from shared.robots.catalogue import get_robot
from shared.viewer.meshcat_server import MeshcatServer
from shared.viewer.model_source import bus_fetcher
from shared.viewer.painter import Painter
from shared.viewer.scene import MeshcatScene
from shared.viewer.world import WorldState


@pytest.fixture
def scene() -> Iterator[MeshcatScene]:
    server = MeshcatServer.start()
    try:
        scene = MeshcatScene(server.zmq_url)
        scene.setup()
        yield scene
        scene.close()
    finally:
        server.stop()
    assert server.process.poll() is not None


def draw_until(painter: Painter, world: WorldState, done, timeout_s: float = 15.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not done():
        assert time.monotonic() < deadline, painter.status_lines(world.snapshot())
        painter.draw(world.snapshot())
        time.sleep(0.05)


def status(model: str) -> ControllerStatus:
    return ControllerStatus(
        header=Header(stamp_ns=1), robot="kuka_iiwa", state="running", model=model
    )


def test_robot_appears_and_models_come_over_the_bus(
    scene: MeshcatScene, bus: Bus, endpoint: str, hub: None, pingpong_model
) -> None:
    _, model_path = pingpong_model
    served = model_path.read_bytes()
    with Bus.open(BusSettings(connect=[endpoint], hub_fallback=False)) as trainer_side:
        queryable = serve_models(
            trainer_side, lambda name, ref: served if (name, ref) == ("reach", "3") else None
        )
        world = WorldState()
        painter = Painter(scene, get_robot, bus_fetcher(bus, timeout_s=1.0))
        try:
            painter.draw(world.snapshot())
            assert any(
                "no robot on the bus yet" in line for line in painter.status_lines(world.snapshot())
            )

            spec = get_robot("kuka_iiwa")
            world.update(
                "robots/kuka_iiwa/joint_state",
                JointState(
                    header=Header(stamp_ns=1),
                    names=list(spec.joint_names),
                    position=list(spec.home),
                ),
            )
            world.update("targets/target/pose", TargetPose(header=Header(stamp_ns=1)))
            world.update("controllers/kuka_iiwa/status", status("reach@3"))
            draw_until(painter, world, lambda: painter.fields.get("kuka_iiwa") == "reach@3")
            assert painter.robots == ["kuka_iiwa"] and painter.counts.first_robot_drawn_s
            lines = painter.status_lines(world.snapshot())
            assert "kuka_iiwa: running, model reach@3, distance ?" in lines

            # The controller switches to a model nobody serves: the field goes, a line says why.
            world.update("controllers/kuka_iiwa/status", status("reach@9"))
            draw_until(painter, world, lambda: "kuka_iiwa" not in painter.fields)
            draw_until(
                painter,
                world,
                lambda: any(
                    "model reach@9: cannot fetch" in line
                    for line in painter.status_lines(world.snapshot())
                ),
            )
        finally:
            painter.close()
            queryable.undeclare()
