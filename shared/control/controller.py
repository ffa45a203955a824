"""The control law of Table V with its safety rules, for one robot or a batch of robots.

Each tick: the end effector's position is expressed in the target's frame, the model gives
x_dot there (speed factor, then a Cartesian speed clamp), the velocity goes back to the
world frame and `ik_step` turns it into joint velocities within the robot's limits. The
arm converges to the model's attractor in the target's frame (`DSPolicy.goal`): the
target itself for a model whose demonstrations ended on it.

Before that, the safety rules decide whether to drive at all (first match wins):
no state yet -> idle (nothing to answer); state older than `stale_periods` periods ->
stale, zero; NaN or malformed state or target -> invalid, zero (counted); no model ->
idle or error, zero; no target -> idle, zero; within `tolerance` of the target ->
converged, zero until the distance exceeds `resume_distance` again (the target moved or
the arm was pushed); out of region C or below the confidence threshold -> the policy's
`outside` rule (stop: zero; fallback: the attractor's linear system); the model nearly
stopping away from its goal (a spurious attractor) -> the same rule, until within
`stall_release` of the goal.

No bus here: inputs are arrays (`Observation`), outputs are arrays (`ControlOutput`).
`step_batch` runs the rules on arrays across the robots where they are arrays (the
positions' finiteness, FK + Jacobian's joint reordering and base transform, the frame
change, the distance to the goal), evaluates every robot that shares a model in one GMR
call, and solves the IK of every robot of one kind (same limits, period and IK options)
in one `ik_step_batch`. What stays per robot is each robot's own state and mode (plain
Python) and one pinocchio call.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from shared.control.dmp_policy import DMPPolicy
from shared.control.flow import cap_speed, chord, settle
from shared.control.frame import TargetFrame
from shared.control.policy import DSPolicy, OutsidePolicy, PolicyOutput, limit_speed
from shared.control.progress import (
    Progress,
    at_home,
    reach_gap,
    reposture_velocity,
    why_stalled,
)
from shared.robots.catalogue import RobotSpec
from shared.robots.ik import IKOptions, JointLimits, ik_step_batch
from shared.robots.kinematics import Kinematics, fk_jacobian_batch


class Mode(StrEnum):
    IDLE = "idle"
    RUNNING = "running"
    CONVERGED = "converged"
    STALE = "stale"
    INVALID = "invalid"
    OUTSIDE = "outside"
    FALLBACK = "fallback"
    REPOSTURE = "reposture"
    UNREACHABLE = "unreachable"
    ERROR = "error"


OUTSIDE_MODES = (Mode.OUTSIDE, Mode.FALLBACK)


@dataclass(frozen=True)
class ControllerOptions:
    period_s: float = 0.02  # the loop's nominal period (50 Hz)
    speed_factor: float = 1.0  # scales the model's velocity
    max_speed: float = 0.3  # m/s, Cartesian clamp after the speed factor
    tolerance: float = 0.001  # m: converged within this distance of the target
    resume_distance: float = 0.002  # m: a converged arm moves again beyond this
    stale_periods: float = 3.0
    stall_release: float = 0.03  # m: after a model stall, the fallback drives this close
    # (or to half the stall's distance, for a stall closer than this)
    velocity_scale: float = 1.0  # on the robot's joint velocity limits (< 1: a slowed robot)
    # RK4 steps of the learned flow across one period (0: its velocity at the point)
    flow_steps: int = 2
    settle_radius: float = 0.01  # m: within this of the goal, a position-error term takes over
    settle_gain: float = 4.0  # 1/s, that term's gain (alone within half the radius)
    # This long without getting stuck_progress closer: stalled (None: no watchdog, for a
    # bench that steps one posture over and over)
    stuck_s: float | None = 1.5
    stuck_progress: float = 0.002  # m, of motion or of approach
    reposture: bool = True  # a stalled motion first goes back toward home (once)
    ik: IKOptions = field(default_factory=IKOptions)

    def __post_init__(self) -> None:
        positive = ("period_s", "max_speed", "tolerance", "stale_periods", "velocity_scale")
        for name in positive:
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)}")
        if self.speed_factor < 0:
            raise ValueError(f"speed_factor must be >= 0, got {self.speed_factor}")
        if self.resume_distance < self.tolerance:
            raise ValueError("resume_distance must be at least the tolerance")

    @property
    def rate_hz(self) -> float:
        """The loop's nominal rate, 1 / period_s (`--rate`)."""
        return 1.0 / self.period_s


