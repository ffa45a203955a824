"""A robot's visual geometry from its URDF, and the pose of every link for a joint state.

`yourdfpy` parses the URDF's visuals and `trimesh` loads the meshes (STL, OBJ, DAE) and
builds the primitives, so that every visual part reaches the scene as one kind of
thing: a triangle mesh in its link's frame. Pinocchio poses every link in one pass
(yourdfpy's scene-graph look-ups cost 7 ms a frame for the iCub's 39 links). A mesh
that cannot be loaded becomes a box of the link's size, with one warning naming the file.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
import trimesh
import yourdfpy

from shared.robots.catalogue import RobotSpec
from shared.robots.urdf_limits import URDFError
from shared.viewer.transforms import pose_matrix

log = logging.getLogger(__name__)

DEFAULT_RGBA = (0.72, 0.74, 0.78, 1.0)
# A mesh with more triangles is simplified to this many: the browser draws it in software
# here (swiftshader): the moving iCub stalled headless Chromium with 270 k and with 82 k.
MAX_FACES_PER_MESH = 1000
MIN_BOX_SIDE = 0.04  # m: the fallback box of a link with no children is this big


@dataclass(frozen=True)
class VisualPart:
    """One visual element: a mesh in its link's frame, with the colour the URDF gives it."""

    link: str
    origin: np.ndarray  # (4, 4) from the link's frame to the mesh's
    vertices: np.ndarray  # (n, 3) float32, already scaled
    faces: np.ndarray  # (m, 3) uint32
    rgba: tuple[float, float, float, float]
    fallback: bool = False  # a box standing in for a mesh that would not load


def resolve_mesh_path(filename: str, urdf: Path) -> Path | None:
    """The file a URDF mesh name refers to, or None when none exists.

    `package://NAME/rest` is looked up without a ROS install: `rest` and `NAME/rest`
    relative to the URDF's folder and each folder above it (pybullet_data, icub-models
    and most description packages lay their meshes out that way).
    """
    name = filename
    for scheme in ("package://", "file://"):
        if name.startswith(scheme):
            name = name[len(scheme) :]
            break
    if Path(name).is_absolute():
        return Path(name) if Path(name).is_file() else None
    parts = Path(name).parts
    candidates = [Path(*parts)]
    if filename.startswith("package://") and len(parts) > 1:
        candidates.append(Path(*parts[1:]))
    for folder in [urdf.parent, *urdf.parent.parents]:
        for relative in candidates:
            path = folder / relative
            if path.is_file():
                return path
    return None


def _rgba(
    visual: yourdfpy.Visual, materials: dict[str, yourdfpy.Material], mesh: trimesh.Trimesh
) -> tuple[float, float, float, float]:
    """The URDF's colour of a visual, else the mesh file's own (OBJ/DAE materials), else grey."""
    material = visual.material
    if material is not None and material.color is None and material.name in materials:
        material = materials[material.name]
    if material is not None and material.color is not None:
        return tuple(float(c) for c in material.color.rgba)
    own = getattr(getattr(mesh.visual, "material", None), "main_color", None)
    if own is None and mesh.visual.kind == "face":
        own = mesh.visual.main_color
    if own is not None:
        return tuple(float(c) / 255.0 for c in own)
    return DEFAULT_RGBA


def _primitive(geometry: yourdfpy.Geometry) -> trimesh.Trimesh | None:
    if geometry.box is not None:
        return trimesh.creation.box(extents=geometry.box.size)
    if geometry.cylinder is not None:
        return trimesh.creation.cylinder(
            radius=geometry.cylinder.radius, height=geometry.cylinder.length, sections=32
        )
    if geometry.sphere is not None:
        return trimesh.creation.icosphere(subdivisions=2, radius=geometry.sphere.radius)
    return None


def _load_mesh(path: Path, scale) -> trimesh.Trimesh:
    mesh = trimesh.load(str(path), force="mesh")
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise ValueError("no triangles in it")
    mesh.merge_vertices()  # OBJ files repeat a vertex per face corner: 2-3x smaller
    if len(mesh.faces) > MAX_FACES_PER_MESH:
        mesh = mesh.simplify_quadric_decimation(face_count=MAX_FACES_PER_MESH)
    if scale is not None:
        mesh.apply_scale(np.broadcast_to(np.asarray(scale, dtype=float), (3,)))
    return mesh


