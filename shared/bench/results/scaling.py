"""Robots per process (`attractor bench runtime --json`, its `scaling` part): one
controller driving N robots at 50 Hz, GMR batched across them (ours) and one GMR per robot
(`--no-batch`), with the scaling curves."""

from __future__ import annotations

from shared.bench.results.data import Results
from shared.bench.results.figures import Figure, figures
from shared.bench.results.markdown import Block, ms, num, table, yes
from shared.bench.results.source import bench_command, missing, provenance, reproduce
from shared.bench.runtime.scaling import LATENESS_GOAL_S

TITLE = "Scaling: robots per process"
COMMAND = bench_command("runtime")
ROBOTS_GOAL = 100  # the runtime's goal: 100 robots at 50 Hz in one process
RATE_HZ = 50
FIGURE = Figure(
    "docs/img/runtime/scaling_quiet.png",
    "compute per tick, lateness p99 and missed ticks against the number of robots",
)


def _block(result: dict, title: str, body: str, reading: str) -> Block:
    return Block(title, body, reading, provenance(result, "runtime"), reproduce(COMMAND))


def _points(result: dict) -> dict[tuple[int, bool], dict]:
    return {(p["robots"], p["batch"]): p for p in result["scaling"]["points"]}


def _cell(point: dict | None) -> list[str]:
    if point is None:
        return ["-", "-"]
    if point.get("error"):
        return [f"not measured: {point['error']}", "no"]
    schedule = point["ticks"] + point["missed"]
    return [
        f"{num(point['compute_p50_ms'])} / {ms(point['compute_p99_ms'])},"
        f" {ms(point['lateness_p99_ms'])}, {point['missed']} of {schedule}",
        yes(point["holds_50hz"]),
    ]


def robots(result: dict) -> Block:
    scaling, by = result["scaling"], _points(result)
    counts = sorted({n for n, _ in by})
    rows = []
    for n in counts:
        ours, theirs = by.get((n, True)), by.get((n, False))
        ratio = "-"
        if ours and theirs and ours["compute_p50_ms"] and theirs["compute_p50_ms"]:
            ratio = f"{num(theirs['compute_p50_ms'] / ours['compute_p50_ms'])}x"
        rows.append([str(n), *_cell(ours), *_cell(theirs), ratio])
    stalled = [
        f"{p['running']} of {p['robots']} robots {'batched' if p['batch'] else 'one by one'}"
        for p in by.values()
        if p.get("running") is not None and p["running"] < p["robots"]
    ]
    stale = f" Still `running` at the end: only {', '.join(stalled)}." if stalled else ""
    reading = (
        f"The most robots that held 50 Hz (no missed tick, p99 lateness under"
        f" {num(LATENESS_GOAL_S * 1e3)} ms): {scaling['max_robots_at_50hz']} batched,"
        f" {scaling['max_robots_at_50hz_without_batching']} one by one; whose median tick fits"
        f" the period: {scaling['max_robots_compute_p50_under_period']} batched,"
        f" {scaling['max_robots_compute_p50_under_period_without_batching']} one by one"
        f" ({num(scaling['seconds_per_point'])} s per point, {scaling['arm']} arms).{stale}"
    )
    head = [
        "robots",
        "batched (ours): compute p50 / p99, lateness p99, missed",
        "holds 50 Hz",
        "one GMR per robot: the same",
        "holds 50 Hz",
        "one by one / batched, compute p50",
    ]
    return _block(result, "Robots in one controller", table(head, rows), reading)


def goal(result: dict) -> Block:
    point = _points(result).get((ROBOTS_GOAL, True))
    if point is None:
        measured, verdict = "not measured", "-"
    else:
        schedule = point["ticks"] + point["missed"]
        measured = (
            f"median tick {ms(point['compute_p50_ms'])}, p99 {ms(point['compute_p99_ms'])};"
            f" {point['missed']} of {schedule} ticks missed"
        )
        verdict = "met" if point["holds_50hz"] else "missed"
    period_ms = 1e3 / RATE_HZ
    reading = (
        "No run at that count."
        if point is None
        else f"The median tick {'fits' if point['compute_p50_ms'] < period_ms else 'overruns'}"
        f" the {num(period_ms)} ms period; the goal needs every tick on time."
    )
    rows = [[f"{ROBOTS_GOAL} robots at 50 Hz in one process", measured, verdict]]
    return _block(
        result, "Against the goal", table(["goal", "measured (batched)", "verdict"], rows), reading
    )


def render(results: Results) -> str:
    result = results.get("runtime")
    if not result or "scaling" not in result:
        return f"# {TITLE}\n\n{missing('runtime', COMMAND, 'the scaling runs')}\n"
    parts = [f"# {TITLE}", robots(result).markdown(), goal(result).markdown()]
    parts.append(figures([FIGURE], COMMAND + f" --png {FIGURE.path}"))
    return "\n\n".join(parts) + "\n"


def headline(results: Results) -> str | None:
    result = results.get("runtime")
    if not result or "scaling" not in result:
        return None
    scaling = result["scaling"]
    text = (
        f"most robots holding 50 Hz in one process: {scaling['max_robots_at_50hz']} batched,"
        f" {scaling['max_robots_at_50hz_without_batching']} one by one"
    )
    point = _points(result).get((ROBOTS_GOAL, True))
    if point:
        text += (
            f"; {ROBOTS_GOAL} robots: median tick {ms(point['compute_p50_ms'])},"
            f" {point['missed']} of {point['ticks'] + point['missed']} ticks missed"
        )
    return text