@dataclass(frozen=True)
class Observation:
    """What one robot's loop sees at one tick."""

    q: np.ndarray | None = None  # joint positions, catalogue order; None before any state
    state_stamp_ns: int = 0  # header stamp of the state, answered in the command
    state_received_ns: int = 0  # wall clock when it arrived; 0: not known
    state_age_s: float | None = None  # since the state arrived; None: fresh by definition
    target: TargetFrame | None = None
    state_error: str = ""  # why the latest state could not be read, if it could not
    target_error: str = ""  # why the latest target could not be read, if it could not
    target_stamp_ns: int = 0
    arrivals: int = 0  # messages received so far: tells a new bad input from one seen again


@dataclass(frozen=True)
class ControlOutput:
    velocities: np.ndarray  # (dof,) rad/s, zeros when holding
    state_stamp_ns: int
    mode: Mode
    detail: str = ""
    model: str = ""
    distance: float | None = None  # m, end effector to the goal (the attractor, target frame)
    inside: bool | None = None  # inside region C
    confident: bool | None = None  # above the confidence threshold
    answer: bool = True  # False when there is no state to answer yet


@dataclass(frozen=True)
class _Pending:
    """A tick that passed the safety rules and waits for its model velocity."""

    observation: Observation
    policy: DSPolicy | DMPPolicy
    x_local: np.ndarray
    J: np.ndarray
    distance: float


@dataclass(frozen=True)
class _Drive:
    """A tick that will drive the arm: its Cartesian velocity, waiting for the IK."""

    pending: _Pending
    velocity: np.ndarray  # (3,) target frame, model or fallback, before the speed limits
    mode: Mode
    detail: str
    facts: dict[str, object]


