"""The robot experiments' stack: the real services in lock-step, on a bus of their own.

`TaskStack` (a `shared.launch.robot_stack.RobotStack`: own free ports) starts hub,
trainer and simulator (`--lockstep --task T`) as `attractor` processes, teaches the task
with `attractor teach`, trains through the trainer's REST API, then runs a tracker
(`--clock sim`) and a controller (`--lockstep --model T@production`). `reproduce(q0)` puts
the resting arm at the joint posture q0 (a simulator displacement) and watches the closed
loop until the controller converges or the simulation time runs out; the returned
`Reproduction` holds the end effector's path with its simulation times. `pause()` stops
the controller so that the simulator holds its tick (lock-step with nobody commanding)
while a tracker with a scenario timed from that tick is started.
"""

from __future__ import annotations

import io
import logging
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shared.control import TargetFrame
from shared.launch.environment import child_env
from shared.launch.ports import free_port
from shared.launch.robot_stack import REST_RAD_S, RobotStack, StackError
from shared.launch.services import ServiceSpec
from shared.launch.supervisor import Running
from shared.launch.teach import teach
from shared.launch.trainer_client import TrainerClient
from shared.robots import Kinematics
from shared.robots.tasks import Task, get_task

log = logging.getLogger("shared.bench.tasks.main")

REACH_M = 0.005  # a reproduction reached its goal when the hand came this close
CONVERGED_TICKS = 3  # zero commands in a row after the start: the controller converged
STALL_M, STALL_S = 0.001, 2.0  # the hand moved less than this in that long: stuck


@dataclass(frozen=True)
class Model:
    """The trained model the controller follows (`name@production`)."""

    name: str
    version: int
    K: int  # noqa: N815 - the paper's name
    attractor: np.ndarray  # in the target's frame
    passed: bool
    region: tuple[np.ndarray, np.ndarray] | None = None  # region C (lower, upper), target frame


@dataclass
class Reproduction:
    """One closed-loop run from a start: the end effector's path (world frame)."""

    t: np.ndarray  # s of simulation time from the start
    x: np.ndarray  # (n, 3) world
    goal: np.ndarray  # world: where the model's attractor was when it ended
    converged: bool  # the controller came to rest (zero commands)
    stamp0_ns: int
    ended: str = "converged"  # or "stalled" (the hand stopped short), "timeout"

    @property
    def distance(self) -> np.ndarray:
        return np.linalg.norm(self.x - self.goal, axis=1)

    @property
    def reached(self) -> bool:
        return bool(len(self.x) and self.distance[-1] < REACH_M)

    @property
    def final_error_m(self) -> float:
        return float(self.distance[-1])

    def time_to(self, goal: np.ndarray, tolerance: float = REACH_M, after_s: float = 0.0):
        """Seconds from the start until first within `tolerance` of `goal` after `after_s`,
        or None."""
        near = (np.linalg.norm(self.x - goal, axis=1) < tolerance) & (self.t >= after_s)
        return float(self.t[np.argmax(near)]) if near.any() else None

    @property
    def time_to_target_s(self) -> float | None:
        return self.time_to(self.goal)

    @property
    def velocity(self) -> np.ndarray:
        """(n, 3) m/s by central differences over the simulation stamps."""
        if len(self.t) < 2:
            return np.zeros_like(self.x)
        return np.gradient(self.x, self.t, axis=0)


