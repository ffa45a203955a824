"""The benches' JSON the pages are rendered from: one file per bench in the data folder,
named by the bench (`lasa.json` is `attractor bench lasa --json`'s output)."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

# file stem -> the command that writes it (the pages name it under each table)
SOURCES: dict[str, str] = {
    "examples": "attractor examples",
    "systems": "attractor bench systems",
    "lasa": "attractor bench lasa",
    "tasks": "attractor bench tasks",
    "dmp": "attractor bench dmp",
    "runtime": "attractor bench runtime",
    "soak": "attractor bench soak",
}
DATA_DIR = Path("docs/results/data")  # as the pages' commands name it (from the repository)


@dataclass(frozen=True)
class Results:
    """The parsed JSON of each bench found (a bench with no file is absent)."""

    by_bench: dict[str, dict] = field(default_factory=dict)

    def get(self, bench: str) -> dict | None:
        return self.by_bench.get(bench)

    def has(self, bench: str) -> bool:
        return bench in self.by_bench


def load(folder: Path) -> Results:
    """Every `<bench>.json` of SOURCES in `folder` (ValueError naming a file that is not JSON)."""
    found = {}
    for bench in SOURCES:
        path = folder / f"{bench}.json"
        if not path.is_file():
            continue
        try:
            found[bench] = json.loads(path.read_text(encoding="utf-8"))
        except json.JSONDecodeError as error:
            raise ValueError(f"{path}: not JSON ({error})") from None
    return Results(found)


def data_file(bench: str) -> str:
    """The file's path as the pages' commands name it."""
    return f"{DATA_DIR.as_posix()}/{bench}.json"
