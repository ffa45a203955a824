"""Turns `BusSettings` into a `zenoh.Config` (the loopback recipe measured in DESIGN)."""

from __future__ import annotations

import json

import zenoh

from shared.bus.settings import BusSettings


def zenoh_config(settings: BusSettings, *, hub: str | None = None) -> zenoh.Config:
    """A Zenoh configuration for a service, or for the hub when `hub` names its endpoint.

    A config file, when given, is used as it is: whoever writes one wants full control.
    """
    if settings.config_file is not None:
        return zenoh.Config.from_file(str(settings.config_file))
    config = zenoh.Config()
    config.insert_json5("mode", json.dumps(settings.mode))
    # Multicast scouting is off: every process meets the others through the hub, then
    # gossip links peers directly through their own listeners.
    config.insert_json5("scouting/multicast/enabled", "false")
    if hub is not None:
        # The hub must own its endpoint: failing to bind it is fatal (the default).
        config.insert_json5("listen/endpoints", json.dumps([hub]))
        return config
    listen = list(settings.listen) if settings.mode == "peer" else []
    if settings.mode == "peer" and settings.hub_fallback:
        # Also try to bind the hub endpoints: the first process to start becomes the hub
        # when none is running, later ones fail to bind (not fatal) and connect to it.
        listen = [e for e in settings.connect if e.startswith("tcp/")] + listen
        config.insert_json5("listen/exit_on_failure", "false")
    if listen:
        config.insert_json5("listen/endpoints", json.dumps(listen))
    config.insert_json5("connect/endpoints", json.dumps(settings.connect))
    return config
