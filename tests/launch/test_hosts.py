"""Across hosts: the hub, the robot's computer (simulator and tracker) and the control
computer (controller) each in a network namespace of its own, cabled to one bridge, and
configured only through the documented ATTRACTOR_* variables. The loop reaches the
target and follows its shift; then, while the arm follows a second shift, the control
computer's cable is pulled for 2 s: the simulator holds the arm once the commands stop
coming, the controller says `stale`, and when the cable is back the loop resumes by
itself and the arm reaches the target.

Real processes (`ip netns exec NS attractor SERVICE`), in real time. The test's own
session is on the bridge too (the root namespace, a fourth host), so it sees what the
services publish. It prints what it measured (pytest -s); the only bounds on time are
the tracker's schedule and deadlines against hangs.
"""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from shared.bench.arms import ArmTask
from shared.bench.runtime.task_model import task_model
from shared.bus.session import Bus
from shared.bus.settings import BusSettings
from shared.launch.demo import DemoOptions, shift_of
from shared.launch.environment import REPO, child_env
from shared.launch.robot_stack import REST_RAD_S
from shared.launch.services import ServiceSpec, StackOptions
from shared.launch.stack import Stack
from shared.launch.supervisor import Running, Supervisor
from shared.robots.icub import cache_dir
from shared.sim.commands import COMMAND_TIMEOUT_NS
from tests.support.netns import Host, Network, unavailable
from tests.support.up_run import ROBOT, Seen, Watch, gaps, since, wait_for

TASK = "katana_brick"
HUB_PORT = 7447  # the hub's host is a machine of its own: the default port is free there
REACH_M = 0.005  # within this of the goal: reached (as `attractor demo` counts it)
SHIFT_TIMES_S = (0.0, 7.0, 12.0)  # the tracker's schedule: from home, a shift, a second one
UNPLUGGED_S = 2.0
MOVED_M = 0.005  # the hand this far on its way to the second shift: pull the cable
HELD_M = 0.001  # while held, the hand moves less than this (creep under gravity)
MOVING = ("running", "fallback")
FIGURES: dict[str, object] = {}


def _attractor() -> list[str]:
    """The installed command, as a user runs it (else the module it runs)."""
    script = Path(sys.executable).with_name("attractor")
    return [str(script)] if script.exists() else [sys.executable, "-m", "shared.cli"]


class Hosts:
    """The services on their hosts, the test's session and what it watched."""

    def __init__(self, net: Network, tmp: Path) -> None:
        self.net = net
        self.tmp = tmp
        self.hub = net["hub"].endpoint(HUB_PORT)
        self.task = ArmTask.of("katana")
        self.model, _ = task_model("katana", cache_dir())
        shift = shift_of(TASK, DemoOptions(StackOptions()))
        self.targets = [self.task.target + k * shift for k in range(len(SHIFT_TIMES_S))]
        self.supervisors: list[Supervisor] = []
        self.running: dict[str, Running] = {}
        self.stop = threading.Event()
        settings = BusSettings(connect=[self.hub], listen=[f"tcp/{net.address}:0"])
        self.bus = Bus.open(settings.model_copy(update={"hub_fallback": False}))
        self.watch = Watch()
        self._subscribers = self.watch.attach(self.bus)

    def goal(self, k: int) -> np.ndarray:
        """Where the hand should end for target k: the model's goal moves with it."""
        return self.task.goal + (self.targets[k] - self.task.target)

    def start(self, host: Host, service: str, **variables: str) -> Running:
        """`ip netns exec HOST attractor SERVICE`, configured by ATTRACTOR_* variables
        only: the hub to connect to, the host's own address to listen on, then
        `variables`; returns once its liveliness token reached this session."""
        settings = BusSettings(connect=[self.hub], listen=[host.endpoint()], hub_fallback=False)
        env = child_env(settings, isolated=True, **variables)
        supervisor = Supervisor(env, launcher=host.run(_attractor()), cwd=REPO, log_dir=self.tmp)
        self.supervisors.append(supervisor)
        running = supervisor.start(ServiceSpec(service, reuse=False), name=f"{host.name}-{service}")
        Stack(supervisor, self.bus, self.stop).wait_ready([running])
        self.running[service] = running
        return running

    def log(self) -> str:
        return "\n".join(f"--- {n}\n{r.log()[-1500:]}" for n, r in self.running.items())

    def close(self) -> None:
        """Stop the services (SIGTERM, then SIGKILL), kill whatever is left by pid, close
        the session. The network goes after (its fixture)."""
        self.stop.set()
        for subscriber in self._subscribers:
            subscriber.undeclare()
        try:
            for supervisor in reversed(self.supervisors):
                supervisor.stop_all()
        finally:
            for supervisor in self.supervisors:
                supervisor.kill_all()
            self.bus.close()

    # -- watching: by the messages' own stamps (the wall clock of this one machine) --

    def hand_near(self, point: np.ndarray, after_ns: int, within_m: float = REACH_M):
        """The first hand pose stamped after `after_ns` within `within_m` of `point`."""
        return _first(self.watch.poses, after_ns, lambda p: _distance(p, point) < within_m)

    def target_arrived(self, k: int, after_ns: int = 0):
        """The first target pose stamped after `after_ns` at the schedule's position k."""
        return _first(
            self.watch.targets,
            after_ns,
            lambda t: np.allclose(_hand(t), self.targets[k], atol=1e-5),
        )

    def wait(self, predicate, what: str, timeout_s: float = 30.0):
        return wait_for(predicate, what, self.log, timeout_s)