class Controller:
    """One robot's loop state: its kinematics, limits, model and safety mode."""

    def __init__(
        self,
        spec: RobotSpec,
        options: ControllerOptions | None = None,
        kinematics: Kinematics | None = None,
    ) -> None:
        self.spec = spec
        self.options = options or ControllerOptions()
        self.kinematics = kinematics or Kinematics(spec)
        self.limits = JointLimits.of(spec, self.options.velocity_scale)
        self.home = np.asarray(spec.home, dtype=float)
        # Robots with equal keys can share one ik_step_batch (the home posture is per row).
        self.ik_group = (
            self.limits.lower.tobytes(),
            self.limits.upper.tobytes(),
            self.limits.velocity.tobytes(),
            self.options.period_s,
            self.options.ik,
        )
        self.policy: DSPolicy | DMPPolicy | None = None
        self.model_error = ""
        self.mode = Mode.IDLE
        self.detail = "starting"
        self.since_ns: int | None = None  # when the current mode began (caller's clock)
        self.invalid_inputs = 0
        self.last: ControlOutput | None = None
        self.events: list[str] = []  # mode changes since the caller last drained them
        self._converged = False
        self._stalled = False  # the model stalled: fallback (or hold) until stall_release
        self._release = 0.0  # m: where the fallback hands back to the model after a stall
        self._last_invalid: tuple[int, int, int] | None = None
        # The share of its Cartesian velocity the last driving tick's IK delivered (< 1
        # where the joint limits bind, a slowed arm): how far along the flow it gets a tick.
        self.step_share = 1.0
        stuck_s = self.options.stuck_s
        self._progress = (
            None
            if stuck_s is None
            else Progress(
                max(1, round(stuck_s / self.options.period_s)), self.options.stuck_progress
            )
        )
        self._reposturing = False
        self._repostured = False  # in this motion (until converged or released)
        # (distance, why, target position) when declared: held until either changes
        self._unreachable: tuple[float, str, np.ndarray] | None = None

    # -- model --------------------------------------------------------------------------

    def set_policy(self, policy: DSPolicy | DMPPolicy) -> None:
        """Use this model from the next tick on (call between ticks)."""
        self.policy = policy
        self.model_error = ""

    def set_model_error(self, reason: str) -> None:
        """No usable model: hold, and say why."""
        self.policy = None
        self.model_error = reason

    @property
    def model_label(self) -> str:
        return self.policy.label if self.policy is not None else ""

    # -- one tick -----------------------------------------------------------------------

    def step(self, observation: Observation, now_ns: int = 0) -> ControlOutput:
        return step_batch([self], [observation], now_ns)[0]

    def _hold(
        self, obs: Observation, mode: Mode, detail: str, now_ns: int, **extra: object
    ) -> ControlOutput:
        return self._emit(
            ControlOutput(
                velocities=np.zeros(self.spec.dof),
                state_stamp_ns=obs.state_stamp_ns,
                mode=mode,
                detail=detail,
                model=self.model_label,
                **extra,
            ),
            now_ns,
        )

    def _emit(self, output: ControlOutput, now_ns: int) -> ControlOutput:
        if self._progress is not None and output.mode not in (Mode.RUNNING, Mode.FALLBACK):
            self._progress.reset()  # the watchdog counts driving ticks in a row
        if output.mode != self.mode:
            self.events.append(f"{self.mode} -> {output.mode}: {output.detail}")
            self.mode, self.since_ns = output.mode, now_ns
        elif self.since_ns is None:
            self.since_ns = now_ns
        self.detail = output.detail
        self.last = output
        return output

    def _invalid(self, obs: Observation, detail: str, now_ns: int) -> ControlOutput:
        key = (obs.state_stamp_ns, obs.target_stamp_ns, obs.arrivals)
        if key != self._last_invalid:  # count inputs, not the ticks that see them again
            self.invalid_inputs += 1
            self._last_invalid = key
        return self._hold(obs, Mode.INVALID, detail, now_ns)

    def _check_inputs(
        self, obs: Observation, finite: bool, now_ns: int
    ) -> ControlOutput | DSPolicy | DMPPolicy:
        """The safety rules that need no kinematics, first match wins: a hold, or the
        policy this tick drives with. `finite`: whether obs.q is all finite (computed for
        the whole batch at once; meaningful when q has this robot's shape)."""
        o = self.options
        if obs.q is None and not obs.state_error:
            return self._hold(obs, Mode.IDLE, "waiting for joint state", now_ns, answer=False)
        if obs.state_age_s is not None and obs.state_age_s > o.stale_periods * o.period_s:
            return self._hold(
                obs, Mode.STALE, f"no joint state for {obs.state_age_s * 1e3:.0f} ms", now_ns
            )
        state_problem = obs.state_error or _position_problem(obs.q, self.spec.dof, finite)
        if state_problem:
            return self._invalid(obs, f"invalid joint state: {state_problem}", now_ns)
        if obs.target_error:
            return self._invalid(obs, f"invalid target: {obs.target_error}", now_ns)
        policy = self.policy  # read once: a swap between ticks never splits a tick
        if policy is None:
            if self.model_error:
                return self._hold(obs, Mode.ERROR, self.model_error, now_ns)
            return self._hold(obs, Mode.IDLE, "waiting for a model", now_ns)
        if obs.target is None:
            return self._hold(obs, Mode.IDLE, "waiting for a target pose", now_ns)
        return policy

    def _approach(
        self,
        obs: Observation,
        policy: DSPolicy | DMPPolicy,
        x_local: np.ndarray,
        J: np.ndarray,
        distance: float,
        now_ns: int,
    ) -> ControlOutput | _Pending:
        """Converged (hold), or on the way: the tick goes on to the model."""
        o = self.options
        limit = o.resume_distance if self._converged else o.tolerance
        self._converged = distance <= limit
        if self._converged:
            self._repostured, self._unreachable = False, None
            return self._hold(
                obs, Mode.CONVERGED, f"within {limit * 1e3:.1f} mm", now_ns, distance=distance
            )
        if self._unreachable is not None:
            declared, why, where = self._unreachable
            moved = float(np.linalg.norm(obs.target.position - where))
            if abs(distance - declared) <= o.stall_release and moved <= o.resume_distance:
                return self._hold(obs, Mode.UNREACHABLE, why, now_ns, distance=distance)
            self._repostured, self._unreachable = False, None  # the target or the arm moved
        if self._reposturing:
            if not at_home(obs.q, self.home):
                return self._reposture(obs, distance, now_ns)
            self._reposturing = False
            self.events.append("back at home: the model drives again")
        # A time-indexed policy (a DMP) begins a motion when the arm sets off from rest.
        policy.begin(obs.target, x_local, restart=self.mode in (Mode.IDLE, Mode.CONVERGED))
        return _Pending(obs, policy, x_local, J, distance)

    def _decide(
        self, p: _Pending, out: PolicyOutput, velocity: np.ndarray, row: int, now_ns: int
    ) -> ControlOutput | _Drive:
        """Hold (outside, or a stall under the stop rule) or drive with which velocity
        (`velocity`: the executed field's, see `_executed_velocity`)."""
        o = self.options
        inside, confident = bool(out.inside[row]), bool(out.confident[row])
        facts = {"distance": p.distance, "inside": inside, "confident": confident}
        why = _why_outside(inside, confident)
        fallback = bool(out.fallback[row])
        if out.stalled[row] and not self._stalled:
            # Released closer than the stall itself: a stall inside stall_release would
            # otherwise be released at once and reported again on every tick.
            self._stalled = True
            self._release = min(o.stall_release, 0.5 * p.distance)
            self.events.append(f"model stalls {p.distance * 1e3:.0f} mm from the goal")
        if self._stalled and p.distance <= self._release:
            self._stalled = False
        if self._stalled and not fallback:  # the model would hold the arm where it stalls
            why = "the model stalls here (a spurious attractor)"
            if p.policy.outside is OutsidePolicy.STOP:
                return self._hold(p.observation, Mode.OUTSIDE, f"{why}; stopped", now_ns, **facts)
            velocity, fallback = p.policy.fallback_velocity(p.x_local[None])[0], True
        if not (inside and confident) and not fallback:
            return self._hold(p.observation, Mode.OUTSIDE, f"{why}; stopped", now_ns, **facts)
        watched = self._progress is not None and p.policy.autonomous and o.speed_factor > 0
        if watched and self._progress.stalled(p.distance, p.x_local):
            return self._stalled_far(p, float(np.linalg.norm(velocity)), now_ns)
        if fallback:
            share = 1.0 - float(out.weight[row])
            blend = "" if share == 1.0 else f"{share:.0%} "
            why = why or "near the edge of region C or of the confidence threshold"
            return _Drive(
                p, velocity, Mode.FALLBACK, f"{why}; {blend}attractor's linear system", facts
            )
        return _Drive(p, velocity, Mode.RUNNING, "", facts)

    def _stalled_far(self, p: _Pending, speed: float, now_ns: int) -> ControlOutput:
        """No progress for stuck_s: back toward home the first time, else hold and say why
        (`speed`: the flow's, m/s, before the speed factor)."""
        o = self.options
        obs, mm = p.observation, p.distance * 1e3
        goal_world = obs.target.to_world(p.policy.goal[None])[0]
        gap = reach_gap(self.kinematics, obs.q, goal_world)
        if gap:
            why = f"the goal is out of the arm's reach (the hand gets {gap * 1e2:.1f} cm from it)"
        elif o.reposture and not self._repostured:
            self._reposturing = self._repostured = True
            self.events.append(f"stalled {mm:.0f} mm from the goal: re-posturing toward home")
            return self._reposture(obs, p.distance, now_ns)
        elif speed < p.policy.stall_speed:
            why = "the learned flow comes to rest here (a spurious attractor)"
        else:
            why = why_stalled(obs.q, self.spec.joint_names, self.limits, o.ik.limit_margin)
        detail = f"stalled {mm:.0f} mm from the goal: {why}"
        self._unreachable = (p.distance, detail, obs.target.position.copy())
        return self._hold(obs, Mode.UNREACHABLE, detail, now_ns, distance=p.distance)

    def _reposture(self, obs: Observation, distance: float, now_ns: int) -> ControlOutput:
        output = ControlOutput(
            velocities=reposture_velocity(obs.q, self.home, self.limits),
            state_stamp_ns=obs.state_stamp_ns,
            mode=Mode.REPOSTURE,
            detail="the flow cannot be followed from this posture: back toward home",
            model=self.model_label,
            distance=distance,
        )
        return self._emit(output, now_ns)

    def _drive(
        self, d: _Drive, q_dot: np.ndarray, finite: bool, share: float, now_ns: int
    ) -> ControlOutput:
        if not finite:
            return self._hold(
                d.pending.observation, Mode.ERROR, "non-finite joint velocity", now_ns
            )
        self.step_share = share
        return self._emit(
            ControlOutput(
                velocities=q_dot,
                state_stamp_ns=d.pending.observation.state_stamp_ns,
                mode=d.mode,
                detail=d.detail,
                model=d.pending.policy.label,
                **d.facts,
            ),
            now_ns,
        )


