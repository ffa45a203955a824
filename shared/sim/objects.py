"""Scene objects (shared.robots.scene.SceneObject) as PyBullet primitives."""

from __future__ import annotations

from dataclasses import dataclass

from shared.sim.pybullet_quiet import p
from shared.sim.robot import LinkPose


@dataclass(frozen=True)
class SceneBody:
    name: str
    body: int
    client: int

    def pose(self) -> LinkPose:
        pos, orn = p.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
        return LinkPose(tuple(pos), tuple(orn))


def shape_arguments(shape: str, size: tuple[float, ...]) -> dict[str, object]:
    """PyBullet's geometry arguments for a primitive (size as SceneObject gives it)."""
    if shape == "box":
        return {"shapeType": p.GEOM_BOX, "halfExtents": [s / 2 for s in size]}
    if shape == "cylinder":
        return {"shapeType": p.GEOM_CYLINDER, "radius": size[0], "height": size[1]}
    if shape == "sphere":
        return {"shapeType": p.GEOM_SPHERE, "radius": size[0]}
    raise ValueError(f"unknown shape {shape!r}")


def add_object(client: int, obj) -> SceneBody:
    """Create one primitive body; `obj` has name, shape, size, position, orientation,
    colour and mass as `SceneObject` does."""
    geometry = shape_arguments(obj.shape, tuple(obj.size))
    collision = p.createCollisionShape(**geometry, physicsClientId=client)
    visual = p.createVisualShape(
        **_visual_arguments(geometry), rgbaColor=list(obj.colour), physicsClientId=client
    )
    body = p.createMultiBody(
        baseMass=obj.mass,
        baseCollisionShapeIndex=collision,
        baseVisualShapeIndex=visual,
        basePosition=list(obj.position),
        baseOrientation=list(obj.orientation),
        physicsClientId=client,
    )
    return SceneBody(obj.name, body, client)


def _visual_arguments(geometry: dict[str, object]) -> dict[str, object]:
    # A cylinder's length is `height` to createCollisionShape but `length` to
    # createVisualShape.
    visual = dict(geometry)
    if "height" in visual:
        visual["length"] = visual.pop("height")
    return visual
