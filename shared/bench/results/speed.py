"""The speed of the loop's parts (`attractor bench runtime --json`): one tick piece by
piece, the learning core's read-out and fit, the bus and the trainer; each beside its
baseline, run in the same bench."""

from __future__ import annotations

from shared.bench.results.markdown import Block, ms, num, seconds, table, yes
from shared.bench.results.source import bench_command, provenance, reproduce

COMMAND = bench_command("runtime")


def _block(result: dict, title: str, body: str, reading: str) -> Block:
    return Block(title, body, reading, provenance(result, "runtime"), reproduce(COMMAND))


def tick_cost(result: dict) -> Block:
    cost = result["loop"]["tick_cost"]
    rows = []
    for name, row in cost.items():
        if name == "arm":
            continue
        ours = row["ours_s"]
        spread = (
            f" [{seconds(ours['low'])} - {seconds(ours['high'])}]" if "low" in ours else " (sum)"
        )
        rows.append(
            [
                name,
                seconds(ours["median"]) + spread,
                f"`{row['baseline']}`" if "baseline" in row else "",
                seconds(row["baseline_s"]["median"]) if "baseline" in row else "",
                f"{num(row['ratio'])}x" if "ratio" in row else "",
            ]
        )
    arm = cost["arm"]
    repeats = next(
        (r["ours_s"].get("repeats") for r in cost.values() if "repeats" in r.get("ours_s", {})),
        None,
    )
    reading = (
        f"{arm['name']}, {arm['dof']} DOF, K = {arm['K']}, no simulator running; the median of"
        f" {repeats} repeats [range]; ratio = baseline / ours."
    )
    head = ["piece", "ours, median [range]", "baseline", "baseline time", "ratio"]
    return _block(result, "One tick, piece by piece", table(head, rows), reading)


def learning_core(result: dict) -> Block:
    rows = []
    for row in [*result.get("inference", []), *result.get("training", [])]:
        budget = row.get("budget_s")
        rows.append(
            [
                row["name"],
                seconds(row["ours_s"]),
                f"`{row['baseline']}`",
                seconds(row["baseline_s"]),
                f"{num(row['ratio'])}x",
                seconds(budget),
                "" if budget is None else yes(row["ours_s"] <= budget),
            ]
        )
    within = sum(r[-1] == "yes" for r in rows)
    budgets = sum(r[-1] != "" for r in rows)
    reading = (
        f"Within budget on {within} of {budgets} budgeted measures; ratio = baseline / ours,"
        " the baseline run in the same process on the same inputs (a LASA S-shape model)."
    )
    head = ["measure", "ours", "baseline", "baseline time", "ratio", "budget", "within"]
    return _block(result, "The learning core's speed", table(head, rows), reading)


def bus(result: dict) -> Block:
    lat, rec = result["bus"]["latency"], result["bus"]["recorder"]
    trainer = result["trainer"]
    th, busy, idle = (
        trainer["throughput"],
        trainer["healthz_while_two_jobs_run"],
        trainer["healthz_idle"],
    )
    rows = [
        [
            f"bus hop between two processes ({lat['messages']} messages at 1 kHz)",
            ", ".join(f"{q} {num(lat[f'{q}_us'])} us" for q in ("p50", "p99", "max")),
        ],
        [
            f"recorder, {rec['messages']} messages flat out",
            f"{num(rec['recorder_msgs_per_s'])} messages/s on disk, {rec['lost']} lost,"
            f" in order: {yes(rec['in_order'])}",
        ],
        [
            f"trainer throughput ({trainer['executor']})",
            f"{num(th['jobs_per_minute'])} jobs/min, {th['succeeded']} of {th['jobs']} succeeded",
        ],
        [
            "trainer `/healthz` while two jobs run (with none)",
            f"p50 {ms(busy['p50_ms'])}, p99 {ms(busy['p99_ms'])} (p50 {ms(idle['p50_ms'])},"
            f" p99 {ms(idle['p99_ms'])})",
        ],
    ]
    reading = (
        "As `attractor bench bus` and `attractor bench trainer` measure them, run from the"
        " runtime bench on the same machine."
    )
    return _block(result, "Bus and trainer", table(["measure", "figure"], rows), reading)
