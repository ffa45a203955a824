"""Bad input at start-up: one clear line naming the problem, exit code 2, no traceback."""

from __future__ import annotations

import numpy as np

from shared.ds import Demonstration, FitOptions, fit
from tests.services.controller.startup import assert_start_up_error


def test_bad_start_up_input_exits_2_with_one_line(tmp_path) -> None:
    not_json = tmp_path / "broken.json"
    not_json.write_text("{")
    t = np.linspace(0, 1, 50)
    planar = tmp_path / "planar.json"
    fit(
        [
            Demonstration(t=t, x=np.c_[(1 - t) * a, (1 - t) * b])
            for a, b in [(1, 0.2), (0.8, 0.4), (1.1, 0.1)]
        ],
        FitOptions(k_max=2, select_k=False, random_state=0),
    ).save(planar)
    cases = {
        "unknown robot 'r2d2'; known robots:": [
            "--robot",
            "r2d2",
            "--model-file",
            str(not_json),
        ],
        "not JSON": ["--robot", "katana", "--model-file", str(not_json)],
        "has dimension 2; a Cartesian task needs 3": [
            "--robot",
            "katana",
            "--model-file",
            str(planar),
        ],
        "give one of --model-file PATH or --model NAME@ALIAS": ["--robot", "katana"],
        "no model nosuch@prod on the bus": [
            "--robot",
            "katana",
            "--model",
            "nosuch@prod",
            "--fetch-timeout",
            "0.5",
        ],
    }
    for expected, args in cases.items():
        assert_start_up_error(args, expected)


def test_flags_after_a_robot_are_its_own_and_before_any_robot_everyones() -> None:
    import argparse

    from services.controller.main import add_arguments, robot_entries

    parser = argparse.ArgumentParser()
    add_arguments(parser)
    args = parser.parse_args(
        ["--model-file", "shared.json", "--target", "ball"]
        + ["--robot", "katana", "--robot", "hoap3", "--model", "box@prod", "--target", "box"]
    )
    assert robot_entries(args) == [
        {"robot": "katana", "model": None, "model_file": "shared.json", "target": "ball"},
        {"robot": "hoap3", "model": "box@prod", "model_file": None, "target": "box"},
    ]
