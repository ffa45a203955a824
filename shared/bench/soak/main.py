"""`attractor bench soak`: the whole stack for a long time, does anything grow or slip?

`attractor up` (the real services, each its own process) with the katana following a
circling target and the recorder on: `--lockstep-minutes` in lock-step, then
`--realtime-minutes` in real time, each phase a stack of its own (`shared.bench.soak.phase`).
Reported per phase: every service's RSS (start after the warm-up, end, max, linear-fit
growth in MB/h, judged against `shared.bench.soak.memory`'s bound), the controller's
missed ticks and lateness from its `LoopHealth` on the bus (the real-time phase's share
of missed ticks is the reference the lock-step one is held to), and the recording read
back to its end (`shared.bench.soak.recording`). `--json PATH` keeps it all, `--png PATH`
draws RSS over time per service. A point it cannot measure is null in the JSON, with
the phase's `error`; the bench exits 0 unless its own arguments are wrong.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from shared.bench.provenance import code_version, log, run_on, save_png
from shared.cli.parser import Help
from shared.cli.paths import check_files
from shared.cli.values import number
from shared.files import write_json

QUICK_MINUTES = 0.5  # each phase of --quick
MISSED_SHARE = 0.001  # missed ticks over ticks: the real-time bound (0.1 %)
MINUTES = number(ge=0, le=24 * 60)


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "soak", help="`attractor up` for 30 min in lock-step + 5 in real time: memory, ticks"
    )
    parser.add_argument(
        "--lockstep-minutes",
        type=MINUTES,
        default=30.0,
        metavar="MIN",
        help="the lock-step phase (0: none)",
    )
    parser.add_argument(
        "--realtime-minutes",
        type=MINUTES,
        default=5.0,
        metavar="MIN",
        help="the real-time phase (0: none)",
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help=f"{QUICK_MINUTES:g} min each (a smoke run of about 3 min)",
    )
    parser.add_argument(
        "--warm-up",
        type=number(ge=0),
        metavar="S",
        help=Help("seconds of each phase not judged", "60; --quick: 10"),
    )
    parser.add_argument(
        "--sample", type=number(gt=0), default=5.0, metavar="S", help="seconds between RSS samples"
    )
    parser.add_argument(
        "--work-dir",
        metavar="DIR",
        help="logs and recordings (default: a temporary folder, removed unless --keep)",
    )
    parser.add_argument("--keep", action="store_true", help="keep the temporary folder")
    parser.add_argument("--json", metavar="PATH", help="write the results as JSON")
    parser.add_argument("--png", metavar="PATH", help="write RSS over time as PNG")
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from shared.bench.soak import memory, recording
    from shared.bench.soak.phase import PhasePlan, run_phase

    check_files(outputs={"--json": args.json, "--png": args.png})
    minutes = {
        "lockstep": QUICK_MINUTES if args.quick else args.lockstep_minutes,
        "realtime": QUICK_MINUTES if args.quick else args.realtime_minutes,
    }
    warm_up = args.warm_up if args.warm_up is not None else (10.0 if args.quick else 60.0)
    result = {"bench": "soak", "quick": args.quick, **run_on(), "code_version": code_version()}
    result["options"] = {
        "robot": "katana",
        "scenario": "circle",
        "lockstep_minutes": minutes["lockstep"],
        "realtime_minutes": minutes["realtime"],
        "warm_up_s": warm_up,
        "sample_s": args.sample,
    }
    result["bounds"] = {
        "growth_mb_per_h": memory.GROWTH_MB_PER_H,
        "growth_share": memory.GROWTH_SHARE,
        "missed_share": MISSED_SHARE,
        "state_gap_s": recording.STATE_GAP_S,
        "clock_missing_steps": recording.CLOCK_MISSING_STEPS,
        "last_message_s": recording.LAST_MESSAGE_S,
    }
    t0 = time.monotonic()
    with _work_dir(args) as work:
        log(f"soak: work folder {work}")
        phases = {}
        for name, lockstep in (("lockstep", True), ("realtime", False)):
            seconds = minutes[name] * 60
            if seconds <= 0:
                continue
            plan = PhasePlan(
                name,
                lockstep,
                seconds,
                min(warm_up, seconds / 3),
                args.sample,
                progress_s=60.0 if seconds >= 300 else 15.0,
            )
            phases[name] = run_phase(plan, work, log)
    result["phases"] = phases
    judge(result)
    result["seconds"] = round(time.monotonic() - t0, 1)
    result["machine"]["load_average_after"] = [round(x, 2) for x in os.getloadavg()]
    print(format_table(result))
    if args.png:
        plot(result, Path(args.png))
    if args.json:
        write_json(args.json, result, newline=False)
    return 0


class _work_dir:  # noqa: N801 - a context manager read as a function
    def __init__(self, args: argparse.Namespace) -> None:
        self.args = args
        self.tmp: tempfile.TemporaryDirectory | None = None

    def __enter__(self) -> Path:
        if self.args.work_dir:
            path = Path(self.args.work_dir)
            path.mkdir(parents=True, exist_ok=True)
            return path
        if self.args.keep:
            return Path(tempfile.mkdtemp(prefix="attractor-soak-"))
        self.tmp = tempfile.TemporaryDirectory(prefix="attractor-soak-")
        return Path(self.tmp.name)

    def __exit__(self, *_exc: object) -> None:
        if self.tmp is not None:
            self.tmp.cleanup()


def judge(result: dict) -> None:
    """Each phase's loop verdict: missed share within the bound (real time), or within the
    real-time phase's share or the bound, whichever is larger (lock-step)."""
    phases = result["phases"]
    reference = (phases.get("realtime") or {}).get("loop", {}).get("missed_share")
    for name, phase in phases.items():
        loop = phase.get("loop") or {}
        share = loop.get("missed_share")
        bound = (
            MISSED_SHARE
            if name == "realtime" or reference is None
            else max(MISSED_SHARE, reference)
        )
        loop["missed_bound_share"] = bound
        loop["pass"] = None if share is None else share <= bound
        services = phase.get("memory") or {}
        verdicts = [s.get("pass") for s in services.values()]
        phase["memory_pass"] = None if not verdicts or None in verdicts else all(verdicts)
        phase["pass"] = (
            phase.get("error") is None
            and loop["pass"] is True
            and phase["memory_pass"] is True
            and (phase.get("recording") or {}).get("pass") is True
        )
    result["pass"] = bool(phases) and all(p["pass"] for p in phases.values())


