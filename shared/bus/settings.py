"""How a process joins the bus: defaults for one machine, environment for the rest.

Environment variables (the same names the CLI flags map to):
- `ATTRACTOR_ZENOH_CONNECT`: comma-separated endpoints to connect to (default the hub,
  `tcp/127.0.0.1:7447`);
- `ATTRACTOR_ZENOH_LISTEN`: comma-separated endpoints to listen on (default
  `tcp/127.0.0.1:0`, a free port, so that gossip can link peers directly);
- `ATTRACTOR_ZENOH_CONFIG`: a full Zenoh JSON5 file instead (routers, TLS, multi-host);
- `ATTRACTOR_ZENOH_MODE`: `peer` (default) or `client`;
- `ATTRACTOR_HUB_FALLBACK`: on (default) lets a process also try to listen on the hub
  endpoint, so that two services find each other even when no hub is running; on/off
  as every on/off variable (`shared.switches.on_off`: 1/true/yes/on, 0/false/no/off),
  anything else is a ValueError naming it;
- `ATTRACTOR_PREFIX`: the key prefix (default `attractor`).
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, Field, field_validator

from shared.bus.defaults import DEFAULT_HUB, DEFAULT_PREFIX
from shared.switches import on_off


def _split(value: str) -> list[str]:
    return [part.strip() for part in value.split(",") if part.strip()]


class BusSettings(BaseModel):
    prefix: str = DEFAULT_PREFIX
    connect: list[str] = Field(default_factory=lambda: [DEFAULT_HUB])
    listen: list[str] = Field(default_factory=lambda: ["tcp/127.0.0.1:0"])
    config_file: Path | None = None
    mode: Literal["peer", "client"] = "peer"
    hub_fallback: bool = True

    @field_validator("prefix")
    @classmethod
    def _plain_key(cls, prefix: str) -> str:
        # Checked here, before any session opens: Zenoh would refuse it only when the
        # first key is declared, deep inside a running service.
        if not re.fullmatch(r"[^/*$#?]+(/[^/*$#?]+)*", prefix):
            raise ValueError("a key prefix is chunks separated by single '/', no * $ # ?")
        return prefix

    @classmethod
    def from_env(cls, env: Mapping[str, str] | None = None, **overrides: object) -> BusSettings:
        """Settings from `ATTRACTOR_*` variables; non-None `overrides` (CLI flags) win."""
        env = os.environ if env is None else env
        values: dict[str, object] = {}
        if env.get("ATTRACTOR_PREFIX"):
            values["prefix"] = env["ATTRACTOR_PREFIX"]
        if env.get("ATTRACTOR_ZENOH_CONNECT"):
            values["connect"] = _split(env["ATTRACTOR_ZENOH_CONNECT"])
        if env.get("ATTRACTOR_ZENOH_LISTEN"):
            values["listen"] = _split(env["ATTRACTOR_ZENOH_LISTEN"])
        if env.get("ATTRACTOR_ZENOH_CONFIG"):
            values["config_file"] = Path(env["ATTRACTOR_ZENOH_CONFIG"])
        if env.get("ATTRACTOR_ZENOH_MODE"):
            values["mode"] = env["ATTRACTOR_ZENOH_MODE"]
        if env.get("ATTRACTOR_HUB_FALLBACK"):
            text = env["ATTRACTOR_HUB_FALLBACK"]
            try:
                values["hub_fallback"] = on_off(text)
            except ValueError as error:
                raise ValueError(f"ATTRACTOR_HUB_FALLBACK={text!r}: {error}") from None
        for name, value in overrides.items():
            if value is None:
                continue
            if name in ("connect", "listen") and isinstance(value, str):
                value = _split(value)
            values[name] = value
        return cls.model_validate(values)