def step_batch(
    controllers: Sequence[Controller], observations: Sequence[Observation], now_ns: int = 0
) -> list[ControlOutput]:
    """One tick of several robots; those that share a model share one GMR evaluation, those
    of one kind one IK solve, and the checks and kinematics on arrays run across robots."""
    outputs: dict[int, ControlOutput] = {}
    finite = _finite_positions(controllers, observations)
    ready: list[tuple[int, DSPolicy | DMPPolicy]] = []
    for i, (controller, observation) in enumerate(zip(controllers, observations, strict=True)):
        checked = controller._check_inputs(observation, finite[i], now_ns)
        if isinstance(checked, ControlOutput):
            outputs[i] = checked
        else:
            ready.append((i, checked))
    pending: dict[int, list[tuple[int, _Pending]]] = defaultdict(list)
    for (i, policy), (x_local, J, distance) in zip(
        ready, _locate(controllers, observations, ready), strict=True
    ):
        result = controllers[i]._approach(observations[i], policy, x_local, J, distance, now_ns)
        if isinstance(result, _Pending):
            pending[id(result.policy)].append((i, result))
        else:
            outputs[i] = result
    drives: list[tuple[int, _Drive]] = []
    for items in pending.values():
        X = np.array([p.x_local for _, p in items])
        strict = np.array([controllers[i].mode in OUTSIDE_MODES for i, _ in items])
        policy = items[0][1].policy
        out = policy.evaluate(X, strict)
        V = _executed_velocity([controllers[i] for i, _ in items], policy, X, strict, out)
        for row, (i, p) in enumerate(items):
            decided = controllers[i]._decide(p, out, V[row], row, now_ns)
            if isinstance(decided, _Drive):
                drives.append((i, decided))
            else:
                outputs[i] = decided
    if drives:
        q_dot, finite_q_dot, share = _joint_velocities(
            [controllers[i] for i, _ in drives], [d for _, d in drives]
        )
        for row, (i, d) in enumerate(drives):
            outputs[i] = controllers[i]._drive(d, q_dot[row], finite_q_dot[row], share[row], now_ns)
    return [outputs[i] for i in range(len(controllers))]


