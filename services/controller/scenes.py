"""Draws each new model for the recording, off the loop: its streamlines take 0.1-0.5 s,
and its demonstrations are fetched from the trainer."""

from __future__ import annotations

import logging
import queue
import threading

from shared.bus.session import Bus, Publisher
from shared.distribution import fetch_demo_paths
from shared.foxglove.model_scene import model_scene

log = logging.getLogger("services.controller")


class ScenePainter:
    """A thread that publishes `model_scene` of each (robot, policy) it is handed."""

    def __init__(self, bus: Bus, robots: list[str]) -> None:
        self._pubs: list[Publisher] = [bus.publisher(bus.keys.controller_scene(r)) for r in robots]
        self._robots = robots
        self._bus = bus
        self._jobs: queue.SimpleQueue = queue.SimpleQueue()
        self._thread = threading.Thread(target=self._run, name="scene-painter", daemon=True)
        self._thread.start()

    def paint(self, robot: int, policy) -> None:
        """Queue a drawing of `policy`'s model for robot `robot` (DMP policies have none)."""
        if getattr(policy, "model", None) is not None and hasattr(policy.model, "attractors"):
            self._jobs.put((robot, policy))

    def _run(self) -> None:
        while (job := self._jobs.get()) is not None:
            robot, policy = job
            pub = self._pubs[robot]
            try:
                # The demonstrations, from the trainer that holds them (none for a file).
                demos = fetch_demo_paths(self._bus, policy.model.data_hash_)
                scene = model_scene(
                    policy.model, policy.label, self._robots[robot], pub.header(), demos
                )
                pub.put(scene)
            except Exception as exc:  # a drawing must never stop the loop
                log.warning(
                    "robot %s: cannot draw model %s: %s", self._robots[robot], policy.label, exc
                )

    def stop(self) -> None:
        self._jobs.put(None)
        self._thread.join(timeout=2.0)
