from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from shared.bench.arms import ArmTask
from shared.ds import StableDS

ARMS = ("katana", "hoap3", "icub")


@pytest.fixture(scope="session")
def arm_models(tmp_path_factory) -> Iterator[dict[str, tuple[ArmTask, StableDS, Path]]]:
    """One learned model per arm (fit once per session), with its file."""
    out = {}
    folder = tmp_path_factory.mktemp("models")
    for name in ARMS:
        task = ArmTask.of(name)
        model = task.learn()
        path = folder / f"{name}_reach.json"
        model.save(path)
        out[name] = (task, model, path)
    yield out


@pytest.fixture(scope="module", params=ARMS)
def lockstep(request, tmp_path_factory, arm_models):
    """Hub, simulator and controller in lock-step for one arm, shared by a module's tests."""
    from tests.support.controller_stack import ControllerStack

    name = request.param
    task, model, path = arm_models[name]
    with ControllerStack(name, tmp_path_factory.mktemp(f"lockstep-{name}")) as stack:
        stack.start_hub()
        stack.start_simulator("--lockstep")
        # The arm stays where the simulator starts it, at its catalogue home: the
        # module's first test reaches the goal from there.
        stack.goal_offset = task.goal - task.target
        stack.set_target(task.target)
        stack.model_args = ["--model-file", str(path)]
        stack.start_controller(*stack.model_args, "--lockstep")
        yield stack, task, model
