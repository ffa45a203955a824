"""Kill -9 of each service, and of the hub, during one run of `attractor up --restart
on-failure` with the katana following a circling target: the others go on, `up` reports
the death with its last lines and restarts the service, and the loop resumes by itself.

Real processes on a bus of their own, in real time (as `attractor up` runs). The tests
run in order on one stack; each prints what it measured (pytest -s): time to detect, to
resume, messages lost. No assertion is on how long something took.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import psutil
import pytest

from shared.bus.defaults import DEFAULT_FLUSH_INTERVAL_S
from shared.bus.lifecycle import alive_services
from shared.bus.mcap_log import read_log
from shared.bus.session import Bus
from shared.bus.settings import BusSettings
from shared.launch.robot_stack import REST_RAD_S
from shared.launch.trainer_client import TrainerClient
from shared.sim.commands import COMMAND_TIMEOUT_NS
from tests.support.reaching import reaching_demos
from tests.support.small_demos import quick_options_json
from tests.support.up_run import MODEL, UpRun, gaps, seq_lost, since, wait_for

MOVING = ("running", "fallback")  # the arm following the model
SERVICES = ["bus", "recorder", "trainer", "simulator", "tracker", "controller", "viewer"]
FIGURES: dict[str, dict] = {}
UNTOUCHED: dict[str, int] = {}  # the first recording as the killed recorder left it


@pytest.fixture(scope="module")
def up(module_procs, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("up")
    run = UpRun(module_procs, tmp, "--restart", "on-failure", "--scenario", "circle")
    with TrainerClient(run.trainer_url) as trainer:
        dataset = trainer.upload(MODEL, reaching_demos())
        job = trainer.wait_job(trainer.train(dataset, MODEL, quick_options_json()))
        trainer.set_alias(MODEL, "production", job["version"])
    run.label = f"{MODEL}@{job['version']}"
    wait_for(lambda: _following(run, 0), "the arm following the model", run.log)
    run.tree.sample()
    yield run
    run.stop()
    print("\nfaults measured:", *(f"  {k}: {v}" for k, v in FIGURES.items()), sep="\n")


def _following(run: UpRun, after_ns: int):
    """The first status after `after_ns` of the arm moving with the model in use."""
    return run.watch.first(
        run.watch.statuses, after_ns, lambda s: s.state in MOVING and s.model == run.label
    )


@dataclass(frozen=True)
class Restart:
    died_ns: int  # when `up` reported the death (the log's time)
    alive_ns: int  # when it said the new process was alive
    figures: dict  # both, in seconds from the kill


def _death_and_restart(run: UpRun, service: str, killed: int) -> Restart:
    """The launcher's account of a death: reported with its last lines, a restart
    scheduled and done, the new process alive."""
    died = run.wait_logged(f"SERVICE DIED: {service} ", killed)
    log = run.log()
    assert "was killed by SIGKILL" in log and "Its last lines:" in log
    assert run.wait_logged(f"restarting {service} in 1.0 s", killed)
    alive = run.wait_logged(f"{service} is alive again", killed)
    run.tree.sample()
    return Restart(
        died, alive, {"detected_s": since(killed, died), "alive_again_s": since(killed, alive)}
    )


def _record(name: str, figures: dict) -> None:
    FIGURES[name] = figures
    print(f"\n{name}: {figures}")


def test_a_killed_simulator_makes_the_controller_stale_then_the_loop_resumes(up):
    w = up.watch
    killed = up.kill9("simulator")
    stale = wait_for(
        lambda: w.first(w.statuses, killed, lambda s: s.state == "stale"), "stale", up.log
    )
    restart = _death_and_restart(up, "simulator", killed)
    # The loop resumes by itself: the controller answers the new simulator's states.
    resumed = wait_for(
        lambda: w.first(w.commands, killed, lambda c: c.state_stamp_ns > killed),
        "an answer",
        up.log,
    )
    moving = wait_for(lambda: _following(up, resumed.at_ns), "moving again", up.log)
    # While the simulator was gone, every command the controller sent was zero.
    between = [c for c in w.after(w.commands, killed) if c.state_stamp_ns <= killed]
    held = [c for c in between if c.header.stamp_ns > stale.message.header.stamp_ns]
    assert all(v == 0.0 for c in held for v in c.velocities)
    no_state = gaps(w.states, killed - 10**9, resumed.at_ns, longer_than_s=0.1)
    _record(
        "simulator",
        restart.figures
        | {
            "stale_status_s": since(killed, stale.at_ns),
            "stale_detail": stale.message.detail,
            "zero_commands_while_gone": len(held),
            "joint_state_gap_s": round(max(no_state, default=0.0), 3),
            "loop_resumed_s": since(killed, resumed.at_ns),
            "moving_again_s": since(killed, moving.at_ns),
            "commands_lost": seq_lost(w.commands, killed - 10**9, resumed.at_ns),
        },
    )


def test_a_killed_trainer_is_restarted_with_its_models_and_the_loop_goes_on(up):
    killed = up.kill9("trainer")
    restart = _death_and_restart(up, "trainer", killed)
    with TrainerClient(up.trainer_url) as trainer:
        version = int(up.label.rsplit("@", 1)[1])
        assert trainer.version(MODEL, version)["passed"]
    after = wait_for(lambda: _following(up, restart.alive_ns), "moving", up.log)
    _the_loop_went_on(up, "trainer", restart, killed, after.at_ns)


def _the_loop_went_on(
    up: UpRun, name: str, restart: Restart, killed: int, end: int, **figures: object
) -> None:
    """From the kill to `end`: no command of the controller lost, and no status of it
    stale or idle (it kept its state, target and model); the pauses are shown."""
    w = up.watch
    lost = seq_lost(w.commands, killed, end)
    pauses = gaps(w.commands, killed, end, longer_than_s=0.1)
    window = [s.message.state for s in w.statuses if killed < s.at_ns <= end]
    held = [state for state in window if state in ("stale", "idle")]
    _record(
        name,
        restart.figures
        | figures
        | {"command_gaps_over_0.1s": pauses, "commands_lost": lost, "stale_or_idle": len(held)},
    )
    assert lost == 0 and held == []


def test_a_killed_controller_leaves_the_arm_held_then_a_new_one_takes_over(up):
    w = up.watch

    def speed_last_second() -> float:
        second = time.time_ns() - 10**9
        return max((abs(v) for s in w.after(w.states, second) for v in s.velocity), default=0.0)

    # Killed while it follows the target (a previous fault may have left it at rest).
    moving_before = wait_for(
        lambda: (v := speed_last_second()) > REST_RAD_S and v, "the arm moving", up.log
    )
    killed = up.kill9("controller")
    restart = _death_and_restart(up, "controller", killed)
    # The new controller's: after the death was seen, nothing of the old one is in flight.
    # Its first command ends the hold, whatever it says (a fallback, say); the loop has
    # resumed once it commands with the model.
    first_new = wait_for(
        lambda: w.first(w.commands, restart.died_ns, lambda c: True), "commands", up.log
    )
    resumed = wait_for(
        lambda: w.first(w.commands, restart.died_ns, lambda c: c.model == up.label),
        "commands with the model",
        up.log,
    )
    moving = wait_for(lambda: _following(up, resumed.at_ns), "moving again", up.log)
    # The simulator holds the arm once the last command is older than its timeout.
    settled = killed + COMMAND_TIMEOUT_NS + 200_000_000
    held = [
        s
        for s in w.states
        if settled < s.message.header.stamp_ns < first_new.message.header.stamp_ns
    ]
    assert held, "no joint state while the controller was gone"
    first = held[0].message.position
    drift = max(abs(a - b) for s in held for a, b in zip(s.message.position, first, strict=True))
    speed = max(abs(v) for s in held for v in s.message.velocity)
    # Holding as the simulator's own test has it: every joint slower than 0.01 rad/s (it
    # was following the circling target before); the drift under gravity is reported.
    assert moving_before > REST_RAD_S and speed < REST_RAD_S, (moving_before, speed)
    _record(
        "controller",
        restart.figures
        | {
            "held_states": len(held),
            "drift_rad": round(drift, 6),
            "max_speed_rad_s": round(speed, 6),
            "speed_before_rad_s": round(moving_before, 4),
            "command_gap_s": round(
                max(gaps(w.commands, killed - 10**9, moving.at_ns, longer_than_s=0.1), default=0), 3
            ),
            "loop_resumed_s": since(killed, resumed.at_ns),
            "moving_again_s": since(killed, moving.at_ns),
            "joint_states_lost": seq_lost(w.states, killed - 10**9, moving.at_ns),
        },
    )
    assert seq_lost(w.states, killed - 10**9, moving.at_ns) == 0


def test_a_killed_tracker_is_restarted_and_the_target_moves_again(up):
    w = up.watch
    killed = up.kill9("tracker")
    restart = _death_and_restart(up, "tracker", killed)
    back = wait_for(lambda: w.first(w.targets, killed + 10**8, lambda t: True), "a target", up.log)
    moving = wait_for(lambda: _following(up, back.at_ns), "moving", up.log)
    no_target = gaps(w.targets, killed - 10**9, moving.at_ns, longer_than_s=0.1)
    _the_loop_went_on(
        up,
        "tracker",
        restart,
        killed,
        moving.at_ns,
        target_gap_s=round(max(no_target, default=0), 3),
        target_again_s=since(killed, back.at_ns),
    )


def test_a_killed_viewer_is_restarted_without_its_old_meshcat_server(up):
    helpers = up.helpers_of("viewer")
    assert helpers, "the viewer started no Meshcat server"
    killed = up.kill9("viewer")
    restart = _death_and_restart(up, "viewer", killed)
    assert not [pid for pid in helpers if _running(pid)], helpers
    _the_loop_went_on(up, "viewer", restart, killed, restart.alive_ns)


def test_a_killed_recorder_kept_all_but_its_last_flush_and_a_new_file_is_started(up):
    w = up.watch
    killed = up.kill9("recorder")
    restart = _death_and_restart(up, "recorder", killed)
    second = up.recording.with_name("up-2.mcap")
    assert f"--out {second}" in up.log()
    messages, report = read_log(up.recording)  # the tolerant reader: the file was cut short
    kept = {m.message.header.stamp_ns for m in messages if m.topic.endswith("/joint_state")}
    # What the flush interval allows to be lost, and the wait for the message that
    # triggers the flush (the recorder flushes when one arrives after the interval).
    window_ns = round((DEFAULT_FLUSH_INTERVAL_S + 0.1) * 1e9)
    start_ns = messages[0].log_time_ns
    published = [s.message.header.stamp_ns for s in w.states]
    published = [t for t in published if start_ns < t < killed - window_ns]
    missing = [t for t in published if t not in kept]
    last_kept = max(m.log_time_ns for m in messages)
    UNTOUCHED.update(size=up.recording.stat().st_size, messages=len(messages))
    _record(
        "recorder",
        restart.figures
        | {
            "first_file_damaged": report.damaged,
            "first_file_messages": len(messages),
            "last_kept_before_kill_s": round((killed - last_kept) / 1e9, 3),
            "states_before_the_window": len(published),
            "states_missing_before_the_window": len(missing),
        },
    )
    assert published and missing == [], missing[:10]


def test_the_hub_dies_and_comes_back_and_every_service_reconnects(up):
    w = up.watch
    killed = up.kill9("bus")
    restart = _death_and_restart(up, "bus", killed)
    # A fresh session each time, that meets the others only through the new hub: each
    # service is seen once it has reconnected to it by itself.
    seen: dict[str, int] = {}

    def all_seen() -> bool:
        with Bus.open(BusSettings(connect=[up.endpoint], hub_fallback=False)) as fresh:
            found = alive_services(fresh, timeout_s=0.5)
        now = time.time_ns()
        seen.update({name: now for name in found if name in SERVICES and name not in seen})
        return len(seen) == len(SERVICES)

    wait_for(all_seen, "every service alive through the new hub", lambda: f"{seen}\n{up.log()}")
    last = max(seen.values())
    _the_loop_went_on(
        up,
        "hub",
        restart,
        killed,
        last,
        seen_through_the_new_hub_s={n: since(killed, t) for n, t in seen.items()},
        joint_states_lost=seq_lost(w.states, killed, last),
    )
    assert seq_lost(w.states, killed, last) == 0


def test_ctrl_c_after_the_faults_stops_everything_and_names_the_restarts(up):
    code = up.stop()
    log = up.log()
    assert code == 0, log[-3000:]
    assert [p.pid for p in up.tree.alive()] == [], log[-3000:]
    summary = next(line for line in log.splitlines() if "stack stopped" in line)
    for service in ("simulator", "trainer", "controller", "tracker", "viewer", "recorder", "bus"):
        assert f"{service} 1x" in summary, summary
    # The first recording is as the killed recorder left it; the second one is whole.
    first, _report = read_log(up.recording)
    assert up.recording.stat().st_size == UNTOUCHED["size"] and len(first) == UNTOUCHED["messages"]
    second, report = read_log(up.recording.with_name("up-2.mcap"))
    assert not report.damaged and second
    FIGURES["recorder"]["gap_between_files_s"] = round(
        (second[0].log_time_ns - first[-1].log_time_ns) / 1e9, 3
    )


def _running(pid: int) -> bool:
    try:
        return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False
