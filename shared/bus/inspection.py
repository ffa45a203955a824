"""`attractor inspect`: what a recording says about its run, as data and as text.

Times are seconds of log time (when the recorder received a message) from the first
message. A crash-cut file (no summary section) is read as far as it goes, as the replay
reads it. Older recordings without the controller's events or loop health fall back to
the commands' model labels and the status's own tick figures.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np
from pydantic import BaseModel

from shared.bus.mcap_log import LoggedMessage, read_log
from shared.bus.messages import (
    ControllerEvent,
    ControllerStatus,
    JointVelocityCommand,
    LoopHealth,
    ModelProvenance,
    TargetPose,
)
from shared.foxglove.messages import LOG_LEVELS, Log

MOVED_M = 1e-4  # a target pose this far from the last is a shift (as the demo counts them)
SETTLED_S = 0.5  # moves closer together than this are one shift (a target being carried)
REACH_M = 0.005  # reached: converged, or this close (the demo's rule)
NOTABLE_LEVEL = LOG_LEVELS["WARNING"]  # log lines from this level up are listed
NOTABLE_SHOWN = 20  # at most this many listed in the text (all of them in the JSON)
LEVEL_NAMES = {v: k for k, v in LOG_LEVELS.items()}
NOTABLE = {name for name, level in LOG_LEVELS.items() if level >= NOTABLE_LEVEL}


class TopicSummary(BaseModel):
    topic: str
    schema_name: str | None
    messages: int
    rate_hz: float | None


class ModelUse(BaseModel):
    model: str
    provenance: ModelProvenance | None = None
    from_s: float
    to_s: float


class StateChange(BaseModel):
    at_s: float
    state: str
    detail: str = ""


class HealthSummary(BaseModel):
    seconds: int
    ticks: int
    missed: int
    lateness_p99_s: float | None  # the worst second's p99
    lateness_max_s: float | None
    compute_p99_s: float | None  # the worst second's
    stale_ticks: int
    worst_second_at_s: float | None
    source: str  # "health" (per second) or "status" (the status's own figures)


class Reach(BaseModel):
    target: str
    shift_at_s: float
    reached_at_s: float | None
    seconds: float | None  # from the shift's end to within REACH_M
    since_motion_start_s: float | None


class RobotSummary(BaseModel):
    robot: str
    models: list[ModelUse]
    states: list[StateChange]
    health: HealthSummary | None
    motion_started_at_s: float | None
    reaches: list[Reach]


class TargetShift(BaseModel):
    at_s: float
    moved_m: float
    position: list[float]


class TargetSummary(BaseModel):
    target: str
    poses: int
    shifts: list[TargetShift]


class LogLine(BaseModel):
    at_s: float
    service: str
    level: str
    message: str


class ServiceLogs(BaseModel):
    service: str
    lines: int
    by_level: dict[str, int]


class RecordingSummary(BaseModel):
    path: str
    damaged: bool
    error: str = ""
    messages: int
    duration_s: float
    start_ns: int | None
    topics: list[TopicSummary]
    robots: list[RobotSummary]
    targets: list[TargetSummary]
    logs: list[ServiceLogs] = []
    notable_logs: list[LogLine] = []  # warnings and errors, in time order


def _level(level: int) -> str:
    return LEVEL_NAMES.get(level, "UNKNOWN")


def _logs(found: list[tuple[float, str, Log]]) -> tuple[list[ServiceLogs], list[LogLine]]:
    per_service: dict[str, dict[str, int]] = defaultdict(lambda: defaultdict(int))
    notable = []
    for t, service, line in found:
        per_service[service][_level(line.level)] += 1
        if line.level >= NOTABLE_LEVEL:
            notable.append(
                LogLine(at_s=t, service=service, level=_level(line.level), message=line.message)
            )
    logs = [
        ServiceLogs(service=name, lines=sum(levels.values()), by_level=dict(levels))
        for name, levels in sorted(per_service.items())
    ]
    return logs, notable


def _topics(messages: list[LoggedMessage]) -> list[TopicSummary]:
    by_topic: dict[str, list[LoggedMessage]] = defaultdict(list)
    for m in messages:
        by_topic[m.topic].append(m)
    out = []
    for topic, ms in sorted(by_topic.items()):
        span = (ms[-1].log_time_ns - ms[0].log_time_ns) / 1e9
        rate = (len(ms) - 1) / span if len(ms) > 1 and span > 0 else None
        out.append(
            TopicSummary(topic=topic, schema_name=ms[0].schema_name, messages=len(ms), rate_hz=rate)
        )
    return out


def _segment(key: str, index: int) -> str:
    return key.split("/")[index]


def _targets(found: list[tuple[float, str, TargetPose]]) -> list[TargetSummary]:
    by_target: dict[str, list[tuple[float, TargetPose]]] = defaultdict(list)
    for t, name, pose in found:
        by_target[name].append((t, pose))
    out = []
    for name, poses in sorted(by_target.items()):
        shifts: list[TargetShift] = []
        last, last_move = None, -np.inf
        for t, pose in poses:
            p = pose.pose.position
            x = np.array([p.x, p.y, p.z])
            if last is not None and np.linalg.norm(x - last) > MOVED_M:
                moved = float(np.linalg.norm(x - last))
                if shifts and t - last_move < SETTLED_S:  # still moving: the same shift
                    shifts[-1] = TargetShift(
                        at_s=t, moved_m=shifts[-1].moved_m + moved, position=x.tolist()
                    )
                else:
                    shifts.append(TargetShift(at_s=t, moved_m=moved, position=x.tolist()))
                last_move = t
            last = x
        out.append(TargetSummary(target=name, poses=len(poses), shifts=shifts))
    return out


def _models(
    events: list[tuple[float, ControllerEvent]],
    commands: list[tuple[float, JointVelocityCommand]],
    end_s: float,
) -> list[ModelUse]:
    """From the model-swap events, else from the commands' model labels as they change."""
    swaps = [(t, e.model, e.provenance) for t, e in events if e.event == "model_swap"]
    if not swaps:
        for t, c in commands:
            if c.model and (not swaps or swaps[-1][1] != c.model):
                swaps.append((t, c.model, c.provenance))
    return [
        ModelUse(
            model=m, provenance=p, from_s=t, to_s=swaps[i + 1][0] if i + 1 < len(swaps) else end_s
        )
        for i, (t, m, p) in enumerate(swaps)
    ]


