"""The LASA handwriting benchmark (`attractor bench lasa --json`): ours against plain GMR
(the same K without stability, and the `gmr` package at K = 8) and SEDS's reference
figures; the goals; per shape."""

from __future__ import annotations

from shared.bench.lasa import MAX_RMSE_RATIO, rmse_ratio
from shared.bench.results.figures import Figure, figures
from shared.bench.results.markdown import Block, count, fixed, num, table, yes
from shared.bench.results.source import bench_command, provenance, reproduce

# The LASA goals of the learning core (docs/results/accuracy.md), over the 26 single
# shapes' test reproductions; the worst-shape ratio is the bench's own MAX_RMSE_RATIO.
E_DOT_GOAL = 0.05
DTWD_GOAL = 2000.0
FIT_GOAL_S = 2.0

METHODS = (  # the aggregate's label -> as the page names it
    ("ours", "ours"),
    ("plain GMR at our K", "plain GMR at our K (scikit-learn)"),
    ("plain GMR", "plain GMR (gmr, K = 8)"),
)
SETS = (("single", "single shapes"), ("all", "all shapes"))
FIGURES = (
    Figure(
        "docs/img/lasa/lasa_grid.png",
        "LASA: streamlines, demonstrations and reproductions for all 30 shapes (seed 0)",
    ),
)


def command(result: dict) -> str:
    return bench_command("lasa", f"--repetitions {result['protocol']['repetitions']}")


def _block(result: dict, title: str, body: str, reading: str) -> Block:
    return Block(title, body, reading, provenance(result, "lasa"), reproduce(command(result)))


def _aggregate_row(label: str, agg: dict, part: str) -> list[str]:
    a = agg[part]
    return [
        label,
        str(agg["shapes"]),
        fixed(a["rmse"], 2),
        fixed(a["e_dot"], 3),
        fixed(a["dtwd"], 0),
        fixed(a["dtwd_median"], 0),
        fixed(a["sea"], 0),
        count(a["converged"], a["n"]),
        f"{fixed(agg['seconds_mean'], 2)} ({fixed(agg['seconds_max'], 2)})",
    ]


AGGREGATE_HEAD = [
    "method",
    "shapes",
    "RMSE",
    "e_dot",
    "DTWD",
    "DTWD median",
    "SEA",
    "converged",
    "fit s/shape, mean (max)",
]


def aggregates(result: dict, part: str = "test") -> str:
    rows = []
    for subset, _ in SETS:
        for key, label in METHODS:
            agg = result["aggregate"].get(f"{key}, {subset}")
            if agg:
                rows.append(_aggregate_row(label, agg, part))
    seds = result.get("seds_reference", {}).get(part)
    if seds:
        rows.append(
            ["SEDS (DESIGN's reference, single shapes, not rerun)", "-", fixed(seds["rmse"], 2)]
            + [fixed(seds["e_dot"], 3), fixed(seds["dtwd"], 0), "-", "-", "-", "-"]
        )
    return table(AGGREGATE_HEAD, rows)


def comparison(result: dict) -> Block:
    ours = result["aggregate"]["ours, single"]["test"]
    base = result["aggregate"]["plain GMR at our K, single"]["test"]
    seds = result.get("seds_reference", {}).get("test", {})
    below = [
        m
        for m, key in (("RMSE", "rmse"), ("e_dot", "e_dot"), ("DTWD", "dtwd"))
        if key in seds and ours[key] < seds[key]
    ]
    against_seds = f" and below SEDS's reference on {', '.join(below)}" if below else ""
    reading = (
        f"On the single shapes ours converges in {count(ours['converged'], ours['n'])} test"
        f" reproductions, plain GMR at the same K in {count(base['converged'], base['n'])};"
        f" our test RMSE is {num(ours['rmse'] / base['rmse'])}x plain GMR's{against_seds}."
        " Means over shapes of the test demonstrations (5-7), raw LASA units (mm, mm/s)."
    )
    return _block(result, "LASA benchmark: test set", aggregates(result), reading)


def _worst(result: dict) -> tuple[str, float] | None:
    ratios = [
        (s["shape"], r)
        for s in result["shapes"]
        if not s.get("multi_model") and (r := rmse_ratio(s["summary"])) is not None
    ]
    return max(ratios, key=lambda pair: pair[1], default=None)


