"""Foxglove's official JSON schemas, as shipped in `schemas/` (scripts/foxglove-schemas)."""

from __future__ import annotations

import json
from functools import cache
from pathlib import Path

SCHEMAS = Path(__file__).parent / "schemas"


@cache
def official_schema(schema_name: str) -> bytes | None:
    """Foxglove's JSON schema of `foxglove.NAME`, compact, or None for another name."""
    kind, _, name = schema_name.partition(".")
    path = SCHEMAS / f"{name}.json"
    if kind != "foxglove" or not path.is_file():
        return None
    return json.dumps(json.loads(path.read_text())).encode()
