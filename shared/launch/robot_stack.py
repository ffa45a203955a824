"""One robot's real services on a bus of their own, for a test or a bench.

`RobotStack` starts the services (hub, simulator, controller, any `ServiceSpec`) through
the launcher's supervisor and waits for each by its own liveliness token, as `attractor
up` does; this process watches the robot (`Trace`: joint states, end-effector poses,
commands, controller statuses), may play the tracker (`set_target`) and perturbs the arm
(`displace_to`, `push`). The controller's tests, `attractor bench runtime` and the robot
experiments (`shared.bench.tasks.stack.TaskStack`) are built on it.
"""

from __future__ import annotations

import logging
import signal
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import numpy as np

from shared.bus.messages import (
    ControllerStatus,
    EndEffectorPose,
    JointState,
    JointVelocityCommand,
    Perturbation,
    Pose,
    TargetPose,
    Vector3,
)
from shared.bus.session import Bus
from shared.bus.settings import BusSettings
from shared.launch.environment import REPO, child_env
from shared.launch.ports import free_endpoint
from shared.launch.services import ServiceSpec
from shared.launch.stack import Stack, open_launcher_bus
from shared.launch.supervisor import Running, Supervisor
from shared.robots import get_robot

log = logging.getLogger("launch")

REST_RAD_S = 0.01  # joint speed below which the arm counts as at rest


class StackError(RuntimeError):
    """A service failed, or the loop did not do what the caller waited for."""


@dataclass
class Trace:
    """What this process saw of one robot on the bus, appended on Zenoh's threads.

    Each list holds the messages themselves (a test reads any field), or, `compact` (the
    long benches: a fraction of the memory), small records: poses (stamp, ee xyz), states
    (stamp, q, max |v|), commands (state stamp, max |q_dot|), statuses (monotonic s of
    arrival, state).
    """

    compact: bool = False
    poses: list[Any] = field(default_factory=list)
    states: list[Any] = field(default_factory=list)
    commands: list[Any] = field(default_factory=list)
    statuses: list[Any] = field(default_factory=list)

    def attach(self, bus: Bus, robot: str) -> list:
        """Subscribe to the robot's four topics; the subscribers (undeclare them at the end)."""
        keys, c = bus.keys, self.compact
        handlers = {
            keys.joint_state(robot): self.on_state if c else self.states.append,
            keys.ee_pose(robot): self.on_pose if c else self.poses.append,
            keys.command(robot): self.on_command if c else self.commands.append,
            keys.controller_status(robot): self.on_status if c else self.statuses.append,
        }
        return [bus.subscribe(key, callback) for key, callback in handlers.items()]

    def on_pose(self, m: EndEffectorPose) -> None:
        p = m.pose.position
        self.poses.append((m.header.stamp_ns, np.array([p.x, p.y, p.z])))

    def on_state(self, m: JointState) -> None:
        speed = max((abs(v) for v in m.velocity), default=0.0)
        self.states.append((m.header.stamp_ns, np.array(m.position), speed))

    def on_status(self, m: ControllerStatus) -> None:
        self.statuses.append((time.monotonic(), m.state))

    def on_command(self, m: JointVelocityCommand) -> None:
        self.commands.append((m.state_stamp_ns, max((abs(v) for v in m.velocities), default=0.0)))

    def posture(self) -> np.ndarray | None:
        """The joint positions of the latest state, if any came."""
        if not self.states:
            return None
        last = self.states[-1]
        return last[1] if self.compact else np.array(last.position)

    def speed(self) -> float | None:
        """The fastest joint's speed in the latest state (rad/s), if any came."""
        if not self.states:
            return None
        last = self.states[-1]
        return last[2] if self.compact else max((abs(v) for v in last.velocity), default=0.0)


