"""Demonstrations from a recording: cut at the markers, expressed in the target's frame."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from shared.launch.environment import REPO
from shared.teach.extract import RecordingError, demos_from_log
from tests.support.recordings import write_recording


def test_demonstrations_in_the_target_frame_between_the_markers(tmp_path: Path) -> None:
    path = tmp_path / "rec.mcap"
    truth = write_recording(path)
    demos = demos_from_log(path, "katana", "box")
    assert [d.label for d in demos] == [1, 2]
    for demo in demos:
        _, points = truth[demo.label]
        np.testing.assert_allclose(demo.x, points, atol=1e-12)
        np.testing.assert_allclose(demo.t, np.arange(12) * 0.02)


@pytest.mark.parametrize(
    ("robot", "target", "markers", "message"),
    [
        ("hoap3", "box", True, "no robots/hoap3/ee_pose messages; robots recorded: katana"),
        ("katana", "ball", True, "no targets/ball/pose messages; targets recorded: box"),
        ("katana", "box", False, "no complete demonstration of katana"),
    ],
)
def test_a_recording_without_what_is_needed_is_one_clear_error(
    tmp_path: Path, robot: str, target: str, markers: bool, message: str
) -> None:
    path = tmp_path / "rec.mcap"
    write_recording(path, with_markers=markers)
    with pytest.raises(RecordingError, match=message):
        demos_from_log(path, robot, target)


def test_cli_writes_the_csv_fit_reads_and_exits_2_on_bad_input(tmp_path: Path) -> None:
    from shared.ds.demos import load_demos

    path = tmp_path / "rec.mcap"
    write_recording(path)
    out = tmp_path / "demos.csv"
    run = [sys.executable, "-m", "shared.cli", "demos-from-log", str(path), "--robot"]
    ok = subprocess.run([*run, "katana", "--target-frame", "box", "--out", str(out)],
                        cwd=REPO, capture_output=True, text=True)  # fmt: skip
    assert ok.returncode == 0, ok.stderr
    assert [d.label for d in load_demos(out)] == [1, 2]
    bad = subprocess.run([*run, "hoap3", "--target-frame", "box", "--out", str(out)],
                         cwd=REPO, capture_output=True, text=True)  # fmt: skip
    assert bad.returncode == 2
    assert bad.stderr.strip().splitlines() == [
        f"error: {path}: no robots/hoap3/ee_pose messages; robots recorded: katana"
    ]
