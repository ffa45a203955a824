"""The learning core on the bundled examples (`attractor examples --json`): one row per
example, from `examples/NAME.csv`."""

from __future__ import annotations

from shared.bench.results.figures import Figure, figures
from shared.bench.results.markdown import Block, num, percent, seconds, table, yes
from shared.bench.results.source import provenance, reproduce

COMMAND = "attractor examples --json docs/results/data/examples.json"
FIGURES = (
    Figure("docs/img/core/sshape_2d.png", "S-shape: streamlines, GMM, region C, reproductions"),
    Figure("docs/img/core/pingpong_3d.png", "ping-pong strokes (3-D)", inline=False),
)


def block(result: dict) -> Block:
    head = [
        "example",
        "dim",
        "demos",
        "K chosen",
        "checks passed",
        "locally stable",
        "region C converged",
        "C volume / data box",
        "fit time",
        "largest end error",
    ]
    rows = [
        [
            f"`examples/{name}.csv`",
            str(e["dim"]),
            str(e["n_demos"]),
            str(e["k"]),
            yes(e["passed"]),
            yes(e["locally_stable"]),
            percent(e["converged_fraction"]),
            f"{num(e['region_volume_ratio'], 2)}x",
            seconds(e["fit_seconds"]),
            num(e["max_end_error"], 2),
        ]
        for name, e in sorted(_examples(result).items())
    ]
    passed = sum(bool(e["passed"]) for e in _examples(result).values())
    reading = (
        f"{passed} of {len(rows)} examples pass every check of the Table III loop; the end error"
        " is the largest distance to the attractor after rolling out from every"
        " demonstration's start, in the data's units."
    )
    return Block(
        "Learning core: the bundled examples",
        table(head, rows),
        reading,
        provenance(result, "examples"),
        reproduce(COMMAND),
    )


def figure_block() -> str:
    return figures(FIGURES, "attractor examples --out-dir out/demo")


def _examples(result: dict) -> dict[str, dict]:
    """The per-example entries (the file holds nothing else today)."""
    return {name: e for name, e in result.items() if isinstance(e, dict) and "k" in e}
