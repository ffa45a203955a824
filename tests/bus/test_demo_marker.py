"""The teaching marker: its key, its route (lossless) and its JSON round trip."""

from __future__ import annotations

import pytest
from pydantic import ValidationError

from shared.bus.keys import Keys
from shared.bus.messages import DemoMarker, Header
from shared.bus.registry import Registry


def test_demo_marker_key_route_and_round_trip() -> None:
    keys = Keys()
    key = keys.demo_marker("katana")
    assert key == "attractor/teach/katana/demo"
    route = Registry().route(keys.relative(key))
    assert route is not None and route.message_type is DemoMarker and route.lossless
    marker = DemoMarker(header=Header(stamp_ns=20_000_000), robot="katana", demo=3, event="end")
    assert DemoMarker.model_validate_json(marker.model_dump_json()) == marker


def test_demo_marker_refuses_an_unknown_event() -> None:
    with pytest.raises(ValidationError):
        DemoMarker(header=Header(stamp_ns=0), robot="katana", demo=1, event="pause")
