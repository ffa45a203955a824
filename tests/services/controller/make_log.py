"""Regenerate the controller replay log: `python -m tests.services.controller.make_log`.

Run it when the controller's output changes on purpose (a new control law, new defaults):
test_controller_replay then compares against the new commands. It fits a model on the
katana task's demonstrations (target frame), then records a lock-step run of the real
services (hub, simulator, tracker, controller, recorder) for a few simulated seconds:
the joint states, the target and the commands, in tests/data/.
"""

from __future__ import annotations

import io
import logging
import sys
import threading
import time
from pathlib import Path

import numpy as np

from shared.bus.lifecycle import alive_services
from shared.bus.settings import BusSettings
from shared.ds import Demonstration, FitOptions, fit
from shared.launch.environment import REPO, child_env
from shared.launch.ports import free_endpoint
from shared.launch.services import ServiceSpec
from shared.launch.stack import Stack, open_launcher_bus
from shared.launch.supervisor import Supervisor
from shared.robots.tasks import get_task

DATA = REPO / "tests" / "data"
LOG = DATA / "replay_katana_lockstep.mcap"
MODEL = DATA / "replay_katana_model.json"
ROBOT, TASK = "katana", "katana_brick"
SIM_SECONDS = 2.0


def controller_flags(model: Path) -> list[str]:
    """How the recorded controller ran; the replay builds its controller from the same."""
    return ["--robot", ROBOT, "--model-file", str(model), "--lockstep"]


def fit_model(path: Path) -> None:
    task = get_task(TASK)
    origin = np.asarray(task.target_position)
    demos = [
        Demonstration(t=d.t, x=d.x - origin, label=d.label) for d in task.demonstrations(seed=0)
    ]
    model = fit(demos, FitOptions(k_max=6, random_state=0))
    model.save(path)


def record(log_path: Path, model: Path) -> None:
    hub = free_endpoint()
    settings = BusSettings(connect=[hub], hub_fallback=False)
    goal = ",".join(f"{c:.6f}" for c in get_task(TASK).goal)
    topics = f"attractor/robots/{ROBOT}/joint_state,attractor/robots/{ROBOT}/command," + (
        "attractor/targets/target/pose"
    )
    specs = [
        ServiceSpec("bus", ("--listen", hub), stage=0),
        ServiceSpec("recorder", ("--out", str(log_path), "--force", "--topics", topics), stage=1),
        # A static target on the wall clock: there before the first state, whatever the order.
        ServiceSpec("tracker", ("--scenario", "static", "--position", goal)),
        ServiceSpec("controller", tuple(controller_flags(model))),
        ServiceSpec(
            "simulator", ("--robot", ROBOT, "--lockstep", "--duration", str(SIM_SECONDS)), stage=3
        ),
    ]
    supervisor = Supervisor(child_env(settings), io.StringIO(), cwd=str(REPO))
    stop = threading.Event()
    with open_launcher_bus(settings) as bus:
        try:
            Stack(supervisor, bus, stop).bring_up(specs)
            simulator = supervisor.running[-1]
            simulator.proc.wait(120)  # it stops itself after SIM_SECONDS of simulated time
            time.sleep(0.5)
            assert "recorder" in alive_services(bus)
        finally:
            supervisor.stop_all()


def main() -> int:
    logging.basicConfig(level=logging.INFO)
    fit_model(MODEL)
    record(LOG, MODEL)
    print(f"wrote {LOG} ({LOG.stat().st_size} bytes) and {MODEL}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
