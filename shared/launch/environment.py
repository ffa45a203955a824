"""What a child process runs with: the environment of one bus, and this checkout's code.

`REPO` is the one place that knows where the code lives: the directory holding `shared/`
and `services/` (the checkout, or site-packages when installed). The tests' and the
benches' processes run this very code whatever the caller's directory: `REPO` is their
PYTHONPATH (`child_env(..., isolated=True)`) and their working directory
(`Supervisor(cwd=REPO)`).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

from shared.bus.settings import BusSettings

REPO = Path(__file__).resolve().parents[2]


def child_env(
    bus: BusSettings | str,
    base: Mapping[str, str] | None = None,
    *,
    isolated: bool = False,
    **extra: str,
) -> dict[str, str]:
    """The environment of a child process joined to the bus of `bus` (settings, or one
    endpoint with the bus's defaults otherwise), made from `base` (default: ours).

    The launcher's services inherit its environment, ATTRACTOR_* settings included (they
    run as the user configured them). `isolated` (the tests' and benches' processes):
    without any ATTRACTOR_* variable of the caller, logging at INFO, this checkout's code
    on PYTHONPATH. `extra` variables are set last.
    """
    settings = BusSettings(connect=[bus]) if isinstance(bus, str) else bus
    env = dict(os.environ if base is None else base)
    # Every flag reads its ATTRACTOR_<FLAG> (shared.cli.parser), so children see the
    # caller's choices; not ATTRACTOR_JSON, the caller's own summary (`demo --json`),
    # which every child writing its counts there would overwrite.
    env.pop("ATTRACTOR_JSON", None)
    if isolated:
        env = {k: v for k, v in env.items() if not k.startswith("ATTRACTOR_")}
        env.update(ATTRACTOR_LOG_LEVEL="INFO", PYTHONPATH=str(REPO))
    env["ATTRACTOR_ZENOH_CONNECT"] = ",".join(settings.connect)
    env["ATTRACTOR_PREFIX"] = settings.prefix
    # Where it listens and how it joins, when not the one machine's defaults (another
    # host's address, a client of a router); else whatever the caller's environment says.
    defaults = BusSettings()
    if settings.listen != defaults.listen:
        env["ATTRACTOR_ZENOH_LISTEN"] = ",".join(settings.listen)
    if settings.mode != defaults.mode:
        env["ATTRACTOR_ZENOH_MODE"] = settings.mode
    if settings.config_file is not None:
        env["ATTRACTOR_ZENOH_CONFIG"] = str(settings.config_file)
    # Off when the hub is started (or found) first: nobody else should take its port.
    env["ATTRACTOR_HUB_FALLBACK"] = "1" if settings.hub_fallback else "0"
    env.setdefault("PYTHONUNBUFFERED", "1")
    env.update(extra)
    return env
