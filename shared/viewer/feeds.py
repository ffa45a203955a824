"""What fills the viewer's `WorldState`: the live bus, or an MCAP recording played back."""

from __future__ import annotations

import logging
import threading
import time
from pathlib import Path

import zenoh

from shared.bus.keys import Keys
from shared.bus.mcap_log import LogReader
from shared.bus.session import Bus, describe_error
from shared.viewer.world import WorldState

log = logging.getLogger(__name__)

LOOP_PAUSE_S = 1.0  # between the end of a recording and its start again

# Subscriptions, relative to the prefix: every robot, target, controller and object, and
# the simulator's scene.
WORLD_TOPICS = (
    "robots/*/joint_state",
    "robots/*/ee_pose",
    "targets/*/pose",
    "controllers/*/status",
    "controllers/*/health",
    "sim/scene",
    "objects/*/pose",
)


def subscribe_world(bus: Bus, world: WorldState) -> list[zenoh.Subscriber]:
    """Subscribe `world` to every robot, target and controller on the bus; keep the result."""
    warned: set[str] = set()

    def subscribe(pattern: str) -> zenoh.Subscriber:
        message_type = bus.message_type(bus.keys.key(pattern))

        def on_sample(sample: zenoh.Sample) -> None:
            key = str(sample.key_expr)
            try:
                message = message_type.model_validate_json(sample.payload.to_bytes())
            except ValueError as exc:
                if key not in warned:  # one line per key, not one per message
                    warned.add(key)
                    log.warning("dropping malformed messages on %s: %s", key, describe_error(exc))
                return
            world.update(bus.keys.relative(key) or key, message)

        return bus.subscribe_raw(bus.keys.key(pattern), on_sample)

    return [subscribe(pattern) for pattern in WORLD_TOPICS]


def play_log(
    path: Path | str,
    world: WorldState,
    stop: threading.Event,
    *,
    keys: Keys,
    rate: float = 1.0,
    loop: bool = True,
) -> int:
    """Feed a recording's messages into `world` with their recorded timing; returns how many.

    With `loop`, starts over at the end until `stop` is set (a past run keeps playing for
    whoever opens the page late).
    """
    reader = LogReader(path)
    relative = [(keys.relative(m.topic), m) for m in reader.messages() if m.message is not None]
    relative = [(k, m) for k, m in relative if k is not None]
    if not relative:
        log.warning("%s holds no messages under %s/", path, keys.prefix)
        return 0
    fed, rounds = 0, 0
    first = relative[0][1].log_time_ns
    duration_s = (relative[-1][1].log_time_ns - first) / 1e9
    while not stop.is_set():
        start = time.monotonic()
        for key, m in relative:
            delay = start + (m.log_time_ns - first) / 1e9 / rate - time.monotonic()
            if delay > 0 and stop.wait(delay):
                return fed
            world.update(key, m.message)
            fed += 1
        rounds += 1
        if rounds == 1:
            log.info("played %d messages (%.1f s) from %s", len(relative), duration_s, path)
        if not loop or stop.wait(LOOP_PAUSE_S):
            break
    return fed
