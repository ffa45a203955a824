from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from shared.bench.arms import ArmTask
from shared.bench.runtime.task_model import task_model
from shared.ds import StableDS, load_model
from shared.robots.icub import cache_dir

ARMS = ("katana", "hoap3", "icub")


@pytest.fixture(scope="session")
def arm_models() -> Iterator[dict[str, tuple[ArmTask, StableDS, Path]]]:
    """One learned model per arm, with its file: `ArmTask.learn`'s fit, kept in the cache
    under a key of the fitting code (the model `attractor bench runtime` drives with, so
    that its test and these share one iCub fit)."""
    out = {}
    for name in ARMS:
        path, _ = task_model(name, cache_dir())
        out[name] = (ArmTask.of(name), load_model(path), path)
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