def _states(statuses: list[tuple[float, ControllerStatus]]) -> list[StateChange]:
    out: list[StateChange] = []
    for t, s in statuses:
        if not out or out[-1].state != s.state:
            out.append(StateChange(at_s=t, state=s.state, detail=s.detail))
    return out


def _health(
    health: list[tuple[float, LoopHealth]], statuses: list[tuple[float, ControllerStatus]]
) -> HealthSummary | None:
    if health:
        worst_t, worst = max(health, key=lambda h: (h[1].missed, h[1].lateness_max_s or 0.0))
        p99 = [h.lateness_p99_s for _, h in health if h.lateness_p99_s is not None]
        top = [h.lateness_max_s for _, h in health if h.lateness_max_s is not None]
        compute = [h.compute_p99_s for _, h in health if h.compute_p99_s is not None]
        return HealthSummary(
            seconds=len(health),
            ticks=sum(h.ticks for _, h in health),
            missed=sum(h.missed for _, h in health),
            lateness_p99_s=max(p99) if p99 else None,
            lateness_max_s=max(top) if top else None,
            compute_p99_s=max(compute) if compute else None,
            stale_ticks=sum(h.stale_ticks for _, h in health),
            worst_second_at_s=worst_t,
            source="health",
        )
    ticks = next((s.ticks for _, s in reversed(statuses) if s.ticks is not None), None)
    if ticks is None:
        return None
    return HealthSummary(
        seconds=0,
        ticks=ticks.ticks,
        missed=ticks.missed,
        lateness_p99_s=ticks.lateness_p99_s,
        lateness_max_s=ticks.lateness_max_s,
        compute_p99_s=ticks.compute_p99_s,
        stale_ticks=0,
        worst_second_at_s=None,
        source="status",
    )


def _reached(s: ControllerStatus) -> bool:
    return s.state == "converged" or (
        s.distance_to_target is not None and s.distance_to_target <= REACH_M
    )


def _reaches(
    statuses: list[tuple[float, ControllerStatus]],
    targets: list[TargetSummary],
    motion_start: float | None,
) -> list[Reach]:
    """For each shift of the robot's target after its motion began: when it got there."""
    if motion_start is None:
        return []
    followed = {s.target for _, s in statuses}
    out = []
    for target in targets:
        if target.target not in followed:
            continue
        for shift in target.shifts:
            if shift.at_s < motion_start:
                continue  # teaching moves the target before any model drives the robot
            reached_at = next(
                (
                    t
                    for t, s in statuses
                    if t > shift.at_s and s.target == target.target and s.model and _reached(s)
                ),
                None,
            )
            out.append(
                Reach(
                    target=target.target,
                    shift_at_s=shift.at_s,
                    reached_at_s=reached_at,
                    seconds=None if reached_at is None else reached_at - shift.at_s,
                    since_motion_start_s=None if reached_at is None else reached_at - motion_start,
                )
            )
    return out