def _first(seen: list[Seen], after_ns: int, predicate):
    """The first message received that is stamped after `after_ns` and matches."""
    return next(
        (
            s.message
            for s in list(seen)
            if s.message.header.stamp_ns > after_ns and predicate(s.message)
        ),
        None,
    )


def _hand(pose) -> np.ndarray:
    p = pose.pose.position
    return np.array([p.x, p.y, p.z])


@pytest.fixture(scope="module")
def network() -> Iterator[Network]:
    reason = unavailable()
    if reason is not None:
        pytest.skip(f"the hosts are network namespaces: {reason}")
    with Network(["hub", "robot", "control"]) as net:
        yield net


@pytest.fixture(scope="module")
def hosts(network, tmp_path_factory) -> Iterator[Hosts]:
    run = Hosts(network, tmp_path_factory.mktemp("hosts"))
    try:
        hub, robot, control = network["hub"], network["robot"], network["control"]
        run.start(hub, "bus")
        run.start(robot, "simulator", ATTRACTOR_ROBOT=ROBOT, ATTRACTOR_TASK=TASK)
        run.start(
            control,
            "controller",
            ATTRACTOR_ROBOT=ROBOT,
            ATTRACTOR_MODEL_FILE=str(run.model),
            ATTRACTOR_STATUS_RATE="20",
        )
        # Last, so that the tracker's schedule starts with the loop ready.
        run.start(
            robot,
            "tracker",
            ATTRACTOR_TASK=TASK,  # the target's orientation
            ATTRACTOR_SCENARIO="shifts",
            ATTRACTOR_POSITIONS=";".join(",".join(f"{c:.6f}" for c in p) for p in run.targets),
            ATTRACTOR_TIMES=",".join(f"{t:g}" for t in SHIFT_TIMES_S),
        )
        yield run
    finally:
        run.close()
        print("\nacross hosts, measured:", *(f"  {k}: {v}" for k, v in FIGURES.items()), sep="\n")