def _executed_velocity(
    group: Sequence[Controller],
    policy: DSPolicy | DMPPolicy,
    X: np.ndarray,
    strict: np.ndarray,
    out: PolicyOutput,
) -> np.ndarray:
    """The velocity each robot of a model's group is driven with, (n, 3) target frame,
    before the speed factor: the policy's, handed over to the settling term in the last
    centimetre (shared.control.flow.settle), clamped so that the
    speed factor then meets the speed limit, and with `flow_steps` the chord of that
    field over the distance the arm covers in one period (shared.control.flow): the
    period times the speed factor times the share of its speed the IK delivered last tick."""
    goal = np.broadcast_to(policy.goal, X.shape)
    radius = np.array([c.options.settle_radius for c in group])
    gain = np.array([c.options.settle_gain for c in group])
    factor = np.array([c.options.speed_factor for c in group])
    cap = np.array([c.options.max_speed for c in group]) / np.maximum(factor, 1e-12)

    def field(Y: np.ndarray, velocity: np.ndarray | None = None) -> np.ndarray:
        velocity = policy.evaluate(Y, strict).velocity if velocity is None else velocity
        return cap_speed(settle(velocity, Y, goal, radius, gain), cap)

    V = field(X, out.velocity)
    steps = group[0].options.flow_steps
    if steps and policy.autonomous:
        # The field is unscaled: the arm covers speed_factor * period of its time a tick.
        horizon = factor * np.array([c.options.period_s * c.step_share for c in group])
        V = chord(field, X, V, horizon, steps)
    return V


def _finite_positions(
    controllers: Sequence[Controller], observations: Sequence[Observation]
) -> list[bool]:
    """Whether each observation's q is all finite, one numpy call per number of joints
    (a q missing or of the wrong shape: True, `_position_problem` names it)."""
    if len(observations) == 1:  # the plain call, a quarter of the stacked ones' cost
        q = observations[0].q
        return [q is None or bool(np.isfinite(q).all())]
    finite = [True] * len(observations)
    by_dof: dict[int, list[int]] = defaultdict(list)
    for i, (c, obs) in enumerate(zip(controllers, observations, strict=True)):
        dof = c.spec.dof
        if obs.q is not None and obs.q.shape == (dof,):
            by_dof[dof].append(i)
    for rows in by_dof.values():
        Q = np.array([observations[i].q for i in rows])
        for i, ok in zip(rows, np.isfinite(Q).all(axis=1).tolist(), strict=True):
            finite[i] = ok
    return finite


