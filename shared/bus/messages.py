"""Message schemas of the bus: pydantic models, serialised as JSON.

SI units throughout (metres, radians, seconds, newtons); timestamps are integer
nanoseconds since the Unix epoch. The same models give the JSON schema stored in MCAP
recordings, so a log opens in Foxglove with typed fields.

Unknown fields are ignored on parsing (pydantic's default) so that an older subscriber
keeps working when a newer publisher adds a field.
"""

from __future__ import annotations

import time
from typing import ClassVar, Literal, Self

from pydantic import BaseModel, ConfigDict, Field, computed_field, model_validator


class Header(BaseModel):
    """Carried by every message: when it was stamped, its publisher's counter, its frame."""

    stamp_ns: int = Field(
        ge=0,
        description="ns since the Unix epoch (wall clock), or simulation time since the start "
        "of a lock-step simulation",
    )
    seq: int = Field(default=0, ge=0, description="per-publisher counter, from 0")
    frame_id: str = Field(default="", description="coordinate frame, for spatial messages")

    @classmethod
    def now(cls, seq: int = 0, frame_id: str = "") -> Header:
        return cls(stamp_ns=time.time_ns(), seq=seq, frame_id=frame_id)


class Message(BaseModel):
    """Base of every bus message. `schema_name` names its MCAP schema."""

    model_config = ConfigDict(frozen=True)

    schema_name: ClassVar[str] = ""
    header: Header

    @classmethod
    def mcap_schema_name(cls) -> str:
        return cls.schema_name or f"attractor.{cls.__name__}"


class Vector3(BaseModel):
    model_config = ConfigDict(frozen=True)

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0


class Quaternion(BaseModel):
    """Orientation as a unit quaternion, scalar last (x, y, z, w) as Foxglove and ROS."""

    model_config = ConfigDict(frozen=True)

    x: float = 0.0
    y: float = 0.0
    z: float = 0.0
    w: float = 1.0


class Pose(BaseModel):
    model_config = ConfigDict(frozen=True)

    position: Vector3 = Vector3()
    orientation: Quaternion = Quaternion()


class FoxgloveTime(BaseModel):
    """Foxglove's JSON time: whole seconds and nanoseconds."""

    sec: int
    nsec: int


class PoseInFrameMessage(Message):
    """A pose shaped as `foxglove.PoseInFrame`: `timestamp`, `frame_id` and `pose`.

    `timestamp` and `frame_id` are derived from the header when serialising (so the
    header stays the single source of truth) and are ignored when parsing.
    """

    schema_name: ClassVar[str] = "foxglove.PoseInFrame"
    pose: Pose = Pose()

    @computed_field  # type: ignore[prop-decorator]
    @property
    def timestamp(self) -> FoxgloveTime:
        sec, nsec = divmod(self.header.stamp_ns, 1_000_000_000)
        return FoxgloveTime(sec=sec, nsec=nsec)

    @computed_field  # type: ignore[prop-decorator]
    @property
    def frame_id(self) -> str:
        return self.header.frame_id


class EndEffectorPose(PoseInFrameMessage):
    """Measured pose of a robot's end effector, in `header.frame_id` (usually its base)."""


class TargetPose(PoseInFrameMessage):
    """Pose of a target the controller should reach (from the tracker or a user)."""


class ObjectPose(PoseInFrameMessage):
    """Pose of a scene object (a task's ball, brick, box), as the simulator measures it."""


def _check_same_length(names: list[str], values: list[float], what: str) -> None:
    if len(names) != len(values):
        raise ValueError(f"{len(names)} names but {len(values)} {what}")


class JointState(Message):
    names: list[str]
    position: list[float] = Field(description="rad (or m for prismatic joints)")
    velocity: list[float] = Field(default_factory=list, description="rad/s; empty if unknown")

    @model_validator(mode="after")
    def _lengths(self) -> Self:
        _check_same_length(self.names, self.position, "positions")
        if self.velocity:
            _check_same_length(self.names, self.velocity, "velocities")
        return self


class ModelProvenance(BaseModel):
    """Who was in control: the model version, the ref it was resolved from, its data."""

    model_config = ConfigDict(frozen=True)

    name: str = Field(description="model name, or the file's name")
    version: int | None = Field(default=None, description="None: a model file")
    ref: str = Field(default="", description="what the controller asked for: alias, latest, N")
    dataset: str = Field(default="", description="hash of the demonstrations it learned from")


