"""Model distribution over the bus: served, announced and fetched between two sessions."""

from __future__ import annotations

import numpy as np
import pytest

from shared.bus.messages import ModelEvent
from shared.bus.session import Bus
from shared.bus.settings import BusSettings
from shared.distribution import (
    ModelAnnouncer,
    ModelNotFoundError,
    ServedModel,
    fetch_model,
    fetch_served,
    serve_models,
)
from shared.ds import fit
from tests.support.small_demos import quick_options, sshape


@pytest.fixture(scope="module")
def model_text() -> bytes:
    return fit(sshape(), quick_options()).dumps().encode()


def test_fetch_by_version_and_alias(endpoint, bus, model_text):
    served = {("reach", "1"): model_text, ("reach", "production"): model_text}
    asked: list[tuple[str, str]] = []

    def lookup(name: str, ref: str) -> bytes | None:
        asked.append((name, ref))
        return served.get((name, ref))

    with Bus.open(BusSettings(connect=[endpoint])) as server:
        queryable = serve_models(server, lookup)
        model = fetch_model(bus, "reach", "production", timeout_s=10)
        assert model.dumps().encode() == model_text
        x = np.array([[10.0, 5.0], [-3.0, 20.0]])
        np.testing.assert_allclose(model.velocity(x), fit(sshape(), quick_options()).velocity(x))
        assert fetch_model(bus, "reach", 1).n_components == model.n_components
        with pytest.raises(ModelNotFoundError, match="reach@7"):
            fetch_model(bus, "reach", 7, timeout_s=0.5)
        # The events topic shares the key space but is never a version or an alias.
        assert bus.fetch(bus.keys.model("reach", "events"), timeout_s=0.5) is None
        assert ("reach", "events") not in asked
        queryable.undeclare()


def test_the_reply_names_the_version_behind_an_alias(endpoint, bus, model_text):
    aliases = {"production": 4}

    def lookup(name: str, ref: str) -> ServedModel | bytes | None:
        if ref == "old":  # a lookup from before versions were attached: bytes only
            return model_text
        version = aliases.get(ref, int(ref) if ref.isdigit() else None)
        return ServedModel(model_text, version) if version == 4 else None

    with Bus.open(BusSettings(connect=[endpoint])) as server:
        queryable = serve_models(server, lookup)
        served = fetch_served(bus, "reach", "production", timeout_s=10)
        assert served == ServedModel(model_text, 4)
        assert fetch_served(bus, "reach", 4).version == 4
        assert fetch_served(bus, "reach", "old") == ServedModel(model_text, None)
        # Askers that do not read the attachment get the same model.
        assert fetch_model(bus, "reach", "production").dumps().encode() == model_text
        queryable.undeclare()


def test_announced_events_arrive(endpoint, bus):
    inbox = bus.inbox(bus.keys.model_events("reach"))
    with Bus.open(BusSettings(connect=[endpoint])) as server:
        announcer = ModelAnnouncer(server)
        got = None
        for _ in range(100):  # until the sessions are linked
            sent = announcer.announce("reach", 3, "aliased", alias="production", data_hash="ab")
            got = inbox.get(timeout=0.1)
            if got is not None:
                break
        assert isinstance(got, ModelEvent)
        assert (got.name, got.version, got.event, got.alias) == (
            "reach",
            3,
            "aliased",
            "production",
        )
        assert got.key == bus.keys.model("reach", "production") == sent.key


def test_malformed_payload_is_a_model_file_error(endpoint, bus):
    from shared.ds import ModelFileError

    with Bus.open(BusSettings(connect=[endpoint])) as server:
        queryable = serve_models(server, lambda name, ref: b'{"format": "other"}')
        with pytest.raises(ModelFileError, match="broken@1: not an Attractor model"):
            fetch_model(bus, "broken", 1, timeout_s=10)
        queryable.undeclare()
