"""The one map from key-expression pattern to message type.

Publishers, subscribers, the recorder, the reader and the replayer all look types up
here, so a topic has exactly one schema everywhere.
"""

from __future__ import annotations

from dataclasses import dataclass

import zenoh

from shared.bus.messages import (
    ControllerEvent,
    ControllerStatus,
    DemoMarker,
    EndEffectorPose,
    JointState,
    JointVelocityCommand,
    LoopHealth,
    Message,
    ModelEvent,
    ObjectPose,
    Perturbation,
    SceneDescription,
    SimClock,
    TargetPose,
)
from shared.foxglove.messages import FrameTransforms, JointStates, Log, SceneUpdate


@dataclass(frozen=True)
class Route:
    """A pattern relative to the prefix, its type, and its delivery policy.

    `lossless` routes are published with congestion control BLOCK (a command or event
    must not vanish); the others with DROP, where a fresher sample soon replaces a lost
    one and a slow receiver must not stall the publisher (state streams).
    """

    pattern: str
    message_type: type[Message]
    lossless: bool


ROUTES: tuple[Route, ...] = (
    Route("robots/*/joint_state", JointState, lossless=False),
    Route("robots/*/ee_pose", EndEffectorPose, lossless=False),
    Route("robots/*/command", JointVelocityCommand, lossless=True),
    Route("robots/*/perturbation", Perturbation, lossless=True),
    Route("targets/*/pose", TargetPose, lossless=False),
    Route("controllers/*/status", ControllerStatus, lossless=True),
    Route("models/*/events", ModelEvent, lossless=True),
    Route("sim/clock", SimClock, lossless=True),
    Route("objects/*/pose", ObjectPose, lossless=False),
    Route("teach/*/demo", DemoMarker, lossless=True),
    Route("sim/scene", SceneDescription, lossless=False),
    # Foxglove-shaped, for recordings (shared.foxglove); big scenes are rare: lossless.
    Route("robots/*/joints", JointStates, lossless=False),
    Route("robots/*/visuals", SceneUpdate, lossless=True),
    Route("sim/transforms", FrameTransforms, lossless=False),
    Route("sim/objects", SceneUpdate, lossless=True),
    Route("controllers/*/health", LoopHealth, lossless=True),
    Route("controllers/*/events", ControllerEvent, lossless=True),
    Route("controllers/*/scene", SceneUpdate, lossless=True),
    Route("controllers/*/frames", FrameTransforms, lossless=True),
    Route("logs/*", Log, lossless=True),
)


class Registry:
    """Looks up the route of a key relative to the prefix."""

    def __init__(self, routes: tuple[Route, ...] = ROUTES) -> None:
        self._routes = [(zenoh.KeyExpr(r.pattern), r) for r in routes]
        self._by_name = {r.message_type.__name__: r.message_type for r in routes}

    def route(self, relative_key: str) -> Route | None:
        try:
            key = zenoh.KeyExpr(relative_key)
        except Exception:  # zenoh raises ZError on a malformed key; treat it as unknown
            return None
        for pattern, route in self._routes:
            if pattern.includes(key):
                return route
        return None

    def type_by_name(self, name: str) -> type[Message] | None:
        """The message type of a class name, as stored in MCAP channel metadata."""
        return self._by_name.get(name)

    @property
    def routes(self) -> list[Route]:
        return [r for _, r in self._routes]