def test_the_loop_survives_the_control_hosts_link_going_down(hosts: Hosts, network: Network):
    w = hosts.watch
    # The loop reaches the first target from home, then follows its shift.
    first = hosts.wait(lambda: hosts.target_arrived(0), "the tracker's first target")
    t0 = first.header.stamp_ns
    reached = hosts.wait(lambda: hosts.hand_near(hosts.goal(0), t0), "reached", 20)
    shifted = hosts.wait(lambda: hosts.target_arrived(1, t0), "the shift", 20)
    t1 = shifted.header.stamp_ns
    followed = hosts.wait(lambda: hosts.hand_near(hosts.goal(1), t1), "followed", 20)
    assert reached.header.stamp_ns < t1, "the first shift came before the target was reached"
    assert hosts.target_arrived(2) is None, "the second shift came before the first was followed"
    FIGURES.update(
        reached_s=since(t0, reached.header.stamp_ns),
        shift_followed_s=since(t1, followed.header.stamp_ns),
    )
    # The second shift: once the hand is on its way, the control host's cable is pulled.
    second = hosts.wait(lambda: hosts.target_arrived(2, t1), "the second shift", 20)
    rest = _hand(followed)
    hosts.wait(
        lambda: _first(w.poses, second.header.stamp_ns, lambda p: _distance(p, rest) > MOVED_M),
        "the hand on its way",
    )
    down_ns = time.time_ns()
    network.unplug("control")
    time.sleep(UNPLUGGED_S)
    up_ns = time.time_ns()
    network.plug("control")
    # The loop resumes by itself: commands answering states made after the cable was back.
    resumed = hosts.wait(
        lambda: _first(w.commands, up_ns, lambda c: c.state_stamp_ns > up_ns), "resumed", 20
    )
    moving = hosts.wait(lambda: _first(w.statuses, up_ns, lambda s: s.state in MOVING), "moving")
    again = hosts.wait(lambda: hosts.hand_near(hosts.goal(2), up_ns), "reached after", 20)
    # While unplugged: the simulator holds once the last command is older than its timeout.
    settled_ns = down_ns + COMMAND_TIMEOUT_NS + 100_000_000
    poses = [s.message for s in w.poses if down_ns <= s.message.header.stamp_ns <= up_ns]
    held = [p for p in poses if p.header.stamp_ns >= settled_ns]
    states = [s.message for s in w.states if settled_ns <= s.message.header.stamp_ns <= up_ns]
    assert held and states, "no pose or joint state while the control host was cut off"
    drift = max(_distance(p, _hand(held[0])) for p in held)
    coasted = _distance(held[0], _hand(poses[0]))
    speed = max(abs(v) for s in states for v in s.velocity)
    # The controller noticed: `stale` (its statuses come once the link is back) or a gap.
    stale = [
        s.message
        for s in w.statuses
        if down_ns < s.message.header.stamp_ns <= up_ns and s.message.state == "stale"
    ]
    end_ns = time.time_ns()  # every message of the window has arrived
    status_gap = max(gaps(w.statuses, down_ns - 10**9, end_ns, longer_than_s=0.2), default=0)
    # What it sent meanwhile (delivered once the link was back): zero velocities.
    since_stale = stale[0].header.stamp_ns if stale else up_ns
    zeros = [c.message for c in w.commands if since_stale <= c.message.header.stamp_ns <= up_ns]
    command_gap = max(gaps(w.commands, down_ns - 10**9, end_ns, longer_than_s=0.1), default=0)
    FIGURES.update(
        moving_when_unplugged_m=round(_distance(poses[0], rest), 4),
        coasted_before_holding_m=round(coasted, 4),
        held_drift_m=round(drift, 5),
        held_max_joint_speed_rad_s=round(speed, 5),
        stale_statuses=len(stale),
        stale_detail=stale[0].detail if stale else None,
        status_gap_s=round(status_gap, 3),
        commands_while_stale=len(zeros),
        command_gap_s=round(command_gap, 3),
        resumed_after_plug_s=since(up_ns, resumed.header.stamp_ns),
        moving_after_plug_s=since(up_ns, moving.header.stamp_ns),
        reached_after_plug_s=since(up_ns, again.header.stamp_ns),
        distance_left_when_plugged_m=round(_distance(held[-1], hosts.goal(2)), 4),
    )
    assert drift < HELD_M and speed < REST_RAD_S, (drift, speed)
    assert stale or status_gap > 0.5 * UNPLUGGED_S, (stale, status_gap)
    assert all(v == 0.0 for c in zeros for v in c.velocities)
    assert all(r.poll() is None for r in hosts.running.values()), hosts.log()


def _distance(pose, point: np.ndarray) -> float:
    return float(np.linalg.norm(_hand(pose) - point))