class RobotModel:
    """The visual parts of a catalogue robot and `link_poses(q)` in the world frame.

    The joint state holds only the controlled joints (catalogue order); every other
    joint sits at the catalogue's `fixed_joints` value (0 by default), and the whole
    robot stands at the catalogue's base pose.
    """

    def __init__(self, spec: RobotSpec) -> None:
        self.spec = spec
        try:
            self.urdf = yourdfpy.URDF.load(
                str(spec.urdf),
                load_meshes=False,
                build_scene_graph=False,
                build_collision_scene_graph=False,
                load_collision_meshes=False,
            )
        except Exception as exc:  # lxml, KeyError...: yourdfpy raises many kinds
            raise URDFError(f"robot {spec.name!r}: cannot read {spec.urdf}: {exc}") from None
        self.base = pose_matrix(spec.base_position, spec.base_orientation)
        self.failed_meshes: list[str] = []
        self.parts = self._parts()
        self.links = sorted({p.link for p in self.parts})
        try:
            self._kin = pin.buildModelFromUrdf(str(spec.urdf))
        except (RuntimeError, ValueError) as exc:
            raise URDFError(
                f"robot {spec.name!r}: pinocchio cannot load {spec.urdf}: {exc}"
            ) from None
        self._kin_data = self._kin.createData()
        # Every URDF link (pinocchio makes a frame of each), for the recordings' transforms.
        self.all_links = [link.name for link in self.urdf.robot.links]
        self._frames = {link: self._kin.getFrameId(link) for link in self.all_links}
        self._joints = {
            name: self._kin.joints[i] for i, name in enumerate(self._kin.names) if i > 0
        }
        self._fixed = {j: v for j, v in spec.fixed_joints.items() if j in self._joints}

    def _parts(self) -> list[VisualPart]:
        materials = {m.name: m for m in self.urdf.robot.materials}
        parts = []
        for link in self.urdf.robot.links:
            for visual in link.visuals:
                origin = visual.origin if visual.origin is not None else np.eye(4)
                mesh, fallback = self._visual_mesh(link.name, visual), False
                if mesh is None:
                    mesh, origin, fallback = self._link_box(link.name), np.eye(4), True
                parts.append(
                    VisualPart(
                        link=link.name,
                        origin=np.asarray(origin, dtype=float),
                        vertices=np.asarray(mesh.vertices, dtype=np.float32),
                        faces=np.asarray(mesh.faces, dtype=np.uint32),
                        rgba=DEFAULT_RGBA if fallback else _rgba(visual, materials, mesh),
                        fallback=fallback,
                    )
                )
        return parts

    def _visual_mesh(self, link: str, visual: yourdfpy.Visual) -> trimesh.Trimesh | None:
        geometry = visual.geometry
        primitive = _primitive(geometry)
        if primitive is not None or geometry.mesh is None:
            return primitive
        filename = geometry.mesh.filename
        path = resolve_mesh_path(filename, self.spec.urdf)
        try:
            if path is None:
                raise FileNotFoundError("file not found")
            return _load_mesh(path, geometry.mesh.scale)
        except Exception as exc:  # trimesh raises many kinds on a bad file
            self.failed_meshes.append(filename)
            log.warning(
                "robot %s: mesh %s of link %s cannot be loaded (%s); drawing a box instead",
                self.spec.name,
                filename,
                link,
                exc,
            )
            return None

    def _link_box(self, link: str) -> trimesh.Trimesh:
        """A box spanning the link's origin and its child joints' origins."""
        corners = [np.zeros(3)]
        for joint in self.urdf.robot.joints:
            if joint.parent == link and joint.origin is not None:
                corners.append(np.asarray(joint.origin)[:3, 3])
        corners = np.array(corners)
        lower, upper = corners.min(axis=0), corners.max(axis=0)
        extents = np.maximum(upper - lower, MIN_BOX_SIDE)
        box = trimesh.creation.box(extents=extents)
        box.apply_translation((lower + upper) / 2)
        return box

    def configuration(self, positions: dict[str, float]) -> dict[str, float]:
        """Every moving joint's value: given ones, else the catalogue's fixed value, else 0."""
        cfg = dict.fromkeys(self._joints, 0.0)
        cfg.update(self._fixed)
        cfg.update({j: float(v) for j, v in positions.items() if j in self._joints})
        return cfg

    def _q(self, cfg: dict[str, float]) -> np.ndarray:
        q = pin.neutral(self._kin)
        for name, value in cfg.items():
            joint = self._joints[name]
            if joint.nq == 1:
                q[joint.idx_q] = value
            elif joint.nq == 2:  # a continuous joint: (cos, sin) of its angle
                q[joint.idx_q : joint.idx_q + 2] = np.cos(value), np.sin(value)
        return q

    def link_poses(self, positions: dict[str, float]) -> dict[str, np.ndarray]:
        """World pose (4, 4) of every link that carries a visual part."""
        in_base = self.link_poses_in_base(positions, self.links)
        return {link: self.base @ pose for link, pose in in_base.items()}

    def link_poses_in_base(
        self, positions: dict[str, float], links: list[str] | None = None
    ) -> dict[str, np.ndarray]:
        """Pose (4, 4) in the robot's base frame of `links` (default: every URDF link)."""
        pin.framesForwardKinematics(
            self._kin, self._kin_data, self._q(self.configuration(positions))
        )
        frames = self._kin_data.oMf
        return {link: frames[self._frames[link]].homogeneous for link in links or self.all_links}

    def ee_position(self) -> np.ndarray:
        """World position of the end-effector link at the configuration last posed."""
        return (
            self.base[:3, :3] @ self._kin_data.oMf[self._frames[self.spec.ee_link]].translation
            + self.base[:3, 3]
        )

    def place_by_end_effector(self, measured: np.ndarray, tolerance: float = 2e-3) -> bool:
        """Move the base so the end effector lands where it was measured; True if it moved.

        A simulator may place a robot away from its catalogue base (side by side with
        others): the end-effector pose it publishes in the world, against our forward
        kinematics of the same joint state, says by how much. Call after `link_poses`
        with the joint state of the same instant.
        """
        error = np.asarray(measured, dtype=float) - self.ee_position()
        if np.linalg.norm(error) < tolerance:
            return False
        self.base = self.base.copy()
        self.base[:3, 3] += error
        return True