class TaskStack(RobotStack):
    """The services of one task's experiments. Use as a context manager."""

    def __init__(self, task: str, work_dir: Path, log_file: Path | None = None) -> None:
        self.task: Task = get_task(task)
        self._log = open(log_file, "a") if log_file else io.StringIO()  # noqa: SIM115
        # The bench's own directory (relative paths), no log file per process: the
        # services' prefixed lines go to `log_file`.
        super().__init__(
            self.task.robot, work_dir, out=self._log, logs=False, cwd=None, compact=True
        )
        self.kinematics = Kinematics(self.spec)
        self.trainer_port = free_port()
        self.model: Model | None = None
        self.frame = TargetFrame.from_pose(
            np.array(self.task.target_position), np.array(self.task.target_orientation)
        )
        self.controller_args: tuple = ()  # what the running controller was started with
        self.tracker_args: tuple = ()
        self.rest_posture: np.ndarray | None = None  # at the goal, converged
        self._controller_started = 0.0  # monotonic s
        self._stuck = False
        self._tracker: Running | None = None
        self._recorder: Running | None = None

    def environment(self) -> dict[str, str]:
        """The bench's own environment (its ATTRACTOR_* settings too) on the task's bus."""
        env = child_env(self.settings)
        env.setdefault("ATTRACTOR_LOG_LEVEL", "INFO")
        return env

    # -- lifecycle -------------------------------------------------------------------

    def __enter__(self) -> TaskStack:
        try:
            self.bring_up(
                [
                    self.hub_spec(),
                    ServiceSpec(
                        "trainer",
                        (
                            "--host",
                            "127.0.0.1",
                            "--port",
                            str(self.trainer_port),
                            "--data-dir",
                            str(self.work_dir / "trainer"),
                        ),
                        stage=1,
                        reuse=False,
                    ),
                    self.simulator_spec("--task", self.task.name, "--lockstep"),
                ]
            )
        except BaseException:
            self.close()
            raise
        return self

    def close(self) -> None:
        super().close()
        self._log.close()

    # -- teaching and training -------------------------------------------------------

    def teach(self, n_demos: int | None = None):
        """`attractor teach` on the simulator, then `demos-from-log`: demonstrations in the
        target's frame (as taught), and the same in the world frame."""
        demos = teach(self.robot, self.task.name, self.env, self.stop, demos=n_demos)
        return demos

    def train(
        self,
        demos,
        options: dict | None = None,
        name: str | None = None,
        timeout_s: float = 180.0,
    ) -> Model:
        """Upload, fit (the Table III loop, on the trainer, with FitOptions overrides
        `options`), alias `production`; the model is named after the task by default."""
        name = name or self.task.name
        with TrainerClient(f"http://127.0.0.1:{self.trainer_port}", timeout_s=30.0) as trainer:
            dataset = trainer.upload(name, demos)
            job = trainer.wait_job(trainer.train(dataset, name, options), timeout_s)
            info = trainer.version(name, job["version"])
            trainer.set_alias(name, "production", info["version"])
            artifact = trainer._call(
                "GET", f"/v1/models/{name}/versions/{info['version']}/artifact"
            )
        model = Model(
            name=name,
            version=int(info["version"]),
            K=int(info["k"]),
            attractor=np.array(artifact["attractors"][0], dtype=float),
            passed=bool(info["passed"]),
            region=_region(artifact),
        )
        log.info("%s: trained %s@%d, K=%d", self.task.name, name, model.version, model.K)
        if name == self.task.name:
            self.model = model  # the one the default controller follows
        return model

    # -- the loop's services ---------------------------------------------------------

    def start_tracker(self, *scenario: str) -> None:
        """A tracker on the simulation clock (default: the target held still)."""
        self.stop_service(self._tracker)
        scenario = scenario or ("--scenario", "static")
        self.tracker_args = scenario
        self._tracker = self.start_service(
            ServiceSpec(
                "tracker", ("--task", self.task.name, "--clock", "sim", *scenario), reuse=False
            )
        )

    def start_controller(self, *extra: str, model: tuple[str, ...] | None = None) -> Running:
        """A lock-step controller following `TASK@production` (after stopping the last);
        `extra` flags are added (e.g. `--velocity-scale 0.5`), `model` replaces
        `--model TASK@production` (e.g. `("--model", "other@production")`)."""
        self.stop_controller()
        self.controller_args = (model, extra)
        self._controller_started = time.monotonic()
        model = model or ("--model", f"{self.task.name}@production")
        return super().start_controller(
            *model, "--lockstep", "--wait-for-model", *extra, status_rate=10
        )

    def start_recorder(self, path: Path) -> None:
        """Record the robot's, the targets' and the controller's topics into `path`."""
        self.stop_recorder()
        p = self.settings.prefix.rstrip("/")
        topics = f"{p}/robots/**,{p}/targets/**,{p}/controllers/**,{p}/sim/**"
        self._recorder = self.start_service(
            ServiceSpec(
                "recorder", ("--out", str(path), "--force", "--topics", topics), reuse=False
            )
        )

    def stop_recorder(self) -> None:
        self.stop_service(self._recorder)
        self._recorder = None

    def pause(self) -> int:
        """Stop the controller; the lock-step simulator then holds its tick. Returns the
        stamp of the tick it holds (ns of simulation time)."""
        self.stop_controller()
        self.controller = None
        self.controller_args = ("paused",)
        # The simulator drops a silent commander after its --lockstep-timeout (1 s), then,
        # nobody commanding, re-sends the held tick every 0.1 s.
        last = self._last_state_stamp()
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:
            time.sleep(0.3)
            now = self._last_state_stamp()
            if now == last:
                return now
            last = now
        raise StackError("the simulator did not pause without its controller")

    # -- acting and watching ---------------------------------------------------------

    @property
    def target(self) -> np.ndarray:
        """Where the task's target stands (the tracker's static scenario centre)."""
        return self.frame.position

    def goal(self, target: np.ndarray | None = None) -> np.ndarray:
        """The model's attractor in the world, for the target moved to `target` (its
        orientation kept)."""
        if self.model is None:
            raise StackError("no model trained yet")
        frame = (
            self.frame
            if target is None
            else TargetFrame(np.asarray(target, float), self.frame.rotation)
        )
        return frame.to_world(self.model.attractor[None])[0]

    @property
    def period_s(self) -> float:
        """The simulator's control period (its default 50 Hz)."""
        return 0.02

    def _last_state_stamp(self) -> int:
        return self.trace.states[-1][0] if self.trace.states else -1

    def wait_for(self, condition: Callable[[], bool], timeout_s: float, what: str) -> None:
        deadline = time.monotonic() + timeout_s
        while not condition():
            if time.monotonic() > deadline:
                raise StackError(f"timed out after {timeout_s:.0f} s waiting for {what}")
            dead = self.supervisor.newly_dead()
            if dead:
                raise StackError(f"{dead[0].name} died:\n{dead[0].last_lines()}")
            time.sleep(0.005)

    def wait_rest(self, timeout_s: float = 30.0) -> None:
        """Until the arm is at rest and the controller, started before, says converged
        (not just zero commands: a controller that is still loading its model sends zeros
        too) and commands zero."""

        def resting() -> bool:
            states, commands = self.trace.states[-3:], self.trace.commands[-CONVERGED_TICKS:]
            status = self.trace.statuses[-1] if self.trace.statuses else (0.0, "")
            return (
                status[1] == "converged"
                and status[0] > self._controller_started
                and len(states) == 3
                and all(s[2] < REST_RAD_S for s in states)
                and len(commands) == CONVERGED_TICKS
                and all(c[1] == 0.0 for c in commands)
            )

        self.wait_for(resting, timeout_s, "the arm at rest with the controller converged")

    def settle(self, timeout_s: float = 30.0) -> None:
        """The arm at rest at the goal: waited for, or, when the last reproduction ended
        short of the goal (stuck where the model stops), or the arm does not come to rest,
        put back at the last posture where it had converged at the goal."""
        if not self._stuck:
            try:
                self.wait_rest(timeout_s)
                return
            except StackError:
                if self.rest_posture is None:
                    raise
        if self.rest_posture is None:
            raise StackError("the arm is stuck and no posture at the goal is known yet")
        log.info("%s: putting the arm back at the goal", self.task.name)
        since = len(self.trace.states)
        self.displace_to(self.rest_posture)
        self._first_state_at(self.rest_posture, since)
        self._stuck = False
        self.wait_rest(timeout_s)

    def displace_to(self, q: np.ndarray, *, settle_s: float = 0.0) -> None:
        """Displace the joints to q now (`reproduce` and `settle` wait for rest first)."""
        super().displace_to(q, settle_s=settle_s)

    def _first_state_at(self, q: np.ndarray, since: int, timeout_s: float = 20.0) -> int:
        found: list[int] = []

        def seen() -> bool:
            for stamp, position, _ in self.trace.states[since:]:
                if np.allclose(position, q, atol=0.02):
                    found.append(stamp)
                    return True
            return False

        self.wait_for(seen, timeout_s, f"the arm displaced to {np.round(q, 3)}")
        return found[0]

    def reproduce(
        self,
        q0: np.ndarray,
        *,
        timeout_s: float = 20.0,
        settled: bool = True,
        during: Callable[[TaskStack, int, np.ndarray], None] | None = None,
        goal_at: Callable[[float], np.ndarray] | None = None,
        resumed_by: Callable[[], None] | None = None,
        min_duration_s: float = 0.0,
        stall_s: float = STALL_S,
    ) -> Reproduction:
        """From rest, the arm put at q0; watched until the controller converges (zero
        commands) or `timeout_s` of simulation time pass.

        `during(stack, stamp0_ns, x)` is called on the bench's thread with each new pose
        (for a push mid-motion). `goal_at(t)` gives the goal at time t from the start
        (for a moving target; default: fixed). `resumed_by`: with the simulator paused
        (`pause()`), what starts the loop again (a controller), called after the
        displacement was sent. `min_duration_s`: not over before then, converged or not
        (a target that will still move). Over early too when the hand has moved less than
        STALL_M in the last `stall_s` without converging (blocked, or held short).
        """
        if settled and resumed_by is None:
            self.settle()
        since = len(self.trace.states)
        self.displace_to(q0)
        if resumed_by is not None:
            resumed_by()
        stamp0 = self._first_state_at(q0, since)
        limit_ns = stamp0 + round(timeout_s * 1e9)
        min_ns = stamp0 + round(min_duration_s * 1e9)
        late_ns = round(0.2e9) if min_duration_s > 0 else 0
        seen = 0
        poses: list[tuple[int, np.ndarray]] = []
        zero_run = 0
        checked = 0
        window = 0  # the first pose of the last `stall_s`
        stall_ns = round(stall_s * 1e9)
        wall_deadline = time.monotonic() + max(120.0, 10 * timeout_s)
        while True:
            new = [p for p in self.trace.poses[seen:] if p[0] >= stamp0]
            seen = len(self.trace.poses)
            for stamp, x in new:
                poses.append((stamp, x))
                if during is not None:
                    during(self, stamp0, x)
            commands = self.trace.commands[checked:]
            checked += len(commands)
            for stamp, speed in commands:
                # Only zeros answering states a little after `min_duration_s` count: until
                # then the arm may rest at a goal the target leaves (the tracker's jump
                # reaches the controller a tick or more after the jump's time).
                if stamp > max(stamp0, min_ns + late_ns):
                    zero_run = zero_run + 1 if speed == 0.0 else 0
            latest = poses[-1][0] if poses else stamp0
            while window + 1 < len(poses) and poses[window + 1][0] <= latest - stall_ns:
                window += 1
            stalled = (
                bool(new)
                and latest - stall_ns > max(stamp0, min_ns)
                and max(np.linalg.norm(p[1] - poses[-1][1]) for p in poses[window:]) < STALL_M
            )
            done = zero_run >= CONVERGED_TICKS or latest >= limit_ns
            done = done or stalled
            if done:
                break
            if time.monotonic() > wall_deadline:
                raise StackError("a reproduction took too long in wall time")
            dead = self.supervisor.newly_dead()
            if dead:
                raise StackError(f"{dead[0].name} died:\n{dead[0].last_lines()}")
            time.sleep(0.002)
        # The poses of the last commanded ticks may still be on their way.
        time.sleep(0.05)
        poses += [p for p in self.trace.poses[seen:] if p[0] >= stamp0]
        stamps = np.array([p[0] for p in poses])
        x = np.array([p[1] for p in poses])
        order = np.argsort(stamps, kind="stable")
        stamps, x = stamps[order], x[order]
        keep = np.concatenate([[True], np.diff(stamps) > 0])  # re-sent ticks once
        stamps, x = stamps[keep], x[keep]
        t = (stamps - stamp0) / 1e9
        goal = goal_at(float(t[-1])) if goal_at is not None else self.goal()
        converged = zero_run >= CONVERGED_TICKS
        rep = Reproduction(
            t=t,
            x=x,
            goal=goal,
            converged=converged,
            stamp0_ns=stamp0,
            ended="converged" if converged else "stalled" if stalled else "timeout",
        )
        self._stuck = not rep.reached
        if rep.reached and rep.converged and goal_at is None:
            self.rest_posture = self.latest_posture()
        return rep

    def start_posture(self, x_world: np.ndarray) -> np.ndarray:
        """The joint posture teaching had at the start of this world path (the IK of the
        whole path from home, as `attractor teach` solves it): the demonstrations' branch."""
        from shared.robots.reach import joint_path

        return joint_path(self.kinematics, np.asarray(x_world, dtype=float))[0]

    def in_world(self, x_local: np.ndarray) -> np.ndarray:
        """Points of the task's target frame (where teaching put the target) in the world."""
        return self.frame.to_world(np.asarray(x_local, dtype=float))


def _region(artifact: dict) -> tuple[np.ndarray, np.ndarray] | None:
    """Region C of a model file's first attractor, or None when it has none."""
    regions = artifact.get("report", {}).get("regions") or []
    if not regions:
        return None
    return np.array(regions[0]["lower"]), np.array(regions[0]["upper"])
