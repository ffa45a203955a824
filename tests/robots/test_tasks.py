"""The paper's three tasks: human-like demonstrations that each arm can follow."""

from __future__ import annotations

import numpy as np
import pytest

from shared.robots import Kinematics, get_robot
from shared.robots.demo_paths import PathNoise
from shared.robots.reach import UnreachableError, joint_path, joint_speeds
from shared.robots.tasks import UnknownTaskError, get_task, task_names


@pytest.mark.parametrize("name", task_names())
def test_demonstrations_are_reachable_within_1mm_and_within_joint_speeds(name: str) -> None:
    task = get_task(name)
    kinematics = Kinematics(get_robot(task.robot))
    limits = np.array([j.velocity for j in kinematics.spec.joints])
    demos = task.demonstrations()
    assert 4 <= len(demos) <= 5
    starts = np.array([d.x[0] for d in demos])
    gaps = np.linalg.norm(starts[:, None] - starts[None], axis=2)[np.triu_indices(len(demos), 1)]
    assert gaps.min() > 0.03  # different starts
    for demo in demos:
        np.testing.assert_allclose(demo.x[-1], task.goal, atol=1e-12)
        assert np.all(np.diff(demo.t) > 0)
        Q = joint_path(kinematics, demo.x, label=demo.label, t=demo.t)
        reached = np.array([kinematics.fk(q) for q in Q])
        assert np.linalg.norm(reached - demo.x, axis=1).max() < 1e-3
        assert np.all(joint_speeds(Q, demo.t) < limits)


@pytest.mark.parametrize("name", task_names())
def test_demonstrations_look_human(name: str) -> None:
    """Bell-shaped speed: at rest at both ends, its peak in between (the per-sample noise,
    a sensor's, left out), and that noise small."""
    task = get_task(name)
    for demo, noisy in zip(
        task.demonstrations(noise=PathNoise(sample=0.0)), task.demonstrations(), strict=True
    ):
        speed = np.linalg.norm(np.gradient(demo.x, demo.t, axis=0), axis=1)
        n = len(speed)
        assert speed[[0, -1]].max() < 0.02 * speed.max()
        assert np.abs(noisy.x - demo.x).max() < 2e-3
        assert n // 5 < int(np.argmax(speed)) < 4 * n // 5


def test_seeds_give_different_but_repeatable_demonstrations() -> None:
    task = get_task("katana_brick")
    a, b, c = task.demonstrations(seed=1), task.demonstrations(seed=1), task.demonstrations(seed=2)
    np.testing.assert_array_equal(a[0].x, b[0].x)
    assert a[0].x.shape != c[0].x.shape or not np.allclose(a[0].x, c[0].x)


def test_task_objects_and_target() -> None:
    task = get_task("katana_brick")
    names = {o.name for o in task.objects}
    assert "brick" in names and any(n.startswith("container") for n in names)
    assert {o.name for o in get_task("icub_pingpong").objects} == {"ball"}
    assert {"thin_box", "table"} <= {o.name for o in get_task("hoap3_box").objects}


def test_unknown_task_names_the_known_ones() -> None:
    with pytest.raises(UnknownTaskError, match="known tasks: hoap3_box, icub_pingpong, katana"):
        get_task("juggling")


def test_a_path_out_of_reach_names_the_sample_and_the_distance() -> None:
    kinematics = Kinematics(get_robot("hoap3"))
    goal = get_task("hoap3_box").goal
    x = np.linspace(goal, goal + [0.5, 0.0, 0.0], 11)  # ends 0.5 m further out
    with pytest.raises(UnreachableError, match=r"demonstration 7, sample \d+ \(t = [\d.]+ s\)"):
        joint_path(kinematics, x, label=7, t=np.arange(11) * 0.02, restarts=3)
    try:
        joint_path(kinematics, x, label=7, t=np.arange(11) * 0.02, restarts=3)
    except UnreachableError as error:
        message = str(error)
    assert "mm away" in message and "\n" not in message
    sample = int(message.split("sample ")[1].split()[0])
    assert 0 < sample <= 10
