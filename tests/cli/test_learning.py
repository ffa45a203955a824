"""The learning commands as a user runs them: real processes, real files."""

import json
import subprocess
import sys

import numpy as np

from shared.launch.environment import REPO

EXAMPLE = REPO / "examples" / "sshape_2d.csv"


def attractor(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "shared.cli", *map(str, args)],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=240,
        env={"PYTHONPATH": str(REPO), "PATH": "/usr/bin:/bin"},
    )


def test_fit_rollout_plot(tmp_path):
    model = tmp_path / "model.json"
    fit = attractor("fit", EXAMPLE, "--out", model, "--json", tmp_path / "fit.json", cwd=tmp_path)
    assert fit.returncode == 0, fit.stderr
    assert "K=" in fit.stderr  # progress, one line per attempt
    assert "chose K=" in fit.stdout
    report = json.loads((tmp_path / "fit.json").read_text())
    assert report["passed"] and report["locally_stable"] and report["k"] > 2

    start = np.loadtxt(EXAMPLE, delimiter=",", skiprows=1)[0, 2:4]
    traj = tmp_path / "traj.csv"
    roll = attractor(
        "rollout",
        model,
        "--start",
        f"{start[0]},{start[1]}",
        "--dt",
        0.02,
        "--steps",
        1500,
        "--out",
        traj,
        "--json",
        tmp_path / "roll.json",
        cwd=tmp_path,
    )
    assert roll.returncode == 0, roll.stderr
    path = np.loadtxt(traj, delimiter=",", skiprows=1)
    assert path.shape == (1501, 5)
    assert json.loads((tmp_path / "roll.json").read_text())["distance_to_attractor"] < 0.5

    figure = tmp_path / "fig.png"
    plot = attractor("plot", model, "--out", figure, "--demos", EXAMPLE, cwd=tmp_path)
    assert plot.returncode == 0, plot.stderr
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bad_input_is_one_clear_line_and_keeps_existing_files(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("demo,t,x1,x2\n1,0,0,0\n1,1,1,1\n")
    model = tmp_path / "model.json"
    model.write_text("precious")
    run = attractor("fit", bad, "--out", model, cwd=tmp_path)
    assert run.returncode == 2
    assert run.stderr.strip().startswith("error:") and "2 samples" in run.stderr
    assert "Traceback" not in run.stderr
    assert model.read_text() == "precious"

    wrong_dim = attractor(
        "rollout",
        model,
        "--start",
        "1,2",
        "--dt",
        0.1,
        "--steps",
        3,
        "--out",
        tmp_path / "t.csv",
        cwd=tmp_path,
    )
    assert (
        wrong_dim.returncode == 2
        and "not JSON" in wrong_dim.stderr
        and "Traceback" not in wrong_dim.stderr
    )


def test_k_max_below_two(tmp_path):
    run = attractor("fit", EXAMPLE, "--out", tmp_path / "m.json", "--k-max", 1, cwd=tmp_path)
    assert run.returncode == 2 and "k_max" in run.stderr and "Traceback" not in run.stderr
