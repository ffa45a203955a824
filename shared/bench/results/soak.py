"""The soak (`attractor bench soak --json`): the whole stack for half an hour in lock-step
and minutes in real time; memory per service, the loop's missed ticks, the recording."""

from __future__ import annotations

from shared.bench.results.data import Results
from shared.bench.results.figures import Figure, figures
from shared.bench.results.markdown import MISSING, Block, duration, fixed, ms, num, table
from shared.bench.results.source import bench_command, missing, provenance, reproduce

TITLE = "Soak: the whole stack for half an hour and more"
PNG = "docs/img/soak/rss.png"
COMMAND = bench_command("soak", "--png", PNG)
PHASES = (("lockstep", "lock-step"), ("realtime", "real time"))


def _verdict(passed: bool | None) -> str:
    return {True: "within", False: "**beyond**", None: "not judged"}[passed]


def _phases(result: dict) -> list[tuple[str, dict]]:
    found = result.get("phases") or {}
    return [(label, found[key]) for key, label in PHASES if key in found]


def _block(result: dict, title: str, body: str, reading: str) -> Block:
    return Block(title, body, reading, provenance(result, "soak"), reproduce(COMMAND))


def _phase_line(result: dict) -> str:
    parts = []
    for label, phase in _phases(result):
        took = duration(phase.get("seconds"))
        error = f" (stopped short: {phase['error']})" if phase.get("error") else ""
        parts.append(f"{label} {took}{error}")
    return "; ".join(parts)


def memory(result: dict) -> Block:
    bounds = result["bounds"]
    rows = []
    for label, phase in _phases(result):
        for service, m in (phase.get("memory") or {}).items():
            rows.append(
                [
                    f"`{service}`",
                    label,
                    fixed(m.get("start_mb"), 1),
                    fixed(m.get("end_mb"), 1),
                    fixed(m.get("max_mb"), 1),
                    fixed(m.get("growth_mb"), 1),
                    fixed(m.get("growth_mb_per_h"), 1),
                    _verdict(m.get("pass")) + (f" ({m['note']})" if m.get("note") else ""),
                ]
            )
    judged = [m.get("pass") for _, p in _phases(result) for m in (p.get("memory") or {}).values()]
    reading = (
        f"Resident memory (MB) of each service's process and its descendants, sampled every"
        f" {num(result['options']['sample_s'])} s by pid; `up` is the launcher alone. Start is"
        f" the first sample after the warm-up (the first {num(result['options']['warm_up_s'])} s"
        " of each phase once the arm follows the model, trained before), growth the end less"
        " the start, MB/h the"
        f" slope of a least-squares line through the samples after the warm-up. The bound: under"
        f" {num(bounds['growth_mb_per_h'])} MB/h and under {num(bounds['growth_share'] * 100)} %"
        f" growth; {sum(v is True for v in judged)} of {len(judged)} within it."
        f" Phases: {_phase_line(result)}."
    )
    head = ["service", "phase", "start", "end", "max", "growth", "MB/h", "bound"]
    return _block(result, "Memory per service", table(head, rows), reading)


def loop(result: dict) -> Block:
    rows = []
    for label, phase in _phases(result):
        lp = phase.get("loop") or {}
        share = lp.get("missed_share")
        rows.append(
            [
                label,
                str(lp.get("ticks", MISSING)),
                str(lp.get("missed", MISSING)),
                MISSING if share is None else f"{num(share * 100)} %",
                MISSING
                if lp.get("missed_bound_share") is None
                else f"{num(lp['missed_bound_share'] * 100)} %",
                ms(lp.get("lateness_p50_ms")),
                ms(lp.get("lateness_p99_ms")),
                ms(lp.get("lateness_p99_worst_second_ms")),
                ms(lp.get("lateness_max_ms")),
                ms(lp.get("compute_p99_ms")),
                _verdict(lp.get("pass")),
            ]
        )
    reading = (
        "From the controller's `LoopHealth` on the bus, once a second, summed over the phase"
        " after the arm began following the model: lateness p50 is the median second's p50,"
        " p99 the 99th percentile of the seconds' p99s, and the worst second's p99 beside it."
        f" The real-time phase is held to {num(result['bounds']['missed_share'] * 100)} % of"
        " ticks missed; its share is the reference, and the lock-step phase is held to it (or"
        " to that bound, the larger). In lock-step a tick waits for the simulator's state, so"
        " its lateness measures the round trip, not a deadline."
    )
    head = [
        "phase",
        "ticks",
        "missed",
        "share",
        "bound",
        "lateness p50",
        "p99",
        "worst second p99",
        "max",
        "compute p99",
        "verdict",
    ]
    return _block(result, "The loop: missed ticks and lateness", table(head, rows), reading)


