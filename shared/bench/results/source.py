"""Where a table's numbers come from: the provenance line under it (file, commit, date,
machine, as the bench recorded them) and the command that reproduces it."""

from __future__ import annotations

from shared.bench.results.data import SOURCES, data_file
from shared.bench.results.markdown import duration


def provenance(result: dict, bench: str) -> str:
    """`Source: data/<bench>.json, commit ..., date ..., machine ...[, the run took ...]`."""
    parts = [f"[`data/{bench}.json`](data/{bench}.json)", _commit(result), _date(result)]
    parts.append(_machine(result.get("machine")))
    took = result.get("seconds", result.get("wall_seconds"))
    if isinstance(took, int | float):
        parts.append(f"the run took {duration(took)}")
    if result.get("quick"):
        parts.append("a `--quick` run")
    return "Source: " + ", ".join(parts) + "."


def _commit(result: dict) -> str:
    version = result.get("code_version") or result.get("code") or {}
    commit = version.get("commit")
    if not commit:
        return "commit not recorded"
    dirty = " (the learning core had uncommitted changes)" if version.get("shared_ds_dirty") else ""
    return f"commit `{commit[:7]}`{dirty}"


def _date(result: dict) -> str:
    date = result.get("date") or (result.get("machine") or {}).get("date")
    return f"run on {date}" if date else "date not recorded"


def _machine(machine: dict | None) -> str:
    if not machine:
        return "machine not recorded"
    parts = []
    if machine.get("cores"):
        parts.append(f"{machine['cores']} cores")
    if machine.get("cpu"):
        parts.append(machine["cpu"])
    before, after = machine.get("load_average_before"), machine.get("load_average_after")
    if before and after:
        parts.append(f"load average {before[0]:.1f} before / {after[0]:.1f} after (1 min)")
    if machine.get("nice"):
        parts.append(f"nice {machine['nice']}")
    return "machine: " + (", ".join(parts) if parts else "not described")


def reproduce(command: str) -> str:
    return f"Reproduce: `{command}`"


def bench_command(bench: str, *flags: str) -> str:
    """The command writing `data/<bench>.json`: the bench's, its flags, `--json` the file."""
    return " ".join([SOURCES[bench], *flags, "--json", data_file(bench)])


def missing(bench: str, command: str, what: str) -> str:
    """The paragraph standing in for tables whose JSON is not kept."""
    return (
        f"No `data/{bench}.json` is kept, so this page has no table of {what}. "
        f"`{command}` writes it; `attractor bench report` then renders the tables here."
    )
