"""Demonstrations from a recording: the end effector's positions in the target's frame
(the paper's Fig. 23: a task is encoded in the frame moving with the target), cut at the
teaching markers (`teach/{robot}/demo`, docs/notes/robots.md).

Each demonstration holds the `ee_pose` samples stamped from its start marker to its end
marker, both included; a stamp seen twice (lock-step re-sends a waiting tick) counts
once. Each sample is expressed in the target pose of the latest stamp at or before it
(the first one when none is earlier): x = R^T (p - t).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from shared.bus.mcap_log import LoggedMessage, read_log
from shared.bus.messages import DemoMarker, PoseInFrameMessage
from shared.ds.demos import Demonstration


class RecordingError(ValueError):
    """A recording that lacks what the extraction needs; one line naming what is missing."""


@dataclass(frozen=True)
class Stamped:
    stamp_ns: np.ndarray  # (n,)
    position: np.ndarray  # (n, 3)
    orientation: np.ndarray  # (n, 4) x, y, z, w


def _names_under(messages: list[LoggedMessage], middle: str, last: str) -> list[str]:
    """Names N of topics .../{middle}/N/{last} in the recording."""
    found = set()
    for m in messages:
        parts = m.topic.split("/")
        if len(parts) >= 3 and parts[-3] == middle and parts[-1] == last:
            found.add(parts[-2])
    return sorted(found)


def _poses(messages: list[LoggedMessage], suffix: str) -> Stamped:
    by_stamp: dict[int, PoseInFrameMessage] = {}
    for m in messages:
        if m.topic.endswith(suffix) and isinstance(m.message, PoseInFrameMessage):
            by_stamp.setdefault(m.message.header.stamp_ns, m.message)
    stamps = np.array(sorted(by_stamp), dtype=np.int64)
    poses = [by_stamp[s].pose for s in stamps]
    return Stamped(
        stamp_ns=stamps,
        position=np.array([[p.position.x, p.position.y, p.position.z] for p in poses]).reshape(
            -1, 3
        ),
        orientation=np.array(
            [[p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w] for p in poses]
        ).reshape(-1, 4),
    )


def _segments(messages: list[LoggedMessage], robot: str, path: Path) -> list[tuple[int, int, int]]:
    """(demo, start stamp, end stamp) in the order the demonstrations were taught."""
    starts: dict[int, int] = {}
    segments = []
    for m in messages:
        marker = m.message
        if not (m.topic.endswith(f"/teach/{robot}/demo") and isinstance(marker, DemoMarker)):
            continue
        if marker.event == "start":
            starts[marker.demo] = marker.header.stamp_ns
        elif marker.demo in starts:
            segments.append((marker.demo, starts.pop(marker.demo), marker.header.stamp_ns))
    if not segments:
        raise RecordingError(
            f"{path}: no complete demonstration of {robot} (no start and end markers on "
            f"teach/{robot}/demo; record with `attractor teach`)"
        )
    return segments


def demos_from_log(path: str | Path, robot: str, target: str) -> list[Demonstration]:
    """The demonstrations of `robot` in the frame of `target`; RecordingError when the
    recording lacks the robot's poses, the target's poses or the markers."""
    path = Path(path)
    if not path.is_file():
        raise RecordingError(f"{path}: no such file")
    messages, report = read_log(path)
    if report.messages == 0:
        raise RecordingError(f"{path}: no messages (not an MCAP recording, or empty)")
    ee = _poses(messages, f"/robots/{robot}/ee_pose")
    if len(ee.stamp_ns) == 0:
        robots = ", ".join(_names_under(messages, "robots", "ee_pose")) or "none"
        raise RecordingError(
            f"{path}: no robots/{robot}/ee_pose messages; robots recorded: {robots}"
        )
    frame = _poses(messages, f"/targets/{target}/pose")
    if len(frame.stamp_ns) == 0:
        targets = ", ".join(_names_under(messages, "targets", "pose")) or "none"
        raise RecordingError(
            f"{path}: no targets/{target}/pose messages; targets recorded: {targets}"
        )
    demos = []
    for demo, start, end in _segments(messages, robot, path):
        inside = (ee.stamp_ns >= start) & (ee.stamp_ns <= end)
        if inside.sum() < 2:
            raise RecordingError(
                f"{path}: demonstration {demo} has {inside.sum()} ee_pose samples of {robot}"
            )
        stamps, p = ee.stamp_ns[inside], ee.position[inside]
        which = np.clip(np.searchsorted(frame.stamp_ns, stamps, side="right") - 1, 0, None)
        R = Rotation.from_quat(frame.orientation[which])
        x = R.inv().apply(p - frame.position[which])
        demos.append(Demonstration(t=(stamps - start) / 1e9, x=x, label=demo))
    return demos
