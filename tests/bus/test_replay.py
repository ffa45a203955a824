"""Replay as a real process: the exact recorded sequence, with its timing."""

from __future__ import annotations

import contextlib
import queue
import time

from shared.bus.mcap_log import LogWriter
from shared.bus.messages import JointState, JointVelocityCommand


def _write(path, keys):
    """60 messages over 0.6 s on two topics, irregular gaps; returns (topic, data, offset)."""
    rows = []
    t0 = 1_800_000_000_000_000_000
    with LogWriter(path) as writer:
        for i in range(60):
            offset_ns = i * 10_000_000 + (3_000_000 if i % 7 == 0 else 0)
            if i % 3:
                m = JointState(
                    header={"stamp_ns": t0 + offset_ns, "seq": i}, names=["a"], position=[i]
                )
                topic, mtype = keys.joint_state("r"), JointState
            else:
                m = JointVelocityCommand(
                    header={"stamp_ns": t0 + offset_ns, "seq": i},
                    names=["a"],
                    velocities=[-i],
                    state_stamp_ns=i,
                )
                topic, mtype = keys.command("r"), JointVelocityCommand
            data = m.model_dump_json().encode()
            writer.write(
                topic,
                data,
                log_time_ns=t0 + offset_ns,
                publish_time_ns=t0 + offset_ns,
                message_type=mtype,
            )
            rows.append((topic, data, offset_ns / 1e9))
    return rows


def _collect(bus):
    received: queue.SimpleQueue = queue.SimpleQueue()
    own_log = bus.keys.log("replay")  # the replayer's own log lines are not the recording's

    def take(s) -> None:
        if str(s.key_expr) != own_log:
            received.put((str(s.key_expr), s.payload.to_bytes(), time.monotonic()))

    sub = bus.subscribe_raw(bus.keys.everything(), take)
    return received, sub


def _drain(received, n, timeout=15.0):
    out, deadline = [], time.monotonic() + timeout
    while len(out) < n and time.monotonic() < deadline:
        with contextlib.suppress(queue.Empty):
            out.append(received.get(timeout=0.2))
    return out


def test_replay_reproduces_sequence_and_timing(procs, env, bus, hub, tmp_path):
    path = tmp_path / "in.mcap"
    rows = _write(path, bus.keys)
    received, _sub = _collect(bus)
    replayer = procs.spawn(["-m", "shared.cli", "replay", str(path)], env, "replay")
    got = _drain(received, len(rows))
    replayer.wait(20)
    assert replayer.returncode == 0, procs.log("replay")
    assert [(t, d) for t, d, _ in got] == [(t, d) for t, d, _ in rows]  # byte for byte
    start = got[0][2]
    errors = [abs((g[2] - start) - r[2]) for g, r in zip(got, rows, strict=True)]
    # Timing within a tolerance generous enough for a loaded machine.
    assert max(errors) < 0.25, f"worst timing error {max(errors):.3f} s"
    assert got[-1][2] - start > 0.5  # it did not just blast everything


def test_replay_max_with_topic_filter(procs, env, bus, hub, tmp_path):
    path = tmp_path / "in.mcap"
    rows = _write(path, bus.keys)
    received, _sub = _collect(bus)
    wanted = bus.keys.command("r")
    replayer = procs.spawn(
        [
            "-m",
            "shared.cli",
            "replay",
            str(path),
            "--max",
            "--topics",
            bus.keys.key("robots/*/command"),
        ],
        env,
        "replay",
    )
    expected = [(t, d) for t, d, _ in rows if t == wanted]
    got = _drain(received, len(expected))
    replayer.wait(20)
    assert replayer.returncode == 0, procs.log("replay")
    assert [(t, d) for t, d, _ in got] == expected
    assert _drain(received, 1, timeout=0.3) == []  # and nothing else
