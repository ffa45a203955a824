"""The 50 Hz loop (`attractor bench runtime --json`): the goals, the loop against a
`time.sleep` loop, state to command; then the speed of its parts (`speed`)."""

from __future__ import annotations

from shared.bench.results import speed
from shared.bench.results.data import Results
from shared.bench.results.markdown import Block, fixed, ms, num, seconds, table
from shared.bench.results.source import bench_command, missing, provenance, reproduce
from shared.bench.runtime.plan import LOOP_FIGURES
from shared.bench.runtime.scaling import LATENESS_GOAL_S

TITLE = "The 50 Hz loop and the speed of its parts"
COMMAND = bench_command("runtime")
# The runtime's goals besides the lateness one (rendered in docs/results/loop.md).
STATE_TO_COMMAND_GOAL_MS = 2.0
TICK_GOAL_S = 0.5e-3
RUNS = (  # the loop's runs -> as the page names them
    ("event", "answered on arrival (`--lockstep`)"),
    ("deadline", "deadline timer (ours)"),
    ("sleep", "`time.sleep` timer"),
)
TICK_TOTAL = "one tick (decode + step + publish)"


def _block(result: dict, title: str, body: str, reading: str) -> Block:
    return Block(title, body, reading, provenance(result, "runtime"), reproduce(COMMAND))


def _ratio(baseline: float | None, ours: float | None) -> str:
    return "-" if not baseline or not ours else f"{num(baseline / ours)}x"


def _period(timer: dict) -> str:
    return f"{fixed(timer['period_mean_ms'], 2)} ms"


def _verdict(met: bool, by: str = "") -> str:
    return "met" if met else ("missed" + (f" by {by}" if by else ""))


def goals(result: dict) -> Block:
    loop, base = result["loop"], result["loop"]["baseline_sleep_timer"]
    s2c = loop["state_to_command_ms"]
    window = s2c.get("p99_per_window") or {}
    runs = loop["runs"]
    cost = loop["tick_cost"]
    tick = cost[TICK_TOTAL]["ours_s"]["median"]
    gmr = cost.get("GMR alone", {})
    lateness_goal = LATENESS_GOAL_S * 1e3
    rows = [
        [
            f"50 Hz, p99 lateness under {num(lateness_goal)} ms ({num(loop['seconds'])} s)",
            f"p50 {ms(loop['lateness_p50_ms'])}, p99 {ms(loop['lateness_p99_ms'])},"
            f" max {ms(loop['lateness_max_ms'])}",
            f"`time.sleep` loop p99 {ms(base['lateness_p99_ms'])}"
            f" ({_ratio(base['lateness_p99_ms'], loop['lateness_p99_ms'])})",
            _verdict(loop["lateness_p99_ms"] < lateness_goal),
        ],
        [
            f"no missed tick in {num(loop['seconds'])} s",
            f"{loop['missed_ticks']} of {loop['ticks']}, mean period {_period(loop)}",
            f"`time.sleep`: {base['missed_ticks']} missed, period {_period(base)}",
            _verdict(loop["missed_ticks"] == 0),
        ],
        [
            f"state to command p99 under {num(STATE_TO_COMMAND_GOAL_MS)} ms",
            f"answered on arrival p50 {ms(s2c['p50'])}, p99 {ms(s2c['p99'])}"
            + (f" (per 10 s: {num(window['low'])}-{ms(window['high'])})" if window else ""),
            f"deadline timer p99 {ms(runs['deadline']['state_to_command_ms']['p99'])},"
            f" `time.sleep` p99 {ms(runs['sleep']['state_to_command_ms']['p99'])}",
            _verdict(
                s2c["p99"] < STATE_TO_COMMAND_GOAL_MS,
                ms(s2c["p99"] - STATE_TO_COMMAND_GOAL_MS, 2),
            ),
        ],
        [
            f"one {cost['arm']['dof']}-DOF tick under {ms(TICK_GOAL_S * 1e3)}",
            f"{seconds(tick)} (decode, `Controller.step`, encode and publish)",
            f"`{gmr.get('baseline', '-')}` alone {seconds(gmr['baseline_s']['median'])}"
            f" against our GMR's {seconds(gmr['ours_s']['median'])} ({num(gmr['ratio'])}x)"
            if gmr
            else "-",
            _verdict(tick < TICK_GOAL_S),
        ],
    ]
    met = sum(row[-1] == "met" for row in rows)
    reading = (
        f"{met} of {len(rows)} goals met by one {loop['arm']} arm on the real services (the"
        " robots-per-process goal is on the scaling page); each baseline ran in the same bench."
    )
    head = ["goal", "measured", "baseline beside it", "verdict"]
    return _block(result, "Against the goals", table(head, rows), reading)