class JointVelocityCommand(Message):
    names: list[str]
    velocities: list[float] = Field(description="rad/s")
    state_stamp_ns: int = Field(ge=0, description="header stamp of the joint state answered")
    state_received_ns: int | None = Field(
        default=None,
        ge=0,
        description="when the controller received that state (wall clock, ns): with the two "
        "stamps it splits the state-to-command latency into its hops",
    )
    model: str = Field(default="", description="model that produced it, e.g. 'reach@3'")
    provenance: ModelProvenance | None = Field(
        default=None, description="which model, resolved from what, trained on what"
    )

    @model_validator(mode="after")
    def _lengths(self) -> Self:
        _check_same_length(self.names, self.velocities, "velocities")
        return self


class Perturbation(Message):
    """Push a link with a force for a while, or displace joints instantly."""

    kind: Literal["push", "displace"]
    link: str = Field(default="", description="link to push (kind='push')")
    force: Vector3 = Field(default=Vector3(), description="N, in the world frame")
    duration_s: float = Field(default=0.0, ge=0.0, description="s, for kind='push'")
    joint_names: list[str] = Field(default_factory=list)
    joint_offsets: list[float] = Field(default_factory=list, description="rad, kind='displace'")

    @model_validator(mode="after")
    def _fields_for_kind(self) -> Self:
        if self.kind == "push" and (not self.link or self.duration_s <= 0.0):
            raise ValueError("a push needs a link and a positive duration_s")
        if self.kind == "displace":
            if not self.joint_names:
                raise ValueError("a displacement needs joint_names and joint_offsets")
            _check_same_length(self.joint_names, self.joint_offsets, "joint_offsets")
        return self


class TickStatistics(BaseModel):
    """A controller loop's timing: over the last `window` ticks, and counts since start."""

    model_config = ConfigDict(frozen=True)

    ticks: int = Field(default=0, ge=0, description="ticks run since start")
    missed: int = Field(default=0, ge=0, description="deadlines skipped since start")
    window: int = Field(default=0, ge=0, description="ticks the percentiles cover")
    period_mean_s: float | None = None
    lateness_p50_s: float | None = None
    lateness_p99_s: float | None = None
    lateness_max_s: float | None = None
    compute_p50_s: float | None = None
    compute_p99_s: float | None = None
    compute_max_s: float | None = None


class ControllerStatus(Message):
    robot: str
    # idle: holding for want of state, target or model; stale: the state stopped coming
    # (zero velocity); invalid: NaN or malformed state or target (holding); outside: out
    # of region C or below the confidence threshold with `--outside stop` (holding);
    # fallback: the same, driving with the attractor's linear system (or a blend of the
    # model with it near C's faces and the threshold); reposture: the flow stalled where
    # the arm cannot follow it, back toward home in joint space; unreachable: stalled
    # again (holding; the detail says why: out of reach, a joint limit, contact).
    state: Literal[
        "idle",
        "running",
        "converged",
        "stopped",
        "error",
        "stale",
        "invalid",
        "outside",
        "fallback",
        "reposture",
        "unreachable",
    ]
    model: str = Field(default="", description="model in use, e.g. 'reach@3'")
    target: str = Field(default="", description="target being tracked")
    distance_to_target: float | None = Field(default=None, description="m (or rad)")
    inside_region: bool | None = Field(
        default=None, description="whether the state is inside the region of applicability"
    )
    rate_hz: float | None = None
    detail: str = ""
    since_ns: int | None = Field(default=None, description="when `state` began (wall clock)")
    confident: bool | None = Field(
        default=None, description="whether the confidence map (Eq. 18) is above its threshold"
    )
    outside_policy: Literal["stop", "fallback"] | None = Field(
        default=None, description="what applies out of region C or below the threshold"
    )
    invalid_inputs: int = Field(default=0, ge=0, description="NaN or malformed inputs seen")
    ticks: TickStatistics | None = None


