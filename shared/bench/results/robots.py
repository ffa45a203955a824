"""The robot experiments (`attractor bench tasks --json`): Table IV's robot rows, items 1-4
(learning, generalisation, target shifts, perturbations) per arm, System 5 on the KATANA."""

from __future__ import annotations

import math
import statistics

from shared.bench.results.data import Results
from shared.bench.results.figures import Figure, figures
from shared.bench.results.markdown import Block, count, mm, num, percent, span, table, yes
from shared.bench.results.source import bench_command, missing, provenance, reproduce
from shared.eval.table_iv import METRIC_NAMES

TITLE = "Robot experiments: three simulated arms in the closed loop"
COMMAND = bench_command("tasks")
SECTIONS = ("learning", "generalisation", "shifts", "perturbations")


def _block(result: dict, title: str, body: str, reading: str) -> Block:
    return Block(title, body, reading, provenance(result, "tasks"), reproduce(COMMAND))


def _tasks(result: dict) -> list[dict]:
    """The tasks that ran (an entry with an error has no figures to show)."""
    return [t for t in result.get("tasks", []) if "metrics" in t]


def learning(result: dict) -> Block:
    rows, better = [], []
    for t in _tasks(result):
        paper = t.get("paper") or {}
        cells = []
        for m in METRIC_NAMES:
            cell = num(t["metrics"][m])
            at_or_below = m in paper and t["metrics"][m] <= paper[m]
            cells.append(f"**{cell}**" if at_or_below else cell)
        if paper:
            better.append(f"{sum(c.startswith('**') for c in cells)} of 6 on {t['task']}")
        rows.append([t["task"], "ours", str(t["n_demos"]), str(t["K"]), *cells])
        if paper:
            rows.append(
                [t["task"], "paper", str(paper["n_demos"]), str(paper["K"])]
                + [num(paper[m]) for m in METRIC_NAMES]
            )
    units = next((t["units"] for t in _tasks(result) if "units" in t), "")
    reading = (
        "Each closed-loop reproduction from a demonstration's start, scored against the"
        " demonstrations at their time stamps (bold: at or below the paper's;"
        f" {', '.join(better)}); units: {units}."
    )
    head = ["task", "run", "demos", "K", *METRIC_NAMES]
    return _block(result, "Learning: Table IV's robot rows", table(head, rows), reading)


def _push_force(push: dict) -> str:
    force = push.get("force_n")
    return "-" if not force else f"{num(math.hypot(*force))} N"


def _seconds(value: float | None) -> str:
    return "-" if value is None else f"{num(value)} s"


def _slowed_cell(slowed: dict) -> str:
    if "reached" in slowed:  # one velocity scale, one start (results before per-scale runs)
        return (
            f"{yes(slowed['reached'])}, {mm(slowed['deviation_m'])},"
            f" {_seconds(slowed['time_to_target_s'])}"
        )
    return "; ".join(
        f"{scale}x: {count(round(v['reached_fraction'] * v['starts']), v['starts'])},"
        f" {mm(v['max_deviation_m'])}"
        for scale, v in slowed.items()
    )


def _starts_cell(t: dict) -> str:
    home, random = t.get("from_home"), t.get("random_starts")
    if home is None:
        return "-"
    cell = f"{yes(home['reached'])}, {num(home['final_error_mm'])} mm"
    if random and random.get("starts"):
        reached = round(random["reached_fraction"] * random["starts"])
        cell += f"; {count(reached, random['starts'])}, {num(random['final_error_mm_max'])} mm"
    if random and random.get("not_run"):
        cell += f" ({len(random['not_run'])} not run: the simulator did not take the posture)"
    return cell


def items(result: dict) -> Block:
    rows = []
    for t in _tasks(result):
        reps, g, s = t["reproductions"], t["generalisation"], t["shifts"]
        push, slowed = t["push"], t["slowed"]
        reached = sum(r["reached"] for r in reps)
        rows.append(
            [
                t["task"],
                f"{count(reached, len(reps))}, {span([r['final_error_mm'] for r in reps], 'mm')}",
                f"{g['starts']}, {percent(g['reached_fraction'])},"
                f" {_seconds(g['median_time_s'])} ({_seconds(g['max_time_s'])})",
                f"{yes(s['reached_all'])}, "
                + " / ".join("-" if x is None else num(x) for x in s["times_s"])
                + " s",
                f"{yes(push['reached'])}, {_push_force(push)}, {mm(push['deviation_m'])},"
                f" {_seconds(push['time_to_target_s'])} ({_seconds(push['unperturbed_time_s'])})",
                _slowed_cell(slowed),
                _starts_cell(t),
            ]
        )
    head = [
        "task",
        "1. reproductions reached, final error",
        "2. starts, reached, median (max) time",
        "3. all shifts reached, time to positions 2-4",
        "4. push: reached, force, deviation, time (unperturbed)",
        "4. slowed: reached, largest deviation (per velocity scale)",
        "from home; random joint starts: reached, largest final error",
    ]
    tasks = _tasks(result)
    shares = [t["generalisation"]["reached_fraction"] for t in tasks]
    all_shifts = sum(t["shifts"]["reached_all"] for t in tasks)
    reading = (
        f"Generalisation reached {percent(min(shares))} to {percent(max(shares))} of the"
        f" starts on a plane at the demonstrations' start height; every target shift was"
        f" reached on {all_shifts} of {len(tasks)} arms. Deviation: the largest distance from"
        " the perturbed path to the unperturbed one (slowed: the largest over the first"
        " demonstration's start and every 5th grid start)."
        if tasks
        else "No task ran."
    )
    return _block(
        result, "Generalisation, target shifts, perturbations", table(head, rows), reading
    )