def goals(result: dict) -> Block:
    agg = result["aggregate"]["ours, single"]
    ours, base = agg["test"], result["aggregate"]["plain GMR at our K, single"]["test"]
    every = result["aggregate"].get("ours, all", {}).get("test")
    ratio = ours["rmse"] / base["rmse"]
    worst = _worst(result)
    converged = count(ours["converged"], ours["n"]) + (
        f" (all shapes: {count(every['converged'], every['n'])})" if every else ""
    )
    rows = [
        [
            "RMSE at or below plain GMR at our K",
            f"{fixed(ours['rmse'], 2)} against {fixed(base['rmse'], 2)} ({num(ratio, 4)}x)",
            yes(ratio <= 1),
        ],
        [
            f"e_dot at most {E_DOT_GOAL:g}",
            fixed(ours["e_dot"], 3),
            yes(ours["e_dot"] <= E_DOT_GOAL),
        ],
        [
            f"DTWD (mean) at most {DTWD_GOAL:g}",
            f"{fixed(ours['dtwd'], 0)} (median {fixed(ours['dtwd_median'], 0)})",
            yes(ours["dtwd"] <= DTWD_GOAL),
        ],
        ["every test reproduction converged", converged, yes(ours["converged"] == ours["n"])],
    ]
    if worst:
        rows.append(
            [
                f"worst shape, ours / plain GMR at our K, at most {MAX_RMSE_RATIO:g}",
                f"{fixed(worst[1], 2)} ({worst[0]})",
                yes(worst[1] <= MAX_RMSE_RATIO),
            ]
        )
    rows.append(
        [
            f"fit under {FIT_GOAL_S:g} s per shape (mean)",
            f"{fixed(agg['seconds_mean'], 2)} s (max {fixed(agg['seconds_max'], 2)} s)",
            yes(agg["seconds_mean"] < FIT_GOAL_S),
        ]
    )
    met = sum(row[-1] == "yes" for row in rows)
    reading = f"{met} of {len(rows)} goals met, on the {agg['shapes']} single shapes' test set."
    return _block(
        result, "LASA benchmark: the goals", table(["goal", "measured", "met"], rows), reading
    )


SHAPE_HEAD = [
    "shape",
    "ours RMSE",
    "e_dot",
    "DTWD",
    "converged",
    "fit s",
    "K",
    "plain GMR at our K RMSE",
    "ours / it",
    "gmr (K = 8) RMSE",
    "e_dot",
    "DTWD",
    "converged",
]


def _shape_row(shape: dict) -> list[str]:
    summary = shape["summary"]
    o, g = summary.get("ours", {}), summary.get("gmr", {})
    ot, gt = o.get("test"), g.get("test")
    skl = summary.get("sklearn", {}).get("test")
    ratio = rmse_ratio(summary)
    ours = (
        [fixed(ot["rmse"], 2), fixed(ot["e_dot"], 3), fixed(ot["dtwd"], 0)]
        + [count(ot["converged"], ot["n"]), fixed(o["seconds"], 2), fixed(o["k"], 1)]
        if ot
        else ["fit failed", "-", "-", "-", "-", "-"]
    )
    theirs = (
        [fixed(gt["rmse"], 2), fixed(gt["e_dot"], 3), fixed(gt["dtwd"], 0)]
        + [count(gt["converged"], gt["n"])]
        if gt
        else ["-"] * 4
    )
    at_k = [fixed(skl["rmse"], 2) if skl else "-", "-" if ratio is None else fixed(ratio, 2)]
    return [shape["shape"], *ours, *at_k, *theirs]


def per_shape(result: dict) -> str:
    """The per-shape table and the training set's aggregate, folded away."""
    reps = result["protocol"]["repetitions"]
    return "\n\n".join(
        [
            f"<details><summary>Per shape (test set, means over {reps} seeds) and the"
            " training set</summary>",
            table(SHAPE_HEAD, [_shape_row(s) for s in result["shapes"]]),
            "Training set (demonstrations 1-4):",
            aggregates(result, "train"),
            "</details>",
        ]
    )


def figure_block(result: dict) -> str:
    return figures(FIGURES, command(result) + " --out-dir out/lasa")
