"""Teach in the lock-step simulator, extract, learn: for each of the paper's arms.

Real processes: the bus hub, `attractor simulator --lockstep`, `attractor teach`, and
`attractor demos-from-log`; then a small fit of the extracted demonstrations.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from shared.bus.lifecycle import wait_for_services
from shared.ds import FitOptions, fit
from shared.ds.demos import Demonstration, load_demos
from shared.ds.region import RegionOptions
from shared.launch.environment import REPO
from shared.robots.demo_paths import PathNoise
from shared.robots.tasks import get_task
from shared.teach.paths import resample

DEMOS = 3
DT = 0.02


def run_cli(env: dict, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "shared.cli", *args],
        env=env,
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=300,
    )


def taught_paths(task_name: str) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """What `attractor teach --task` plays: the paths without sample noise, at 50 Hz, in
    the target's frame."""
    task = get_task(task_name)
    turn = Rotation.from_quat(task.target_orientation)
    paths = {}
    demos = task.demonstrations(n_demos=DEMOS, dt=DT, noise=PathNoise(sample=0.0))
    for demo in demos:
        t, x = resample(demo, DT)
        paths[demo.label] = (t, turn.inv().apply(x - task.target_position))
    return paths


@pytest.mark.parametrize("task_name", ["katana_brick", "hoap3_box", "icub_pingpong"])
def test_teach_then_extract_returns_the_path_and_fit_learns_it(
    task_name, procs, env, bus, hub, tmp_path: Path
) -> None:
    robot = get_task(task_name).robot
    procs.spawn(
        ["-m", "services.simulator", "--robot", robot, "--task", task_name, "--lockstep"],
        env,
        "sim",
    )
    assert wait_for_services(bus, ["simulator"], timeout_s=30), procs.log("sim")

    rec, summary = tmp_path / "rec.mcap", tmp_path / "taught.json"
    taught = run_cli(env, "teach", "--task", task_name, "--demos", str(DEMOS), "--out", str(rec),
                     "--json", str(summary))  # fmt: skip
    assert taught.returncode == 0, taught.stderr[-2000:]
    report = json.loads(summary.read_text())
    assert [d["label"] for d in report["demonstrations"]] == list(range(1, DEMOS + 1))

    csv = tmp_path / "demos.csv"
    extracted = run_cli(env, "demos-from-log", str(rec), "--robot", robot, "--target-frame",
                        "target", "--out", str(csv))  # fmt: skip
    assert extracted.returncode == 0, extracted.stderr
    demos = load_demos(csv)

    paths = taught_paths(task_name)
    assert [d.label for d in demos] == sorted(paths)
    for demo in demos:
        t, x = paths[demo.label]
        assert abs(demo.t[-1] - t[-1]) < 0.021  # the last tick at or past the path's end
        reference = np.column_stack([np.interp(demo.t, t, x[:, i]) for i in range(3)])
        distance = np.linalg.norm(demo.x - reference, axis=1)
        assert distance.max() < 1e-3, f"demonstration {demo.label}: {distance.max() * 1e3:.2f} mm"

    # A small fit, to stay fast: every second sample, a coarser region mesh, first K.
    small = [Demonstration(t=d.t[::2], x=d.x[::2], label=d.label) for d in demos]
    options = FitOptions(
        k_max=6, select_k=False, region=RegionOptions(mesh_per_dim=6), random_state=0
    )
    model = fit(small, options)
    assert model.report.passed, model.report.summary()
    assert model.report.locally_stable
    assert model.report.converged_fraction == 1.0


def test_teach_refuses_bad_input_with_one_line(tmp_path: Path, capsys) -> None:
    """Checked before the bus is touched: no simulator needed (run in-process: fast)."""
    from shared.cli.main import main

    out = tmp_path / "rec.mcap"
    paths = tmp_path / "paths.csv"
    far = np.linspace([0.15, -0.15, 0.26], [0.9, -0.15, 0.26], 12)
    paths.write_text("demo,t,x1,x2,x3\n" + "".join(
        f"1,{0.1 * i},{p[0]},{p[1]},{p[2]}\n" for i, p in enumerate(far)))  # fmt: skip
    cases = [
        (["--task", "juggling"], "unknown task 'juggling'; known tasks: hoap3_box, icub_pingpong"),
        (["--robot", "r2d2", "--paths", str(paths)], "unknown robot 'r2d2'; known robots:"),
        (["--task", "katana_brick", "--robot", "icub"], "task 'katana_brick' is for robot"),
        (["--robot", "hoap3", "--paths", str(paths)], "hoap3: demonstration 1, sample "),
    ]
    for args, message in cases:
        assert main(["teach", *args, "--out", str(out)]) == 2
        lines = capsys.readouterr().err.strip().splitlines()
        assert len(lines) == 1 and message in lines[0], lines
    assert "mm away" in lines[0]
    assert not out.exists()
