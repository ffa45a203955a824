"""Bus messages shaped as Foxglove's own schemas, so a recording opens in Foxglove as-is.

Each keeps our `header` (the recorder's publish time and sequence come from it) and adds
the fields of its Foxglove schema, `timestamp` derived from the header. Foxglove's schemas
allow extra properties, so the header does not stop a message from validating against
the official JSON schema (`schemas_files`, also stored in each MCAP file).
"""

from __future__ import annotations

from typing import ClassVar

from pydantic import BaseModel, ConfigDict, Field, computed_field

from shared.bus.messages import FoxgloveTime, Message, Pose, Quaternion, Vector3


def foxglove_time(stamp_ns: int) -> FoxgloveTime:
    sec, nsec = divmod(stamp_ns, 1_000_000_000)
    return FoxgloveTime(sec=sec, nsec=nsec)


class _Frozen(BaseModel):
    model_config = ConfigDict(frozen=True)


class StampedMessage(Message):
    """A Foxglove-shaped message: `timestamp` is the header's stamp."""

    @computed_field  # type: ignore[prop-decorator]
    @property
    def timestamp(self) -> FoxgloveTime:
        return foxglove_time(self.header.stamp_ns)


# -- transforms and joints --------------------------------------------------------------


class FrameTransform(_Frozen):
    timestamp: FoxgloveTime
    parent_frame_id: str
    child_frame_id: str
    translation: Vector3
    rotation: Quaternion


class FrameTransforms(Message):
    """`foxglove.FrameTransforms`: world -> each robot's base -> each link, and objects."""

    schema_name: ClassVar[str] = "foxglove.FrameTransforms"
    transforms: list[FrameTransform]


class JointValue(_Frozen):
    name: str
    position: float
    velocity: float | None = None
    effort: float | None = Field(default=None, description="N m (or N)")


class JointStates(StampedMessage):
    """`foxglove.JointStates`, beside our JointState (which the controller answers)."""

    schema_name: ClassVar[str] = "foxglove.JointStates"
    joints: list[JointValue]


# -- logs -------------------------------------------------------------------------------

LOG_LEVELS = {"DEBUG": 1, "INFO": 2, "WARNING": 3, "ERROR": 4, "CRITICAL": 5}


class Log(StampedMessage):
    """`foxglove.Log`: one log line of a service (`name` is its logger)."""

    schema_name: ClassVar[str] = "foxglove.Log"
    level: int = Field(ge=0, le=5, description="0 unknown, 1 debug ... 5 fatal")
    message: str
    name: str
    file: str = ""
    line: int = Field(default=0, ge=0)


# -- scenes -----------------------------------------------------------------------------


class Color(_Frozen):
    r: float
    g: float
    b: float
    a: float = 1.0

    @classmethod
    def of(cls, rgba) -> Color:
        r, g, b, *a = (float(c) for c in rgba)
        return cls(r=r, g=g, b=b, a=a[0] if a else 1.0)


class Duration(_Frozen):
    sec: int = 0
    nsec: int = 0


class KeyValuePair(_Frozen):
    key: str
    value: str


class CubePrimitive(_Frozen):
    pose: Pose
    size: Vector3
    color: Color


class SpherePrimitive(_Frozen):
    pose: Pose
    size: Vector3
    color: Color


class CylinderPrimitive(_Frozen):
    pose: Pose
    size: Vector3
    bottom_scale: float = 1.0
    top_scale: float = 1.0
    color: Color


LINE_STRIP, LINE_LOOP, LINE_LIST = 0, 1, 2


class LinePrimitive(_Frozen):
    type: int = LINE_STRIP
    pose: Pose = Pose()
    thickness: float = 2.0
    scale_invariant: bool = True  # thickness in pixels
    points: list[Vector3]
    color: Color
    colors: list[Color] = Field(default_factory=list)
    indices: list[int] = Field(default_factory=list)


class ModelPrimitive(_Frozen):
    pose: Pose
    scale: Vector3 = Vector3(x=1.0, y=1.0, z=1.0)
    color: Color
    override_color: bool = True
    url: str = ""
    media_type: str = "model/stl"
    data: str = Field(default="", description="the model file, base64")


class SceneEntity(_Frozen):
    timestamp: FoxgloveTime
    frame_id: str
    id: str
    lifetime: Duration = Duration()  # 0: until replaced or deleted
    frame_locked: bool = True
    metadata: list[KeyValuePair] = Field(default_factory=list)
    arrows: list[dict] = Field(default_factory=list)
    cubes: list[CubePrimitive] = Field(default_factory=list)
    spheres: list[SpherePrimitive] = Field(default_factory=list)
    cylinders: list[CylinderPrimitive] = Field(default_factory=list)
    lines: list[LinePrimitive] = Field(default_factory=list)
    triangles: list[dict] = Field(default_factory=list)
    texts: list[dict] = Field(default_factory=list)
    models: list[ModelPrimitive] = Field(default_factory=list)


class SceneEntityDeletion(_Frozen):
    timestamp: FoxgloveTime
    type: int = Field(description="0: the entity `id`, 1: every entity")
    id: str = ""


class SceneUpdate(Message):
    """`foxglove.SceneUpdate`: entities to add or replace, and deletions first."""

    schema_name: ClassVar[str] = "foxglove.SceneUpdate"
    deletions: list[SceneEntityDeletion] = Field(default_factory=list)
    entities: list[SceneEntity] = Field(default_factory=list)


FOXGLOVE_TYPES: tuple[type[Message], ...] = (FrameTransforms, JointStates, Log, SceneUpdate)
