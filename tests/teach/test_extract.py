"""Demonstrations from a recording: cut at the markers, expressed in the target's frame."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from shared.bus.mcap_log import LogWriter
from shared.bus.messages import (
    DemoMarker,
    EndEffectorPose,
    Header,
    Pose,
    Quaternion,
    TargetPose,
    Vector3,
)
from shared.teach.extract import RecordingError, demos_from_log

ROOT = Path(__file__).resolve().parents[2]
MS = 1_000_000


def _pose(p, q=(0.0, 0.0, 0.0, 1.0)) -> Pose:
    return Pose(
        position=Vector3(x=p[0], y=p[1], z=p[2]),
        orientation=Quaternion(x=q[0], y=q[1], z=q[2], w=q[3]),
    )


def write_recording(path: Path, *, with_markers: bool = True) -> dict:
    """Two demonstrations of katana (12 states 20 ms apart), with a target turned 90 degrees about z
    that moves once between them; one state is sent twice (a lock-step re-send)."""
    rng = np.random.default_rng(0)
    turn = Rotation.from_euler("z", 90, degrees=True)
    truth = {}
    with LogWriter(path) as log:

        def put(topic, message, stamp):
            data = message.model_dump_json().encode()
            kind = type(message)
            log.write(f"attractor/{topic}", data, log_time_ns=stamp, publish_time_ns=stamp,
                      message_type=kind)  # fmt: skip

        stamp = 0
        for demo, target in ((1, (0.3, 0.0, 0.1)), (2, (0.4, 0.1, 0.1))):
            put("targets/box/pose", TargetPose(header=Header(stamp_ns=stamp, frame_id="world"),
                pose=_pose(target, turn.as_quat())), stamp)  # fmt: skip
            for _ in range(3):  # before the demonstration: not part of it
                put("robots/katana/ee_pose", EndEffectorPose(header=Header(stamp_ns=stamp),
                    pose=_pose(rng.normal(size=3))), stamp)  # fmt: skip
                stamp += 20 * MS
            if with_markers:
                put("teach/katana/demo", DemoMarker(header=Header(stamp_ns=stamp), robot="katana",
                    demo=demo, event="start"), stamp)  # fmt: skip
            start, points = stamp, []
            for k in range(12):
                p = np.array(target) + turn.apply([0.1 - 0.01 * k, 0.005 * k, 0.0])
                points.append(turn.inv().apply(p - target))
                message = EndEffectorPose(header=Header(stamp_ns=stamp), pose=_pose(p))
                put("robots/katana/ee_pose", message, stamp)
                if k == 2:
                    put("robots/katana/ee_pose", message, stamp + 1)  # re-sent, same stamp
                end = stamp
                stamp += 20 * MS
            if with_markers:
                put("teach/katana/demo", DemoMarker(header=Header(stamp_ns=end), robot="katana",
                    demo=demo, event="end"), end)  # fmt: skip
            truth[demo] = (start, np.array(points))
    return truth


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
    run = [sys.executable, "-m", "cli", "demos-from-log", str(path), "--robot"]
    ok = subprocess.run([*run, "katana", "--target-frame", "box", "--out", str(out)],
                        cwd=ROOT, capture_output=True, text=True)  # fmt: skip
    assert ok.returncode == 0, ok.stderr
    assert [d.label for d in load_demos(out)] == [1, 2]
    bad = subprocess.run([*run, "hoap3", "--target-frame", "box", "--out", str(out)],
                         cwd=ROOT, capture_output=True, text=True)  # fmt: skip
    assert bad.returncode == 2
    assert bad.stderr.strip().splitlines() == [
        f"error: {path}: no robots/hoap3/ee_pose messages; robots recorded: katana"
    ]
