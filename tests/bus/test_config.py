"""The Zenoh configuration the factory builds, and a session from a config file."""

from __future__ import annotations

import json

from shared.bus.messages import SimClock
from shared.bus.session import Bus
from shared.bus.settings import BusSettings
from shared.bus.zenoh_config import zenoh_config
from shared.launch.ports import free_port


def _get(config, key):
    return json.loads(config.get_json(key))  # Zenoh hands values back as JSON text


def test_default_config_is_loopback_without_multicast():
    config = zenoh_config(BusSettings())
    assert _get(config, "scouting/multicast/enabled") is False
    assert _get(config, "connect/endpoints") == ["tcp/127.0.0.1:7447"]
    # Hub fallback first (not fatal when taken), then a listener of our own on a free port.
    assert _get(config, "listen/endpoints") == ["tcp/127.0.0.1:7447", "tcp/127.0.0.1:0"]
    hub = zenoh_config(BusSettings(), hub="tcp/127.0.0.1:9999")
    assert _get(hub, "listen/endpoints") == ["tcp/127.0.0.1:9999"]
    plain = zenoh_config(BusSettings(hub_fallback=False))
    assert _get(plain, "listen/endpoints") == ["tcp/127.0.0.1:0"]


def test_a_config_file_replaces_the_defaults(tmp_path):
    port = free_port()
    path = tmp_path / "zenoh.json5"
    path.write_text(
        "{ mode: 'peer', // a JSON5 file, as for a router or TLS set-up\n"
        f"  listen: {{ endpoints: ['tcp/127.0.0.1:{port}'] }},\n"
        "  scouting: { multicast: { enabled: false } } }\n"
    )
    from_file = BusSettings.from_env({"ATTRACTOR_ZENOH_CONFIG": str(path)})
    with (
        Bus.open(from_file) as listener,
        Bus.open(BusSettings(connect=[f"tcp/127.0.0.1:{port}"], hub_fallback=False)) as other,
    ):
        key = listener.keys.sim_clock()
        inbox = listener.inbox(key)
        publisher = other.publisher(key)
        message = SimClock(header=publisher.header(), sim_time_ns=5, step=1, dt_s=0.01)
        for _ in range(100):  # until the subscription has reached the publisher's side
            if publisher.matching:
                break
            inbox.get(timeout=0.05)
        publisher.put(message)
        assert inbox.get(timeout=5) == message
