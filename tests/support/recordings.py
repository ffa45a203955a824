"""Real MCAP recordings written for tests: a taught katana with markers and a moving
target, and a robot's joint states at a fixed period."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from shared.bus.keys import Keys
from shared.bus.mcap_log import LogWriter
from shared.bus.messages import (
    DemoMarker,
    EndEffectorPose,
    Header,
    JointState,
    Pose,
    Quaternion,
    TargetPose,
    Vector3,
)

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


def record_joint_states(
    path: Path, robot: str, names: list[str], positions: list[list[float]], period_ns: int
) -> Path:
    """A real MCAP recording of `robot`'s joint states, one every `period_ns` from t = 1 s."""
    keys = Keys()
    with LogWriter(path) as writer:
        for i, q in enumerate(positions):
            t = 1_000_000_000 + i * period_ns
            state = JointState(header=Header(stamp_ns=t), names=names, position=q)
            writer.write(
                keys.joint_state(robot),
                state.model_dump_json().encode(),
                log_time_ns=t,
                publish_time_ns=t,
                message_type=JointState,
            )
    return path
