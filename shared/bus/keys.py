"""Key expressions of the bus, under one configurable prefix (default `attractor`)."""

from __future__ import annotations

from dataclasses import dataclass

from shared.bus.defaults import DEFAULT_PREFIX


def _segment(value: str, what: str) -> str:
    # A name becomes one key segment: Zenoh would read '/' as nesting and '*', '$', '?', '#'
    # as wildcards or reserved characters.
    if not value or any(c in value for c in "/*$?#"):
        raise ValueError(f"invalid {what} {value!r}: must be non-empty without / * $ ? #")
    return value


@dataclass(frozen=True)
class Keys:
    """Builds the key of each topic; `relative()` strips the prefix again."""

    prefix: str = DEFAULT_PREFIX

    def __post_init__(self) -> None:
        if not self.prefix or self.prefix.startswith("/") or self.prefix.endswith("/"):
            raise ValueError(f"invalid key prefix {self.prefix!r}")

    def key(self, relative: str) -> str:
        return f"{self.prefix}/{relative}"

    def relative(self, key: str) -> str | None:
        """The key without the prefix, or None when the key lies outside it."""
        head = self.prefix + "/"
        return key[len(head) :] if key.startswith(head) else None

    def everything(self) -> str:
        return self.key("**")

    def joint_state(self, robot: str) -> str:
        return self.key(f"robots/{_segment(robot, 'robot')}/joint_state")

    def ee_pose(self, robot: str) -> str:
        return self.key(f"robots/{_segment(robot, 'robot')}/ee_pose")

    def command(self, robot: str) -> str:
        return self.key(f"robots/{_segment(robot, 'robot')}/command")

    def joints(self, robot: str) -> str:
        """The joint state again, as `foxglove.JointStates` (for Foxglove's panels)."""
        return self.key(f"robots/{_segment(robot, 'robot')}/joints")

    def visuals(self, robot: str) -> str:
        """The robot's link geometry as a `foxglove.SceneUpdate`, frame-locked to its links."""
        return self.key(f"robots/{_segment(robot, 'robot')}/visuals")

    def perturbation(self, robot: str) -> str:
        return self.key(f"robots/{_segment(robot, 'robot')}/perturbation")

    def target_pose(self, target: str) -> str:
        return self.key(f"targets/{_segment(target, 'target')}/pose")

    def object_pose(self, name: str) -> str:
        """Pose of a simulated scene object (the tracker's camera finds the ball by it)."""
        return self.key(f"objects/{_segment(name, 'object')}/pose")

    def controller_status(self, robot: str) -> str:
        return self.key(f"controllers/{_segment(robot, 'robot')}/status")

    def controller_health(self, robot: str) -> str:
        return self.key(f"controllers/{_segment(robot, 'robot')}/health")

    def controller_events(self, robot: str) -> str:
        return self.key(f"controllers/{_segment(robot, 'robot')}/events")

    def controller_scene(self, robot: str) -> str:
        """The model's scene (region C, streamlines, attractor) in the frame ROBOT/model."""
        return self.key(f"controllers/{_segment(robot, 'robot')}/scene")

    def controller_frames(self, robot: str) -> str:
        """world -> ROBOT/model: the frame the controller reads its model in."""
        return self.key(f"controllers/{_segment(robot, 'robot')}/frames")

    def log(self, service: str) -> str:
        """A service's log lines as `foxglove.Log`."""
        return self.key(f"logs/{_segment(service, 'service')}")

    def model_events(self, name: str) -> str:
        return self.key(f"models/{_segment(name, 'model name')}/events")

    def model(self, name: str, version: int | str) -> str:
        """The queryable that answers with a model file (version number or alias)."""
        return self.key(
            f"models/{_segment(name, 'model name')}/{_segment(str(version), 'version')}"
        )

    def dataset(self, data_hash: str) -> str:
        """The queryable that answers with a dataset's demonstration paths, by its hash."""
        return self.key(f"datasets/{_segment(data_hash, 'data hash')}")

    def demo_marker(self, robot: str) -> str:
        """Where teaching marks the start and end of each demonstration."""
        return self.key(f"teach/{_segment(robot, 'robot')}/demo")

    def sim_clock(self) -> str:
        return self.key("sim/clock")

    def sim_scene(self) -> str:
        """The simulator's robots (base poses) and objects (shapes), about once a second."""
        return self.key("sim/scene")

    def sim_transforms(self) -> str:
        """Every frame the simulator knows: robots' bases and links, objects (state rate)."""
        return self.key("sim/transforms")

    def sim_objects(self) -> str:
        """The scene's objects as a `foxglove.SceneUpdate`, frame-locked to their frames."""
        return self.key("sim/objects")

    def alive(self, service: str, instance: str = "*") -> str:
        """Liveliness token of one service instance (`*`: any instance)."""
        if instance != "*":
            _segment(instance, "instance")
        return self.key(f"alive/{_segment(service, 'service')}/{instance}")