class LoopHealth(Message):
    """A controller's loop over the last second (one per robot it drives, once a second).

    The tick figures are the process's (one loop drives all its robots); `stale_*` are
    this robot's: ticks it held because its state stopped coming, and stale periods begun.
    """

    robot: str
    window_s: float = Field(ge=0.0, description="s the figures cover (about 1)")
    ticks: int = Field(ge=0)
    rate_hz: float | None = Field(default=None, description="ticks per second run")
    missed: int = Field(ge=0, description="deadlines skipped in the window")
    lateness_p50_s: float | None = None
    lateness_p99_s: float | None = None
    lateness_max_s: float | None = None
    compute_p99_s: float | None = None
    stale_ticks: int = Field(default=0, ge=0)
    stale_periods: int = Field(default=0, ge=0, description="stale periods that began")


class ControllerEvent(Message):
    """Something a controller did that a recording must show: a model swap for now."""

    robot: str
    event: Literal["model_swap", "model_refused"]
    model: str = Field(default="", description="the model now in use, e.g. 'reach@3'")
    previous: str = Field(default="", description="the model before")
    provenance: ModelProvenance | None = None
    detail: str = ""


class ModelEvent(Message):
    """A model version was published or an alias moved; fetch it from `key` (a queryable)."""

    name: str
    version: int = Field(ge=0)
    event: Literal["published", "aliased", "deleted"]
    alias: str = ""
    key: str = Field(default="", description="queryable key answering with the model JSON")
    data_hash: str = ""


class SimClock(Message):
    """Simulation time in lock-step mode."""

    sim_time_ns: int = Field(ge=0)
    step: int = Field(ge=0)
    dt_s: float = Field(gt=0.0)


class DemoMarker(Message):
    """Teaching: where demonstration `demo` of `robot` starts or ends in a recording.

    `header.stamp_ns` is the stamp of the robot state (`joint_state` / `ee_pose`) at which
    it starts or ends, so that the recording's own states, stamped the same way, fall
    inside [start, end] exactly (simulation time in lock-step).
    """

    robot: str
    demo: int = Field(ge=0)
    event: Literal["start", "end"]


class SceneRobot(BaseModel):
    """A simulated robot: its name on the bus, its catalogue robot and where its base is."""

    model_config = ConfigDict(frozen=True)

    name: str
    kind: str = Field(description="catalogue robot (shared.robots.catalogue)")
    base: Pose = Field(description="base pose in the world frame")


class SceneShape(BaseModel):
    """A scene object as a primitive: sizes as shared.robots.scene.SceneObject gives them."""

    model_config = ConfigDict(frozen=True)

    name: str
    shape: Literal["box", "cylinder", "sphere"]
    size: list[float] = Field(
        description="m: box full edges (x, y, z); cylinder (radius, height along z); "
        "sphere (radius,)"
    )
    pose: Pose = Field(description="pose in the world frame when stamped")
    colour: list[float] = Field(
        default_factory=lambda: [0.7, 0.7, 0.7, 1.0], description="RGBA in [0, 1]"
    )
    mass: float = Field(default=0.0, ge=0.0, description="kg; 0: static")

    @model_validator(mode="after")
    def _sizes(self) -> Self:
        wanted = {"box": 3, "cylinder": 2, "sphere": 1}[self.shape]
        if len(self.size) != wanted or not all(s > 0 for s in self.size):
            raise ValueError(f"a {self.shape} needs {wanted} positive sizes, got {self.size}")
        if len(self.colour) != 4:
            raise ValueError(f"colour needs 4 values (RGBA), got {len(self.colour)}")
        return self


class SceneDescription(Message):
    """What the simulator holds: its robots' base poses and its objects, in `world`.

    Published at start-up and then about once a second (a late subscriber gets it
    soon); moving objects' poses also come at the state rate on `objects/NAME/pose`.
    """

    robots: list[SceneRobot] = Field(default_factory=list)
    objects: list[SceneShape] = Field(default_factory=list)


MESSAGE_TYPES: tuple[type[Message], ...] = (
    JointState,
    EndEffectorPose,
    TargetPose,
    JointVelocityCommand,
    Perturbation,
    ControllerStatus,
    ModelEvent,
    SimClock,
    ObjectPose,
    DemoMarker,
    SceneDescription,
    LoopHealth,
    ControllerEvent,
)
