"""The models queryable helpers, between two sessions over TCP."""

from __future__ import annotations

import json
import time

from shared.bus.session import Bus
from shared.bus.settings import BusSettings


def test_serve_and_fetch(endpoint, bus):
    models = {"reach/3": {"format_version": 1, "K": 4}}

    def answer(key: str) -> bytes | None:
        name_version = key.removeprefix(bus.keys.key("models/"))
        if name_version == "boom/1":
            raise RuntimeError("cannot load")
        model = models.get(name_version)
        return None if model is None else json.dumps(model).encode()

    with Bus.open(BusSettings(connect=[endpoint])) as server:
        queryable = server.serve(server.keys.key("models/*/*"), answer)
        deadline = time.monotonic() + 10
        got = None
        while got is None and time.monotonic() < deadline:  # until the sessions are linked
            got = bus.fetch(bus.keys.model("reach", 3), timeout_s=0.5)
        assert got is not None and json.loads(got) == models["reach/3"]
        assert bus.fetch(bus.keys.model("reach", 9), timeout_s=0.5) is None
        assert bus.fetch(bus.keys.model("boom", 1), timeout_s=0.5) is None
        queryable.undeclare()
