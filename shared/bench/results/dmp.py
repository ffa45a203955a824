"""The comparison with DMP: the paper's Sec. V-G scenarios on synthetic data (`attractor
bench dmp --json`) and the DMP in the same closed loop on the iCub (the `dmp` section of
`attractor bench tasks --json`)."""

from __future__ import annotations

import math

from shared.bench.dmp import ROWS
from shared.bench.results.data import Results
from shared.bench.results.figures import Figure, figures
from shared.bench.results.markdown import Block, count, mm, num, table, yes
from shared.bench.results.source import bench_command, missing, provenance, reproduce

TITLE = "Comparison with DMP"
DMP_COMMAND = bench_command("dmp")
TASKS_COMMAND = bench_command("tasks")
OVERLAYS = (Figure("docs/img/dmp/dmp_overlays.png", "Ours vs DMP: the Sec. V-G scenarios"),)
LOOP_FIGURES = tuple(
    Figure(f"docs/img/tasks/dmp_{name}.png", caption, drawn_as=f"icub_pingpong_dmp_{name}.png")
    for name, caption in (
        ("shifts", "ours and the DMP while the target jumps through four positions"),
        ("side_shifts", "the target jumps sideways early in the motion, both ways"),
        ("generalisation", "from a grid of starts: ours and the DMP"),
    )
)


# ------------------------------------------------------------------ attractor bench dmp
def _metrics(key: str) -> tuple[str, ...]:
    return next(metrics for prefix, metrics in ROWS if key.startswith(prefix))


def scenarios(result: dict, dataset: dict) -> Block:
    names = list(next(iter(dataset["scenarios"].values())).keys())
    rows = []
    for key, per in dataset["scenarios"].items():
        label = per[names[0]].get("case", key) if key.startswith("generalise") else key
        for metric in _metrics(key):
            rows.append([label, metric, *(num(per[n].get(metric), 4) for n in names)])
    ours = dataset["fit"]["ours"]
    checks = (
        "its checks passed" if ours.get("passed") else f"its checks failed: {ours.get('failure')}"
    )
    gaps = dataset.get("dmp_vs_movement_primitives_max_gap_over_extent") or {}
    cross = (
        f" Our DMP and movement_primitives' differ by at most {num(max(gaps.values()) * 100)} % of"
        " the extent over the demonstrated duration."
        if gaps
        else ""
    )
    reading = (
        f"Ours K={ours.get('k')} on {dataset['n_train']} demonstrations ({checks}); the DMP on"
        f" demonstration {dataset['dmp_demonstration']}; extent {num(dataset['extent'])}, target"
        f" tolerance {num(dataset['tolerance'])}.{cross}"
    )
    return Block(
        dataset["title"],
        table(["scenario", "metric", *names], rows),
        reading,
        provenance(result, "dmp"),
        reproduce(DMP_COMMAND),
    )


# ------------------------------------------------------- the dmp section of bench tasks
def _reach(run: dict, time_key: str = "time_to_target_s") -> str:
    time = run.get(time_key)
    return f"{yes(run['reached'])}, " + ("-" if time is None else f"{num(time)} s")


def _times(times: list[float | None]) -> str:
    return " / ".join("not before the next jump" if t is None else f"{num(t)} s" for t in times)


def _arrivals(arrivals: list[dict]) -> str:
    return ", ".join(
        f"{a['position']}{' (mid-motion)' if a['mid_motion'] else ''}: {num(a['arrival_deg'])} deg"
        for a in arrivals
    )


def _reproduction(run: dict) -> str:
    return f"{_reach(run)}, {mm(run['deviation_from_demos_m'])}"


def _grid(run: dict, starts: int) -> str:
    return count(round(run["reached_fraction"] * starts), starts)


