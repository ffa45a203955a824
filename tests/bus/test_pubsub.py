"""Typed publish / subscribe between real processes."""

from __future__ import annotations

import time

from shared.bus.lifecycle import wait_for_services
from shared.bus.messages import JointState, JointVelocityCommand


def test_typed_exchange_between_processes_without_a_hub(procs, env, bus):
    # No hub is running: the first process to start binds the hub endpoint itself
    # (hub fallback), the other connects to it. No configuration beyond the port.
    key_in, key_out = bus.keys.command("ping"), bus.keys.command("pong")
    procs.spawn(["-m", "tests.support.peer", "echo", key_in, key_out], env, "echo")
    inbox = bus.inbox(key_out)
    assert wait_for_services(bus, ["echo-ready"], timeout_s=20), procs.log("echo")
    publisher = bus.publisher(key_in)
    sent = []
    for i in range(50):
        header = publisher.header()
        message = JointVelocityCommand(
            header=header, names=["a", "b"], velocities=[i, -i], state_stamp_ns=i, model="m@1"
        )
        publisher.put(message)
        sent.append(message)
    received = [inbox.get(timeout=10) for _ in sent]
    assert received == sent  # same types, same values, same order: nothing lost
    assert inbox.get(timeout=0.2) is None


def test_latest_value_keeps_only_the_newest(procs, env, bus, hub):
    key = bus.keys.joint_state("burst")
    latest = bus.latest(key)
    procs.spawn(["-m", "tests.support.peer", "publish", key, "200"], env, "publish")
    assert wait_for_services(bus, ["publish-done"], timeout_s=20), procs.log("publish")
    time.sleep(0.3)  # let the last samples land
    newest = latest.take()
    assert isinstance(newest, JointState)
    assert newest.header.seq == 199 and newest.position == [199.0]
    assert latest.take() is None  # nothing newer since
    assert latest.value == newest  # but the latest value stays readable
