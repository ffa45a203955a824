"""The accuracy page: the learning core on its examples, Table IV, LASA."""

from __future__ import annotations

from shared.bench.results import examples, lasa, systems
from shared.bench.results.data import Results
from shared.bench.results.markdown import count, fixed
from shared.bench.results.source import bench_command, missing
from shared.eval.table_iv import METRIC_NAMES

TITLE = "Accuracy: the learning core, Table IV, LASA"


def render(results: Results) -> str:
    parts = [f"# {TITLE}"]
    found = results.get("examples")
    if found:
        parts += [examples.block(found).markdown(), examples.figure_block()]
    else:
        parts.append(missing("examples", examples.COMMAND, "the bundled examples"))
    found = results.get("systems")
    if found:
        parts += [systems.table_iv(found).markdown(), systems.shortfalls(found).markdown()]
        fig15 = systems.two_attractors(found)
        if fig15:
            parts.append(fig15.markdown())
        parts.append(systems.figure_block(found))
    else:
        parts.append(missing("systems", bench_command("systems", "--noise"), "Table IV"))
    found = results.get("lasa")
    if found:
        parts += [
            lasa.comparison(found).markdown(),
            lasa.goals(found).markdown(),
            lasa.per_shape(found),
            lasa.figure_block(found),
        ]
    else:
        parts.append(missing("lasa", bench_command("lasa"), "the LASA benchmark"))
    return "\n\n".join(parts) + "\n"


def headline(results: Results) -> str | None:
    """LASA's test figures on the single shapes and Table IV's score against the paper."""
    parts = []
    found = results.get("lasa")
    if found:
        agg = found["aggregate"]
        ours, base = agg["ours, single"], agg["plain GMR at our K, single"]
        parts.append(
            f"LASA, {ours['shapes']} single shapes (test): RMSE {fixed(ours['test']['rmse'], 2)}"
            f" against plain GMR's {fixed(base['test']['rmse'], 2)} at the same K,"
            f" {count(ours['test']['converged'], ours['test']['n'])} reproductions converged"
            f" (plain GMR {count(base['test']['converged'], base['test']['n'])})"
        )
    found = results.get("systems")
    if found:
        done = total = 0
        for entry in found["systems"]:
            for label, run, paper in systems.runs(entry):
                if label == "clean":
                    done += len(METRIC_NAMES) - len(systems.worse(run, paper))
                    total += len(METRIC_NAMES)
        parts.append(f"Table IV: at or below the paper on {done} of {total} clean metrics")
    return "; ".join(parts) or None