def inspect_recording(path: Path | str) -> RecordingSummary:
    """The summary of one recording (the prefix is read off each key's shape)."""
    messages, report = read_log(path)
    t0 = messages[0].log_time_ns if messages else None

    def at(m: LoggedMessage) -> float:
        return (m.log_time_ns - t0) / 1e9

    per_robot: dict[str, dict[str, list]] = defaultdict(lambda: defaultdict(list))
    target_poses: list[tuple[float, str, TargetPose]] = []
    log_lines: list[tuple[float, str, Log]] = []
    for m in messages:
        message = m.message
        if isinstance(message, ControllerStatus):
            per_robot[message.robot]["status"].append((at(m), message))
        elif isinstance(message, LoopHealth):
            per_robot[message.robot]["health"].append((at(m), message))
        elif isinstance(message, ControllerEvent):
            per_robot[message.robot]["events"].append((at(m), message))
        elif isinstance(message, JointVelocityCommand):
            per_robot[_segment(m.topic, -2)]["commands"].append((at(m), message))
        elif isinstance(message, TargetPose):
            target_poses.append((at(m), _segment(m.topic, -2), message))
        elif isinstance(message, Log):
            log_lines.append((at(m), _segment(m.topic, -1), message))
    end_s = at(messages[-1]) if messages else 0.0
    targets = _targets(target_poses)
    robots = []
    for robot, found in sorted(per_robot.items()):
        statuses = found["status"]
        start = next((t for t, s in statuses if s.model and s.state != "idle"), None)
        robots.append(
            RobotSummary(
                robot=robot,
                models=_models(found["events"], found["commands"], end_s),
                states=_states(statuses),
                health=_health(found["health"], statuses),
                motion_started_at_s=start,
                reaches=_reaches(statuses, targets, start),
            )
        )
    logs, notable = _logs(log_lines)
    return RecordingSummary(
        path=str(path),
        damaged=report.damaged,
        error=report.error,
        messages=len(messages),
        duration_s=end_s,
        start_ns=t0,
        topics=_topics(messages),
        robots=robots,
        targets=targets,
        logs=logs,
        notable_logs=notable,
    )


def _ms(seconds: float | None) -> str:
    return "-" if seconds is None else f"{seconds * 1e3:.2f} ms"


def _s(seconds: float | None) -> str:
    return "-" if seconds is None else f"{seconds:.2f} s"


def format_summary(s: RecordingSummary) -> str:
    """The summary for people."""
    lines = [
        f"{s.path}: {s.messages} messages over {s.duration_s:.1f} s on {len(s.topics)} topics"
        + (f" (damaged: {s.error}; read up to the damage)" if s.damaged else ""),
        "topics:",
    ]
    width = max((len(t.topic) for t in s.topics), default=10)
    for t in s.topics:
        rate = "-" if t.rate_hz is None else f"{t.rate_hz:.1f} Hz"
        lines.append(
            f"  {t.topic:<{width}}  {t.messages:>7}  {rate:>9}  {t.schema_name or '(no schema)'}"
        )
    for target in s.targets:
        lines.append(f"target {target.target}: {target.poses} poses, {len(target.shifts)} shift(s)")
        for shift in target.shifts:
            where = ", ".join(f"{v:.3f}" for v in shift.position)
            lines.append(f"  {_s(shift.at_s)}  moved {shift.moved_m * 1e3:.1f} mm to ({where})")
    for r in s.robots:
        lines.append(f"robot {r.robot}:")
        for use in r.models:
            data = (
                f", data {use.provenance.dataset[:12]}"
                if use.provenance and use.provenance.dataset
                else ""
            )
            ref = f" (from {use.provenance.ref})" if use.provenance and use.provenance.ref else ""
            lines.append(f"  model {use.model}{ref}{data}: {_s(use.from_s)} to {_s(use.to_s)}")
        for change in r.states:
            detail = f" ({change.detail})" if change.detail else ""
            lines.append(f"  {_s(change.at_s)}  {change.state}{detail}")
        if r.health is not None:
            h = r.health
            worst = (
                f", worst second at {_s(h.worst_second_at_s)}"
                if h.worst_second_at_s is not None
                else ""
            )
            lines.append(
                f"  loop: {h.ticks} ticks, {h.missed} missed, lateness p99 {_ms(h.lateness_p99_s)} "
                f"(max {_ms(h.lateness_max_s)}), compute p99 {_ms(h.compute_p99_s)}, "
                f"{h.stale_ticks} stale ticks{worst}"
            )
        for reach in r.reaches:
            got = "not reached"
            if reach.reached_at_s is not None:
                since = _s(reach.since_motion_start_s)
                got = f"reached in {_s(reach.seconds)} ({since} from the motion's start)"
            lines.append(f"  shift of {reach.target} at {_s(reach.shift_at_s)}: {got}")
    lines += _format_logs(s)
    return "\n".join(lines)


def _format_logs(s: RecordingSummary) -> list[str]:
    if not s.logs:
        return []

    def count(g: ServiceLogs) -> str:
        notable = [f"{n} {level.lower()}" for level, n in g.by_level.items() if level in NOTABLE]
        return f"{g.service} {g.lines}" + (f" ({', '.join(notable)})" if notable else "")

    counts = ", ".join(count(g) for g in s.logs)
    lines = [f"logs: {counts}"]
    for line in s.notable_logs[:NOTABLE_SHOWN]:
        lines.append(f"  {_s(line.at_s)}  {line.service} {line.level}: {line.message}")
    if len(s.notable_logs) > NOTABLE_SHOWN:
        lines.append(f"  ... and {len(s.notable_logs) - NOTABLE_SHOWN} more (all in --json)")
    return lines