def recording(result: dict) -> Block:
    bounds = result["bounds"]
    rows = []
    for label, phase in _phases(result):
        r = phase.get("recording") or {}
        state, clock = r.get("state") or {}, r.get("clock") or {}
        rows.append(
            [
                label,
                f"{fixed(r.get('mb'), 1)} MB",
                fixed(r.get("mb_per_minute"), 2),
                str(r.get("messages", MISSING)),
                str(r.get("topics", MISSING)),
                duration(r.get("duration_s")),
                {True: "yes", False: f"**no** ({r.get('error', '')})", None: MISSING}[
                    r.get("readable")
                ],
                MISSING
                if r.get("last_message_from_stop_s") is None
                else f"{num(r['last_message_from_stop_s'])} s",
                f"{state.get('count', MISSING)}, max {num(state.get('max_gap_s'))} s"
                f" (arrival {num(state.get('wall_max_gap_s'))} s)",
                MISSING
                if not clock.get("count")
                else f"{clock['missing_steps']} of"
                f" {clock['count']} ({num(clock.get('sim_s'))} s simulated)",
                _verdict(r.get("pass")),
            ]
        )
    reading = (
        "Each phase's MCAP file (`--record`) read back to its end after `up` was stopped with"
        " a Ctrl-C, by `attractor inspect`'s tolerant reader, message by message. Readable: no"
        " damage before the end (the recorder closed it). The last message is timed from the"
        " stop (it must be no more than"
        f" {num(bounds['last_message_s'])} s before it). Joint states: counted in the soak's"
        " window, the largest step between consecutive stamps (simulation time in lock-step)"
        f" must stay under {num(bounds['state_gap_s'])} s, and the largest between arrivals"
        " at the recorder is beside it; `sim/clock` (lossless, lock-step only) may miss"
        f" {bounds['clock_missing_steps']} steps."
    )
    head = [
        "phase",
        "file",
        "MB/min",
        "messages",
        "topics",
        "spans",
        "readable to the end",
        "last message from the stop",
        "joint states, stamp gap",
        "sim clock steps missing",
        "verdict",
    ]
    return _block(result, "The recording", table(head, rows), reading)


def render(results: Results) -> str:
    result = results.get("soak")
    if not result:
        return f"# {TITLE}\n\n{missing('soak', COMMAND, 'the soak')}\n"
    verdict = "every bound held" if result.get("pass") else "**not every bound held**"
    intro = (
        "`attractor up --robot katana --scenario circle --record` (every service its own"
        " process: hub, recorder, trainer, simulator, tracker, controller, viewer), the katana"
        " following its task's model (trained through the trainer's REST API) towards a target"
        f" circling 10 cm around the task's target: {_phase_line(result)}; {verdict}."
    )
    plot = figures(
        [Figure(PNG, "RSS per service over each phase, as its change from the start")], COMMAND
    )
    blocks = [memory(result), loop(result), recording(result)]
    return "\n\n".join([f"# {TITLE}", intro, *(b.markdown() for b in blocks), plot]) + "\n"


def headline(results: Results) -> str | None:
    result = results.get("soak")
    if not result or not result.get("phases"):
        return None
    judged = [m.get("pass") for _, p in _phases(result) for m in (p.get("memory") or {}).values()]
    parts = [
        f"{_phase_line(result)} of `attractor up`: memory within"
        f" {num(result['bounds']['growth_mb_per_h'])} MB/h for {sum(v is True for v in judged)}"
        f" of {len(judged)} services"
    ]
    rt = (result["phases"].get("realtime") or {}).get("loop") or {}
    if rt.get("ticks"):
        parts.append(
            f"real time {rt['missed']} of {rt['ticks']} ticks missed, lateness p99"
            f" {ms(rt.get('lateness_p99_ms'))}"
        )
    recs = [p.get("recording") or {} for _, p in _phases(result)]
    readable = sum(r.get("readable") is True for r in recs)
    parts.append(f"recordings readable to the end {readable}/{len(recs)}")
    return "; ".join(parts)