def in_the_loop(result: dict) -> Block | None:
    d = result.get("dmp")
    if not d or "reproduction" not in d:
        return None
    g, s = d["generalisation"], d["shifts"]
    methods = ("ours", "dmp")

    def row(label: str, cell) -> list[str]:
        return [label, *(cell(m) for m in methods)]

    rows = [
        row(
            "from the DMP's own demonstration's start: reached, time, path from the demonstrations",
            lambda m: _reproduction(d["reproduction"][m]),
        ),
        row(
            f"generalisation, {g['starts']} reachable starts of a {g['grid']} grid: reached",
            lambda m: _grid(g[m], g["starts"]),
        ),
        row(
            "the same: median time; median (max) path distance from the demonstrations",
            lambda m: (
                f"{num(g[m]['median_time_s'])} s; {mm(g[m]['median_deviation_m'])}"
                f" ({mm(g[m]['max_deviation_m'])})"
            ),
        ),
        row(
            f"{len(s['targets'])} target positions: time to each new goal after its jump",
            lambda m: _times(s[m]["times_s"]),
        ),
        row(
            "arrival angle against the demonstrations', per position",
            lambda m: _arrivals(s[m]["arrivals"]),
        ),
    ]
    for side, jump in d.get("side_shifts", {}).items():
        if not isinstance(jump, dict):
            continue
        size = mm(math.hypot(*jump["offset_m"]))
        rows.append(
            row(
                f"sideways jump early in the motion, {size}, {side}: reached, time, arrival",
                lambda m, j=jump: f"{_reach(j[m], 'time_s')}, {num(j[m]['arrival_deg'])} deg",
            )
        )
    rows += [
        row(
            "push half way: reached, deviation from its unperturbed run",
            lambda m: f"{yes(d['push'][m]['reached'])}, {mm(d['push'][m]['deviation_m'])}",
        ),
        row(
            "velocity limits halved: reached, time, deviation",
            lambda m: f"{_reach(d['slowed'][m])}, {mm(d['slowed'][m]['deviation_m'])}",
        ),
    ]
    mid = {m: next((a for a in s[m]["arrivals"] if a["mid_motion"]), None) for m in methods}
    after = (
        f" After the mid-motion jump ours arrived {num(mid['ours']['arrival_deg'])} deg from the"
        f" demonstrations' direction, the DMP {num(mid['dmp']['arrival_deg'])} deg (within"
        f" {num(d['right_side_deg'])} deg is the right side)."
        if mid["ours"] and mid["dmp"]
        else ""
    )
    reading = (
        f"On {d['task']}, the DMP fitted to demonstration {d['dmp_demonstration']} reached"
        f" {_grid(g['dmp'], g['starts'])} of the grid's starts, ours"
        f" {_grid(g['ours'], g['starts'])}." + after
    )
    return Block(
        f"DMP in the same loop ({d['task']})",
        table([d["task"], "ours", "DMP"], rows),
        reading,
        provenance(result, "tasks"),
        reproduce(TASKS_COMMAND),
    )


def render(results: Results) -> str:
    parts = [f"# {TITLE}"]
    synthetic = results.get("dmp")
    if synthetic:
        parts += [scenarios(synthetic, ds).markdown() for ds in synthetic["datasets"]]
        parts.append(figures(OVERLAYS, DMP_COMMAND + " --out-dir out/dmp"))
    else:
        parts.append(missing("dmp", DMP_COMMAND, "the Sec. V-G scenarios on synthetic data"))
    tasks = results.get("tasks")
    loop = in_the_loop(tasks) if tasks else None
    if loop:
        parts += [loop.markdown(), figures(LOOP_FIGURES, TASKS_COMMAND + " --out-dir out/tasks")]
    else:
        parts.append(missing("tasks", TASKS_COMMAND, "the DMP in the closed loop"))
    return "\n\n".join(parts) + "\n"


def headline(results: Results) -> str | None:
    tasks = results.get("tasks")
    d = tasks.get("dmp") if tasks else None
    if not d or "generalisation" not in d:
        return None
    g = d["generalisation"]
    return (
        f"{d['task']} in the closed loop: starts of a grid reached, ours"
        f" {_grid(g['ours'], g['starts'])}, the DMP {_grid(g['dmp'], g['starts'])}"
    )
