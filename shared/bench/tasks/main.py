"""`attractor bench tasks`: the paper's robot experiments (Sec. V) end to end, through the
real services in lock-step.

Per task (katana_brick, hoap3_box, icub_pingpong), on a stack of its own (bench/
tasks_stack.py: hub, trainer, simulator --lockstep, tracker --clock sim, controller
--lockstep, a recorder per section): `attractor teach` plays N_DEMOS demonstrations, the
trainer fits them (REST), the controller follows `TASK@production`; then each section of
bench/tasks_sections.py runs on it: learning (Table IV's robot rows), generalisation
(Fig. 21-II), target shifts (Fig. 21-I), perturbations (push, slowed robot).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from shared.bench.provenance import code_version, log, run_on
from shared.cli.parser import Help
from shared.cli.paths import check_files, check_folder, write_json

N_DEMOS = 4  # as in the paper's Table IV robot rows
QUICK_TASK = "hoap3_box"
QUICK_FIT: dict = {}  # FitOptions overrides with --quick (none: the same model as the full run)


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "tasks", help="the paper's robot experiments through the real services (lock-step)"
    )
    p.add_argument("--tasks", help=Help("comma-separated", f"every task; --quick: {QUICK_TASK}"))
    p.add_argument(
        "--quick", action="store_true", help="one task, a 3 x 3 grid of starts, no recordings"
    )
    p.add_argument("--json", metavar="PATH", help="write the result as JSON")
    p.add_argument("--out-dir", default="out/tasks", help="PNGs, MCAP recordings, logs")
    p.add_argument(
        "--record",
        action=argparse.BooleanOptionalAction,
        help=Help(
            "an MCAP recording per task and section in --out-dir", "on, but not with --quick"
        ),
    )
    p.add_argument("--sections", help=Help("comma-separated section names", "every section"))
    p.set_defaults(handler=run)


def run_task(name: str, args: argparse.Namespace, out_dir: Path) -> tuple[dict, dict]:
    """(the task's entry, top-level sections' results) from one stack."""
    from shared.bench.tasks.context import TaskContext
    from shared.bench.tasks.sections import SECTIONS
    from shared.bench.tasks.stack import TaskStack

    wanted = set(args.sections.split(",")) if args.sections else None
    started = time.perf_counter()
    entry: dict = {"task": name}
    top: dict = {}
    work = out_dir / "work" / name
    seconds = entry["seconds"] = {}
    with TaskStack(name, work, out_dir / f"{name}-services.log") as stack:
        seconds["stack"] = round(time.perf_counter() - started, 1)
        entry["robot"] = stack.robot
        record = not args.quick if args.record is None else args.record
        if record:
            stack.start_recorder(out_dir / f"{name}-teach.mcap")
        t0 = time.perf_counter()
        demos = stack.teach(N_DEMOS)
        seconds["teach"] = round(time.perf_counter() - t0, 1)
        if record:
            stack.stop_recorder()
        t0 = time.perf_counter()
        fit_options = QUICK_FIT if args.quick else {}
        entry["fit_options"] = fit_options
        model = stack.train(demos, fit_options)
        seconds["train"] = round(time.perf_counter() - t0, 1)
        log(f"{name}: {len(demos)} demonstrations taught, {model.name}@{model.version} K={model.K}")
        stack.start_tracker()
        stack.start_controller()
        ctx = TaskContext(stack, model, demos, out_dir, quick=args.quick, record=record)
        if record:
            ctx.recordings.append(str(out_dir / f"{name}-teach.mcap"))
        for section in SECTIONS:
            if not section.applies_to(name) or (wanted and section.name not in wanted):
                continue
            t0 = time.perf_counter()
            log(f"{name}: {section.name}")
            try:
                ctx.ensure_loop()
                with ctx.recording(section.name):
                    result = section.run(ctx, args.quick)
            except Exception as error:  # a failed section is reported, the others still run
                log(f"{name}: {section.name} FAILED: {error}")
                result = {"error": f"{type(error).__name__}: {error}"}
                if not section.top_level:
                    result = {f"{section.name}_error": result["error"]}
            result_seconds = round(time.perf_counter() - t0, 1)
            if section.top_level:
                top[section.name] = {**result, "seconds": result_seconds}
            else:
                entry.update(result)
                seconds[section.name] = result_seconds
        entry["figures"] = ctx.figures
        entry["recordings"] = ctx.recordings
    seconds["total"] = round(time.perf_counter() - started, 1)
    return entry, top


# ----------------------------------------------------------------------------- output
def _fmt(value, digits: int = 3) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "NO"
    if isinstance(value, int):
        return str(value)
    return f"{value:.{digits}g}"


def table(entries: list[dict]) -> str:
    """Table IV's robot rows, ours beside the paper's, then items 2-4 per task."""
    from shared.eval.table_iv import METRIC_NAMES

    head = ["task", "run", "demos", "K", *METRIC_NAMES]
    rows = [head]
    for e in entries:
        if "metrics" in e:
            m = e["metrics"]
            rows.append(
                [
                    e["task"],
                    "ours (cm)",
                    str(e["n_demos"]),
                    str(e["K"]),
                    *[_fmt(m[k]) for k in METRIC_NAMES],
                ]
            )
        paper = e.get("paper")
        if paper:
            rows.append(
                [
                    e["task"],
                    "paper",
                    str(paper["n_demos"]),
                    str(paper["K"]),
                    *[_fmt(paper[k]) for k in METRIC_NAMES],
                ]
            )
    widths = [max(len(r[i]) for r in rows) for i in range(len(head))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)) for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    lines.append("")
    for e in entries:
        lines.append(f"{e['task']} ({e.get('robot', '?')}):")
        if "reproductions" in e:
            errors = [r["final_error_mm"] for r in e["reproductions"]]
            lines.append(
                f"  reproductions from the {len(errors)} demonstrations' starts: all reached "
                f"{_fmt(e['all_reached'])}, final error {min(errors):.2f}-{max(errors):.2f} mm"
            )
        g = e.get("generalisation")
        if g:
            lines.append(
                f"  generalisation: {g['starts']} starts ({g['grid']} grid), reached "
                f"{_fmt(g['reached_fraction'])}, median time {_fmt(g['median_time_s'])} s"
            )
        s = e.get("shifts")
        if s:
            lines.append(
                f"  target shifts: reached all {_fmt(s['reached_all'])}, times to positions 2-4 "
                + ", ".join(_fmt(t) for t in s["times_s"])
                + " s"
            )
        home, random = e.get("from_home"), e.get("random_starts")
        if home:
            lines.append(
                f"  from home: reached {_fmt(home['reached'])}, "
                f"final error {_fmt(home['final_error_mm'])} mm"
            )
        if random and random.get("starts"):
            lines.append(
                f"  random joint starts: {random['starts']}, reached "
                f"{_fmt(random['reached_fraction'])}, "
                f"largest final error {_fmt(random['final_error_mm_max'])} mm"
            )
        p = e.get("push")
        if p:
            lines.append(
                f"  push: reached {_fmt(p['reached'])}, deviation {p['deviation_m'] * 1e3:.1f} mm, "
                f"time {_fmt(p['time_to_target_s'])} s "
                f"(unperturbed {_fmt(p['unperturbed_time_s'])} s)"
            )
        for scale, v in (e.get("slowed") or {}).items():
            lines.append(
                f"  slowed {scale}x: {v['starts']} starts, reached {_fmt(v['reached_fraction'])}, "
                f"largest deviation {v['max_deviation_m'] * 1e3:.1f} mm"
            )
        for key, value in e.items():
            if key.endswith("_error"):
                lines.append(f"  {key}: {value}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    from shared.robots.tasks import get_task, task_names

    check_files(outputs={"--json": args.json})
    out_dir = check_folder("--out-dir", args.out_dir)
    names = [n.strip() for n in args.tasks.split(",")] if args.tasks else None
    names = names or ([QUICK_TASK] if args.quick else task_names())
    for name in names:
        get_task(name)  # an unknown task: one line before anything starts
    if args.sections:
        from shared.bench.tasks.sections import SECTIONS

        unknown = set(args.sections.split(",")) - {s.name for s in SECTIONS}
        if unknown:
            known = ", ".join(s.name for s in SECTIONS)
            raise ValueError(f"unknown section(s) {', '.join(sorted(unknown))}; known: {known}")
    out_dir.mkdir(parents=True, exist_ok=True)
    version, ran_on = code_version(), run_on()
    started = time.perf_counter()
    entries, top = [], {}
    for name in names:
        try:
            entry, extra = run_task(name, args, out_dir)
        except RuntimeError as error:  # a service that would not start, teaching, training
            log(f"{name}: FAILED: {error}")
            entry, extra = {"task": name, "task_error": f"{type(error).__name__}: {error}"}, {}
        entries.append(entry)
        top.update(extra)
    seconds = time.perf_counter() - started
    print(table(entries))
    print(f"\n{len(entries)} task(s) in {seconds:.1f} s")
    result = {
        "bench": "tasks",
        "code_version": version,
        **ran_on,
        "quick": bool(args.quick),
        "seconds": round(seconds, 1),
        "tasks": entries,
        **top,
    }
    if args.json:
        write_json(args.json, result)
        log(f"wrote {args.json}")
    ok = all(e.get("all_reached") and not any(k.endswith("_error") for k in e) for e in entries)
    return 0 if ok else 1