def timers(result: dict) -> Block:
    loop, base = result["loop"], result["loop"]["baseline_sleep_timer"]
    rows = [
        [label, ms(loop[key]), ms(base[key]), _ratio(base[key], loop[key])]
        for key, label in LOOP_FIGURES
    ]
    rows.append(
        [
            "missed ticks",
            f"{loop['missed_ticks']} of {loop['ticks']}",
            f"{base['missed_ticks']} of {base['ticks'] + base['missed_ticks']}",
            "",
        ]
    )
    modes = result["loop"]["runs"]["deadline"].get("modes") or {}
    driving = sum(modes.values())
    share = (
        f" The controller was `running` in {round(100 * modes.get('running', 0) / driving)} % of"
        " its status messages (the arm is displaced to a start every few seconds)."
        if driving
        else ""
    )
    reading = (
        f"One {loop['arm']} arm, {num(loop['seconds'])} s on each timer; ratio = `time.sleep`"
        " / ours (above 1: ours is better)." + share
    )
    head = ["", "deadline timer (ours)", "`time.sleep` timer", "ratio"]
    return _block(result, "The loop, one robot at 50 Hz", table(head, rows), reading)


def state_to_command(result: dict) -> Block:
    rows = []
    for key, label in RUNS:
        s = result["loop"]["runs"][key]["state_to_command_ms"]
        if not s.get("count"):
            continue
        w = s.get("p99_per_window") or {}
        rows.append(
            [
                label,
                ms(s["p50"]),
                ms(s["p99"]),
                ms(s["max"]),
                f"{num(w['low'])}-{ms(w['high'])}" if w else "-",
                str(s["count"]),
            ]
        )
    reading = (
        "From the simulator's state stamp to the command's arrival (one clock, after each"
        " run's first second); a timer adds the wait for its next tick."
    )
    head = ["answered", "p50", "p99", "max", "p99 per 10 s window", "commands"]
    return _block(result, "State to command", table(head, rows), reading)


HOPS = (
    ("state_to_controller", "state's trip: simulator stamp to the controller's receipt"),
    ("controller", "the controller: receipt to the command's stamp"),
    ("command_to_arrival", "command's trip: its stamp to its arrival"),
)


def hops(result: dict) -> Block | None:
    """The answered-on-arrival latency split per hop (runs that recorded it)."""
    run = result["loop"]["runs"].get("event", {})
    split = run.get("hops_ms") or {}
    if not split.get("controller"):
        return None
    rows = [
        [label, ms(split[key]["p50"]), ms(split[key]["p99"]), ms(split[key]["max"])]
        for key, label in HOPS
    ]
    reading = (
        "Answered on arrival (`--lockstep`), per command: the controller names when it"
        " received the state (`state_received_ns`) and stamps the command as it sends it;"
        " the percentiles of the parts need not add up to the whole's."
    )
    head = ["hop", "p50", "p99", "max"]
    return _block(result, "State to command, hop by hop", table(head, rows), reading)


def render(results: Results) -> str:
    result = results.get("runtime")
    if not result:
        return f"# {TITLE}\n\n{missing('runtime', COMMAND, 'the loop')}\n"
    blocks = (
        goals,
        timers,
        state_to_command,
        hops,
        speed.tick_cost,
        speed.learning_core,
        speed.bus,
    )
    parts = [block.markdown() for b in blocks if (block := b(result)) is not None]
    return "\n\n".join([f"# {TITLE}", *parts]) + "\n"


def headline(results: Results) -> str | None:
    result = results.get("runtime")
    if not result or "loop" not in result:
        return None
    loop = result["loop"]
    tick = loop["tick_cost"][TICK_TOTAL]["ours_s"]["median"]
    return (
        f"{num(loop['seconds'])} s at 50 Hz: lateness p99 {ms(loop['lateness_p99_ms'])},"
        f" {loop['missed_ticks']} of {loop['ticks']} ticks missed; one"
        f" {loop['tick_cost']['arm']['dof']}-DOF tick {seconds(tick)}; state to command p99"
        f" {ms(loop['state_to_command_ms']['p99'])}"
    )
