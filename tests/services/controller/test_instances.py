"""Several robots of one kind in one controller (`--robot KIND:NAME`), sharing a model."""

from __future__ import annotations

import argparse

import numpy as np
import pytest

from services.controller.main import StartupError, add_arguments, build, robot_kind_and_name


def _args(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    add_arguments(parser)
    return parser.parse_args(argv)


@pytest.fixture(scope="module")
def model_file(tmp_path_factory):
    """A small 3-D model (straight reaches to the origin): what the flags need to load."""
    from shared.ds import Demonstration, FitOptions, fit

    t = np.linspace(0, 1, 50)[:, None]
    starts = [(0.1, 0.02, 0.03), (0.08, 0.04, 0.0), (0.11, 0.01, 0.05)]
    demos = [Demonstration(t=t[:, 0], x=(1 - t) * np.array(s)) for s in starts]
    path = tmp_path_factory.mktemp("model") / "reach.json"
    fit(demos, FitOptions(k_max=2, select_k=False, random_state=0)).save(path)
    return path


def test_kind_and_name():
    assert robot_kind_and_name("katana") == ("katana", "katana")
    assert robot_kind_and_name("katana:left") == ("katana", "left")
    for bad in ("katana:", ":left", "katana:a/b", "katana:*"):
        with pytest.raises(StartupError, match="KIND:NAME"):
            robot_kind_and_name(bad)


def test_instances_of_one_kind_share_one_policy_and_are_spaced(model_file):
    argv = [
        "--model-file",
        str(model_file),
        "--robot",
        "hoap3:a",
        "--robot",
        "hoap3:b",
        "--no-batch",
    ]
    args = _args(argv)
    slots, _, policies, _ = build(args)
    assert [s.name for s in slots] == ["a", "b"]
    assert policies[0] is policies[1]  # one model file, one policy: batched in a tick
    ya, yb = (s.controller.spec.base_position[1] for s in slots)
    assert yb - ya == pytest.approx(args.spacing)
    assert args.batch is False and _args(argv[:-1]).batch is True
    assert args.timer == "deadline" and _args([*argv, "--timer", "sleep"]).timer == "sleep"


def test_two_robots_under_one_bus_name_are_refused(model_file):
    with pytest.raises(StartupError, match="named twice"):
        build(
            _args(["--model-file", str(model_file), "--robot", "hoap3", "--robot", "katana:hoap3"])
        )