class RobotStack(Stack):
    """The services of one robot on a hub of its own (a free port). Use as a context
    manager: `close()` stops every service it started and closes its session.

    The services run in `environment()` (default: the tests' and benches' isolated one,
    see `child_env`), from `cwd`, each with a log file in `work_dir` (`logs`) and their
    prefixed lines to `out`, if given. `compact`: the trace keeps small records.
    """

    def __init__(
        self,
        robot: str,
        work_dir: Path,
        *,
        out: IO[str] | None = None,
        logs: bool = True,
        cwd: Path | None = REPO,
        compact: bool = False,
        grace_s: float = 5.0,
    ) -> None:
        self.robot = robot
        self.spec = get_robot(robot)
        self.work_dir = Path(work_dir)
        self.work_dir.mkdir(parents=True, exist_ok=True)
        self.hub = free_endpoint()
        self.settings = BusSettings(connect=[self.hub], hub_fallback=False)
        self.env = self.environment()
        supervisor = Supervisor(
            self.env,
            out,
            grace_s=grace_s,
            cwd=cwd,
            log_dir=self.work_dir if logs else None,
        )
        super().__init__(supervisor, open_launcher_bus(self.settings), threading.Event())
        self.trace = Trace(compact=compact)
        self.simulator: Running | None = None
        self.controller: Running | None = None
        self.published_target: np.ndarray | None = None
        self._controllers = 0
        self._closed = False
        self._subscribers: list = []
        self._target_pub = None
        self._target_thread: threading.Thread | None = None
        self._target_stop = threading.Event()
        try:
            self._subscribers = self.trace.attach(self.bus, robot)
            self._perturb = self.bus.publisher(self.bus.keys.perturbation(robot))
        except BaseException:
            self.close()
            raise

    def environment(self) -> dict[str, str]:
        """The services' environment: the isolated one of this stack's hub."""
        return child_env(self.hub, isolated=True)

    def __enter__(self) -> RobotStack:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Stop publishing the target, stop every service (SIGTERM, then SIGKILL after the
        grace period), close the session. Once."""
        if self._closed:
            return
        self._closed = True
        self.stop_target()
        for subscriber in self._subscribers:
            subscriber.undeclare()
        self._subscribers = []
        report = self.supervisor.stop_all()
        if report.left_behind:
            log.error("processes left behind: %s", report.left_behind)
        self.bus.close()

    # -- services ----------------------------------------------------------------------

    def start_service(self, spec: ServiceSpec, *, name: str | None = None) -> Running:
        """Start `spec` (a fresh process, even if one is alive) and wait for its token."""
        running = self.supervisor.start(spec, name=name)
        self.wait_ready([running])
        return running

    def stop_service(self, running: Running | None) -> None:
        """SIGTERM one service's process group, wait for it and for its token to go."""
        if running is None or running.exited():
            return
        running.stop(signal.SIGTERM, 10.0, group=True)
        deadline = time.monotonic() + 5
        while self.started_is_alive(running) and time.monotonic() < deadline:
            time.sleep(0.05)

    # A bus of its own: nothing to reuse, every spec starts a process.
    def hub_spec(self) -> ServiceSpec:
        return ServiceSpec("bus", ("--listen", self.hub), stage=0, ready_timeout_s=20, reuse=False)

    def simulator_spec(self, *args: str) -> ServiceSpec:
        return ServiceSpec("simulator", ("--robot", self.robot, *args), stage=1, reuse=False)

    def start_hub(self) -> Running:
        return self.start_service(self.hub_spec())

    def start_simulator(self, *args: str) -> Running:
        """`attractor simulator --robot ROBOT ARGS`."""
        self.simulator = self.start_service(self.simulator_spec(*args))
        return self.simulator

    def start_controller(self, *args: str, status_rate: float = 20.0) -> Running:
        """`attractor controller --robot ROBOT --status-rate N ARGS` (after stopping the
        last one), named controller1, controller2, ... in the logs."""
        self.stop_controller()
        self._controllers += 1
        args = ("--robot", self.robot, "--status-rate", f"{status_rate:g}", *args)
        spec = ServiceSpec("controller", args, reuse=False)
        self.controller = self.start_service(spec, name=f"controller{self._controllers}")
        return self.controller

    def stop_controller(self) -> None:
        self.stop_service(self.controller)

    # -- acting ------------------------------------------------------------------------

    def set_target(self, target: np.ndarray) -> None:
        """Publish the target now and then every 50 ms, as the tracker does."""
        self.published_target = np.asarray(target, dtype=float)
        if self._target_pub is None:
            self._target_pub = self.bus.publisher(self.bus.keys.target_pose("target"))
        self._publish_target()
        if self._target_thread is None:
            self._target_thread = threading.Thread(target=self._keep_target, daemon=True)
            self._target_thread.start()

    def stop_target(self) -> None:
        """No more target poses from this process."""
        self._target_stop.set()
        if self._target_thread is not None:
            self._target_thread.join(1.0)

    def _publish_target(self) -> None:
        assert self._target_pub is not None and self.published_target is not None
        x, y, z = (float(v) for v in self.published_target)
        self._target_pub.put(
            TargetPose(
                header=self._target_pub.header("world"),
                pose=Pose(position=Vector3(x=x, y=y, z=z)),
            )
        )

    def _keep_target(self) -> None:
        while not self._target_stop.wait(0.05):
            self._publish_target()

    def wait_still(self, speed: float = REST_RAD_S, timeout_s: float = 3.0) -> bool:
        """Until the latest state's joints are all slower than `speed` (rad/s), at most
        `timeout_s`; whether they are."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            latest = self.trace.speed()
            if latest is not None and latest < speed:
                return True
            time.sleep(0.005)
        return False

    def latest_posture(self, timeout_s: float = 10.0) -> np.ndarray:
        """The joint positions of the latest state, waiting up to `timeout_s` for one."""
        deadline = time.monotonic() + timeout_s
        while (q := self.trace.posture()) is None:
            if time.monotonic() > deadline:
                raise StackError("no joint state yet")
            time.sleep(0.01)
        return q

    def displace_to(self, q: np.ndarray, *, settle_s: float = 3.0) -> None:
        """Displace the joints to q. The simulator takes offsets from the arm's posture:
        first up to `settle_s` for the arm to come to rest, then the offsets from the
        latest state."""
        self.wait_still(timeout_s=settle_s)
        offsets = np.asarray(q, dtype=float) - self.latest_posture()
        self._perturb.put(
            Perturbation(
                header=self._perturb.header(),
                kind="displace",
                joint_names=list(self.spec.joint_names),
                joint_offsets=offsets.tolist(),
            )
        )

    def push(
        self, force: tuple[float, float, float], duration_s: float, link: str | None = None
    ) -> None:
        """Push `link` (default the end effector) with `force` (N, world) for `duration_s`."""
        fx, fy, fz = force
        self._perturb.put(
            Perturbation(
                header=self._perturb.header(),
                kind="push",
                link=link or self.spec.ee_link,
                force=Vector3(x=fx, y=fy, z=fz),
                duration_s=duration_s,
            )
        )
