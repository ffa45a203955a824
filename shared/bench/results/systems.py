"""The paper's Table IV on its five theoretical systems (`attractor bench systems --noise
--json`): ours beside the paper, clean and noisy; how far each worse metric is; Fig. 15."""

from __future__ import annotations

from shared.bench.results.figures import Figure, figures
from shared.bench.results.markdown import Block, num, percent, seconds, table, yes
from shared.bench.results.source import bench_command, provenance, reproduce
from shared.bench.systems.main import DEFAULT_SIGMA2, markdown_table
from shared.eval.table_iv import METRIC_NAMES

FIGURE_DIR = "docs/img/systems"
FIGURES = (
    *(
        Figure(f"{FIGURE_DIR}/system{n}.png", f"System {n}: learned flow and tests", inline=n == 1)
        for n in range(1, 6)
    ),
    Figure(f"{FIGURE_DIR}/noisy_system4.png", "noisy System 4", inline=False),
    Figure(f"{FIGURE_DIR}/region_system4.png", "System 4's region C", inline=False),
    Figure(f"{FIGURE_DIR}/confidence.png", "confidence map", inline=False),
    Figure(f"{FIGURE_DIR}/system5_two_attractors.png", "System 5, two attractors (Fig. 15)"),
)


def command(result: dict) -> str:
    flags = []
    sigma2 = result.get("noise_sigma2")
    if sigma2 is not None:
        flags.append("--noise")
        if sigma2 != DEFAULT_SIGMA2:
            flags.append(f"--sigma2 {sigma2:g}")
    return bench_command("systems", *flags)


def runs(entry: dict) -> list[tuple[str, dict, dict]]:
    """(label, our run, the paper's row) for the clean and the noisy fit that have metrics."""
    out = []
    for label, run, paper in (
        ("clean", entry, entry["paper"]),
        ("noisy", entry.get("noisy"), entry["paper"].get("noisy")),
    ):
        if run and run.get("metrics") and paper:
            out.append((label, run, paper))
    return out


def worse(run: dict, paper: dict) -> dict[str, float]:
    """Each metric above the paper's, as ours / paper."""
    return {m: run["metrics"][m] / paper[m] for m in METRIC_NAMES if run["metrics"][m] > paper[m]}


def table_iv(result: dict) -> Block:
    totals = {"clean": [0, 0], "noisy": [0, 0]}  # [at or below the paper, metrics]
    for entry in result["systems"]:
        for label, run, paper in runs(entry):
            totals[label][0] += len(METRIC_NAMES) - len(worse(run, paper))
            totals[label][1] += len(METRIC_NAMES)
    entries = result["systems"]
    k_ok = sum(e.get("K") is not None and e["K"] <= e["paper"]["K"] for e in entries)
    scores = " and ".join(
        f"{done} of {total} {label}" for label, (done, total) in totals.items() if total
    )
    checked = (
        "every fit is locally stable with its whole region boundary converging"
        if result.get("all_stable_and_converged")
        else "not every fit is locally stable with its region converged"
    )
    reading = (
        f"Ours is at or below the paper on {scores} metrics, K at most the paper's on"
        f" {k_ok} of {len(entries)} systems; {checked}."
    )
    return Block(
        "Paper reproduction: Table IV",
        markdown_table(result),
        reading,
        provenance(result, "systems"),
        reproduce(command(result)),
    )


def shortfalls(result: dict) -> Block:
    rows = []
    for e in result["systems"]:
        cells = {label: _ratios(worse(run, paper)) for label, run, paper in runs(e)}
        noisy_k = (e.get("noisy") or {}).get("K")
        k = f"{e.get('K')} vs {e['paper']['K']}" + ("" if noisy_k is None else f" ({noisy_k})")
        rows.append([e["name"], k, cells.get("clean", "-"), cells.get("noisy", "-")])
    reading = (
        "Each metric worse than the paper's, as ours / paper; K is ours (noisy in brackets)"
        " against the paper's."
    )
    return Block(
        "Table IV: where we are short of the paper",
        table(["System", "K vs paper (noisy)", "clean: worse", "noisy: worse"], rows),
        reading,
        provenance(result, "systems"),
        reproduce(command(result)),
    )


def _ratios(ratios: dict[str, float]) -> str:
    return ", ".join(f"{m} {num(r)}x" for m, r in ratios.items()) or "none"


def two_attractors(result: dict) -> Block | None:
    """Fig. 15's model (System 5 with both attractors), when the run made one."""
    fig15 = next(
        (e.get("two_attractors") for e in result["systems"] if "two_attractors" in e), None
    )
    if not fig15 or "K" not in fig15:
        return None
    prefix = "tests_reaching_own_attractor_"
    reaching = ", ".join(
        f"{key.removeprefix(prefix)} {percent(value)}"
        for key, value in fig15.items()
        if key.startswith(prefix)
    )
    k_max = (fig15.get("options") or {}).get("k_max")
    row = [
        str(fig15["K"]) + ("" if k_max is None else f" (at most {k_max})"),
        yes(fig15["passed"]),
        yes(fig15["locally_stable"]),
        percent(fig15["converged_fraction"]),
        reaching or "-",
        seconds(fig15.get("fit_seconds")),
    ]
    head = [
        "K",
        "checks passed",
        "locally stable",
        "C converged",
        "tests reaching their own attractor",
        "fit",
    ]
    verdict = "passes" if fig15["passed"] else f"fails ({fig15.get('failure')})"
    reading = (
        f"One model with a fixed component on each stable equilibrium of System 5 {verdict}"
        " the Table III checks; each attractor's test starts are scored on where they end."
    )
    return Block(
        "Fig. 15: System 5 with two attractors",
        table(head, [row]),
        reading,
        provenance(result, "systems"),
        reproduce(command(result)),
    )


def figure_block(result: dict) -> str:
    return figures(FIGURES, command(result) + f" --out-dir {FIGURE_DIR}")