def _locate(
    controllers: Sequence[Controller],
    observations: Sequence[Observation],
    ready: Sequence[tuple[int, DSPolicy | DMPPolicy]],
) -> list[tuple[np.ndarray, np.ndarray, float]]:
    """For each ready robot: its end effector in its target's frame, its position Jacobian
    and its distance to the policy's goal, the same bits as `Kinematics.fk_jacobian`,
    `TargetFrame.to_local` and `np.linalg.norm` robot by robot."""
    if len(ready) == 1:  # the plain calls: half the cost of the stacked ones for one
        ((i, policy),) = ready
        x, J = controllers[i].kinematics.fk_jacobian(observations[i].q)
        x_local = observations[i].target.to_local(x)
        return [(x_local, J, float(np.linalg.norm(x_local - policy.goal)))]
    X, J = fk_jacobian_batch(
        [controllers[i].kinematics for i, _ in ready], [observations[i].q for i, _ in ready]
    )
    targets = [observations[i].target for i, _ in ready]
    position = np.array([t.position for t in targets]).reshape(-1, 3)
    rotation = np.array([t.rotation for t in targets]).reshape(-1, 3, 3)
    X_local = ((X - position)[:, None, :] @ rotation)[:, 0]
    D = X_local - np.array([policy.goal for _, policy in ready]).reshape(-1, 3)
    distance = np.sqrt((D[:, None, :] @ D[:, :, None])[:, 0, 0])  # as norm: a dot product
    return list(zip(X_local, J, distance.tolist(), strict=True))


def _joint_velocities(
    controllers: Sequence[Controller], drives: Sequence[_Drive]
) -> tuple[list[np.ndarray], list[bool], list[float]]:
    """The drives' Cartesian velocities, speed-limited and in the world frame, through the
    IK: one (dof,) array per drive, solved in one batch per kind of robot, whether each is
    all finite, and the share of the wanted speed the IK delivers (0.05 to 1)."""
    # np.array, not np.stack, on these lists of equal-shaped rows: a third of the cost.
    speed_factor = np.array([[c.options.speed_factor] for c in controllers])
    max_speed = np.array([[c.options.max_speed] for c in controllers])
    v_local = limit_speed(np.array([d.velocity for d in drives]), speed_factor, max_speed)
    # velocity_to_world of each row, with each robot's own target rotation.
    rotation = np.array([d.pending.observation.target.rotation for d in drives])
    v_world = np.einsum("nij,nj->ni", rotation, v_local)
    groups: dict[tuple, list[int]] = defaultdict(list)
    for row, c in enumerate(controllers):
        groups[c.ik_group].append(row)
    q_dot: list[np.ndarray] = [np.empty(0)] * len(drives)
    finite = [True] * len(drives)
    share = [1.0] * len(drives)
    for rows in groups.values():
        first = controllers[rows[0]]
        J = np.array([drives[r].pending.J for r in rows])
        solved = ik_step_batch(
            J,
            v_world[rows],
            np.array([drives[r].pending.observation.q for r in rows]),
            np.array([controllers[r].home for r in rows]),
            first.limits,
            first.options.period_s,
            first.options.ik,
        )
        wanted = np.linalg.norm(v_world[rows], axis=1)
        delivered = np.linalg.norm(np.einsum("nij,nj->ni", J, solved), axis=1)
        shares = np.clip(delivered / np.maximum(wanted, 1e-12), 0.05, 1.0)
        for r, row_q_dot, ok, row_share in zip(
            rows,
            solved,
            np.isfinite(solved).all(axis=1).tolist(),
            np.nan_to_num(shares, nan=1.0).tolist(),
            strict=True,
        ):
            q_dot[r], finite[r], share[r] = row_q_dot, ok, row_share
    return q_dot, finite, share


def _position_problem(q: np.ndarray | None, dof: int, finite: bool) -> str:
    if q is None:
        return "no positions"
    if q.shape != (dof,):
        return f"{q.size} positions for {dof} joints"
    if not finite:
        return "non-finite position"
    return ""


def _why_outside(inside: bool, confident: bool) -> str:
    if not inside:
        return "outside region C"
    return "" if confident else "below the confidence threshold"
