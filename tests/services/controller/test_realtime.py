"""The controller on its 50 Hz timer with the real-time simulator (KATANA), over real Zenoh:
state loss, hot swap of a model served over the bus, and a bad model at run time.

The test process plays the trainer: it serves model files on `models/{name}/{ref}` and
announces versions with the distribution module the trainer uses.
"""

from __future__ import annotations

import os
import signal
import time

import pytest

from shared.distribution import ModelAnnouncer, ServedModel, serve_models
from tests.support.controller_stack import ControllerStack

PERIOD_NS = 20_000_000


@pytest.fixture(scope="module")
def realtime(tmp_path_factory, arm_models):
    task, model, _ = arm_models["katana"]
    served: dict[tuple[str, str], bytes] = {("reach", "1"): model.dumps().encode()}
    aliases = {"prod": "1"}  # as the trainer does, the reply names the version behind it

    def lookup(name: str, ref: str) -> ServedModel | bytes | None:
        version = aliases.get(ref, ref)
        content = served.get((name, version))
        return ServedModel(content, int(version)) if content and version.isdigit() else content

    with ControllerStack("katana", tmp_path_factory.mktemp("realtime")) as stack:
        queryable = serve_models(stack.bus, lookup)
        stack.start_hub()
        stack.start_simulator()
        stack.displace_to(task.q_goal)  # the demonstrations' branch, as after teaching
        stack.goal_offset = task.goal - task.target
        stack.set_target(task.target)
        stack.start_controller("--model", "reach@prod")
        try:
            yield stack, task, served, ModelAnnouncer(stack.bus)
        finally:
            queryable.undeclare()


def test_hot_swap_mid_run_misses_no_tick(realtime) -> None:
    stack, task, served, announcer = realtime
    q0 = task.starts(1, seed=5)[0]
    stack.wait_status(lambda s: s.state == "converged", time.time_ns(), timeout_s=30)
    # From the start the label names the version behind the alias.
    assert stack.trace.commands[-1].model == "reach@1"
    assert stack.trace.statuses[-1].model == "reach@1"
    stack.displace_to(q0)
    time.sleep(0.3)  # moving
    served[("reach", "2")] = served[("reach", "1")]
    swapped_at = time.time_ns()
    announcer.announce("reach", 2, "aliased", alias="prod")
    stack.wait_status(lambda s: s.model == "reach@2", swapped_at, timeout_s=10)
    commands = [c for c in stack.trace.commands if c.header.stamp_ns > swapped_at - 10 * PERIOD_NS]
    labels = [c.model for c in commands]
    i = labels.index("reach@2")
    assert set(labels[:i]) == {"reach@1"} and set(labels[i:]) == {"reach@2"}
    # The swap went in between two consecutive ticks: the last command of the old model
    # and the first of the new one are less than two periods apart (on this loaded
    # machine a deadline is missed every few seconds at random, so only this one
    # interval is checked, not the run's missed-tick count).
    old, new = commands[i - 1], commands[i]
    assert new.header.seq == old.header.seq + 1
    assert new.header.stamp_ns - old.header.stamp_ns < 2 * PERIOD_NS
    assert any(any(c.velocities) for c in commands[i:]), "the new model does not drive"
    reached = stack.wait_status(lambda s: s.state == "converged", swapped_at, timeout_s=30)
    assert reached.model == "reach@2"


def test_a_bad_model_at_run_time_holds_and_says_why(realtime) -> None:
    stack, task, served, announcer = realtime
    served[("reach", "3")] = b"{not json"
    sent = time.time_ns()
    announcer.announce("reach", 3, "aliased", alias="prod")
    status = stack.wait_status(lambda s: s.state == "error", sent, timeout_s=10)
    assert "model reach@3" in status.detail and "not JSON" in status.detail
    stack.displace_to(task.starts(1, seed=6)[0])
    time.sleep(0.3)
    later = [c for c in stack.trace.commands if c.header.stamp_ns > status.header.stamp_ns]
    assert later and all(not any(c.velocities) for c in later), "the robot did not hold"
    log = stack.controller.log()
    assert log.count("model reach@3 cannot be used") == 1
    # A good version again: it drives again.
    sent = time.time_ns()
    announcer.announce("reach", 2, "aliased", alias="prod")
    stack.wait_status(lambda s: s.state == "converged" and s.model == "reach@2", sent, 30)


def test_state_loss_gives_zero_within_three_ticks_and_resumes(realtime) -> None:
    stack, task, _, _ = realtime
    stack.wait_status(lambda s: s.state == "converged", time.time_ns(), timeout_s=30)
    stack.displace_to(task.starts(1, seed=8)[0])
    time.sleep(0.25)  # moving
    os.kill(stack.simulator.pid, signal.SIGSTOP)
    try:
        stopped = time.time_ns()
        time.sleep(0.5)
        last = max(s.header.stamp_ns for s in stack.trace.states)
        status = stack.wait_status(lambda s: s.state == "stale", stopped)
        assert "no joint state for" in status.detail
    finally:
        os.kill(stack.simulator.pid, signal.SIGCONT)
    answering_last = [c for c in stack.trace.commands if c.state_stamp_ns == last]
    moving = [c for c in answering_last if any(c.velocities)]
    # The rule is "no state for more than 3 periods": the ticks within 3 periods of the
    # state's arrival move, so 3 of them, or 4 when the state arrived during a tick and
    # that tick answered it too. From the state's stamp, a period more for transport.
    assert 1 <= len(moving) <= 4, f"{len(moving)} ticks moved on the last state"
    late = max(c.header.stamp_ns for c in moving) - last
    assert late < 4 * PERIOD_NS, f"moved {late / 1e6:.1f} ms after the last state"
    assert len(answering_last) > len(moving), "never commanded zero"
    assert not any(answering_last[-1].velocities)
    resumed = time.time_ns()
    stack.wait_status(lambda s: s.state in ("running", "fallback", "converged"), resumed)
    assert any(any(c.velocities) for c in stack.trace.commands if c.state_stamp_ns > last)