def system5(result: dict) -> Block | None:
    s = result.get("system5_katana")
    if not s or "starts" not in s:
        return None
    starts = s["starts"]
    times = [x["time_s"] for x in starts if x.get("time_s") is not None]
    deviations = [x["deviation_from_system5_m"] for x in starts]
    shifts = s.get("shifts") or {}
    rows = [
        [
            "the learned System 5, mapped into the workspace",
            f"K {s['K']}, checks passed: {yes(s['checks_passed'])}, region C converged"
            f" {percent(s['region_converged_fraction'])}",
        ],
        [
            "starts: the System 5 demonstrations' starts, mapped",
            f"{count(sum(x['reached'] for x in starts), len(starts))} reached",
        ],
        ["final error", span([x["final_error_mm"] for x in starts], "mm")],
        [
            "time to the goal",
            f"median {_seconds(statistics.median(times))} ({span(times, 's')})" if times else "-",
        ],
        [
            "path against the true System 5 trajectory from the same start",
            f"median {mm(statistics.median(deviations))}, max {mm(max(deviations))}",
        ],
    ]
    if shifts:
        rows.append(
            [
                f"the object jumps through {len(shifts.get('targets', []))} positions",
                f"all reached: {yes(shifts['reached_all'])}; "
                + " / ".join("-" if x is None else num(x) for x in shifts["times_s"])
                + " s after each jump",
            ]
        )
    reading = (
        f"System 5 (Eq. 17) learned from its demonstrations, carried {num(s['scale_m_per_unit'])}"
        f" m per unit onto the KATANA with its attractor above the brick, and driven by the"
        f" same controller; the section took {_seconds(s.get('seconds'))}."
    )
    return _block(result, "System 5 on the KATANA", table(["measure", "value"], rows), reading)


def _figures(result: dict) -> list[Figure]:
    out = []
    for t in _tasks(result):
        for section in SECTIONS:
            out.append(
                Figure(
                    f"docs/img/tasks/{t['task']}_{section}.png",
                    f"{t['task']}: {section}",
                    inline=t["task"] == "katana_brick",
                )
            )
    if result.get("system5_katana"):
        for name, caption in (("", "closed-loop paths"), ("_shifts", "the brick jumps")):
            out.append(
                Figure(
                    f"docs/img/tasks/system5_katana{name}.png",
                    f"System 5 on the KATANA: {caption}",
                    drawn_as=f"katana_brick_system5{name}.png",
                )
            )
    return out


def render(results: Results) -> str:
    result = results.get("tasks")
    if not result:
        return f"# {TITLE}\n\n{missing('tasks', COMMAND, 'the robot experiments')}\n"
    blocks = [learning(result), items(result), system5(result)]
    parts = [f"# {TITLE}", *(b.markdown() for b in blocks if b)]
    parts.append(figures(_figures(result), COMMAND + " --out-dir out/tasks"))
    return "\n\n".join(parts) + "\n"


def headline(results: Results) -> str | None:
    result = results.get("tasks")
    tasks = _tasks(result) if result else []
    if not tasks:
        return None
    reps = [r for t in tasks for r in t["reproductions"]]
    shares = [t["generalisation"]["reached_fraction"] for t in tasks]
    shifted = sum(t["shifts"]["reached_all"] for t in tasks)
    text = (
        f"{len(tasks)} arms: {count(sum(r['reached'] for r in reps), len(reps))} reproductions"
        f" reached; generalisation {percent(min(shares))} to {percent(max(shares))} of the starts;"
        f" every target shift reached on {shifted} of {len(tasks)} arms"
    )
    homes = [t["from_home"]["reached"] for t in tasks if "from_home" in t]
    if homes:
        text += f"; from home {count(sum(homes), len(homes))}"
    randoms = [t["random_starts"] for t in tasks if t.get("random_starts", {}).get("starts")]
    if randoms:
        reached = sum(round(r["reached_fraction"] * r["starts"]) for r in randoms)
        text += f", from random joint postures {count(reached, sum(r['starts'] for r in randoms))}"
        not_run = sum(len(r.get("not_run", [])) for r in randoms)
        text += f" ({not_run} not run)" if not_run else ""
    slowed = [v for t in tasks for v in t.get("slowed", {}).values() if isinstance(v, dict)]
    if slowed:
        worst = max(v["max_deviation_m"] for v in slowed)
        text += f"; slowed 0.5x and 0.25x: paths within {mm(worst)} of the unslowed"
    s5 = result.get("system5_katana")
    if s5 and s5.get("starts"):
        reached = sum(x["reached"] for x in s5["starts"])
        text += f"; System 5 on the KATANA {count(reached, len(s5['starts']))}"
    return text