def _f(value, digits: int = 1) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


def format_table(result: dict) -> str:
    lines = []
    for name, phase in result["phases"].items():
        lines.append(
            f"{name}: {phase.get('seconds', 0) / 60:.1f} min"
            + (f"  ERROR {phase['error']}" if phase.get("error") else "")
        )
        lines.append(
            f"  {'service':12s} {'start MB':>9s} {'end MB':>8s} {'max MB':>8s}"
            f" {'MB/h':>7s}  verdict"
        )
        for service, m in (phase.get("memory") or {}).items():
            verdict = {True: "ok", False: "GROWS", None: "-"}[m.get("pass")]
            lines.append(
                f"  {service:12s} {_f(m.get('start_mb')):>9s} {_f(m.get('end_mb')):>8s}"
                f" {_f(m.get('max_mb')):>8s} {_f(m.get('growth_mb_per_h')):>7s}  {verdict}"
                + (f" ({m['note']})" if m.get("note") else "")
            )
        loop = phase.get("loop") or {}
        lines.append(
            f"  loop: {loop.get('ticks')} ticks, {loop.get('missed')} missed,"
            f" lateness p99 {_f(loop.get('lateness_p99_ms'), 3)} ms"
            f" (worst second {_f(loop.get('lateness_p99_worst_second_ms'), 3)} ms)"
        )
        rec = phase.get("recording") or {}
        lines.append(
            f"  recording: {rec.get('mb')} MB, {rec.get('messages')} messages on"
            f" {rec.get('topics')} topics, readable {rec.get('readable')},"
            f" state max gap {(rec.get('state') or {}).get('max_gap_s')} s,"
            f" clock steps missing {(rec.get('clock') or {}).get('missing_steps')}"
        )
        lines.append(f"  phase: {'PASS' if phase.get('pass') else 'FAIL'}")
    return "\n".join(lines)


def plot(result: dict, path: Path) -> None:
    """Each service's RSS over time, as its change from its start after the warm-up (MB),
    one panel per phase; the legend gives the start."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    phases = [(n, p) for n, p in result["phases"].items() if p.get("samples")]
    if not phases:
        return
    fig, axes = plt.subplots(1, len(phases), figsize=(5.5 * len(phases), 4.2), squeeze=False)
    warm_up_s = result["options"]["warm_up_s"]
    colours = plt.get_cmap("tab10").colors
    for ax, (_, phase) in zip(axes[0], phases, strict=True):
        samples = phase["samples"]
        judged = [i for i, t in enumerate(samples["t_s"]) if t >= warm_up_s]
        minutes = [samples["t_s"][i] / 60 for i in judged]
        for k, (service, values) in enumerate(samples["mb"].items()):
            figures = (phase.get("memory") or {}).get(service, {})
            start = figures.get("start_mb")
            if start is None:
                continue
            change = [float("nan") if values[i] is None else values[i] - start for i in judged]
            label = f"{service} ({start:.0f} MB, {figures['growth_mb_per_h']:+.1f} MB/h)"
            ax.plot(minutes, change, lw=1.2, color=colours[k % len(colours)], label=label)
        ax.axhline(0, color="black", lw=0.5)
        ax.set_title("lock-step" if phase["lockstep"] else "real time")
        ax.set_xlabel(f"minutes (after the {warm_up_s:g} s warm-up)")
        ax.set_ylabel("RSS change from the start, MB")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper left")
    fig.suptitle("attractor up, katana following a circling target: RSS per service")
    fig.tight_layout()
    save_png(fig, path, dpi=90, colors=256)
