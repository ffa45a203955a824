"""The iCub's right arm: a copy of the official URDF that PyBullet and pinocchio both load.

The `icub-models` package ships `iCubGazeboV2_7/model.urdf` with `package://iCub/...` mesh
URIs, which PyBullet cannot resolve. We write a copy (once, into a cache directory) in
which every mesh URI is an absolute path and every joint but the seven of the right arm
is `fixed`, with its neutral angle folded into the joint origin: torso, legs, head and
left arm then cannot move in the simulator, and both loaders see the same 7-DOF body.
The copy's name carries a hash of the source file and of the pose, so a stale copy is
never reused.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from shared.robots.urdf_limits import URDFError

MODEL = "iCubGazeboV2_7"
ARM_JOINTS = (
    "r_shoulder_pitch",
    "r_shoulder_roll",
    "r_shoulder_yaw",
    "r_elbow",
    "r_wrist_prosup",
    "r_wrist_pitch",
    "r_wrist_yaw",
)
# The left arm at the iCub's usual home posture (-30, 30, 0, 45 degrees: away from the
# body); every other joint (torso, legs, head, left wrist) at 0, standing upright.
NEUTRAL = {
    "l_shoulder_pitch": np.deg2rad(-30.0),
    "l_shoulder_roll": np.deg2rad(30.0),
    "l_elbow": np.deg2rad(45.0),
}
EE_LINK = "r_hand_dh_frame"  # the palm frame of the iCub's own Cartesian controller
GENERATOR_VERSION = "2"  # bump when the rewrite below changes
# A frame-only link (no inertial) gets 1 kg and unit inertia in PyBullet: far heavier than
# the arm. Leaf frames (skin patches, IMUs, FT frames) are dropped; the others get this.
FRAME_MASS = 1e-4  # kg
FRAME_INERTIA = 1e-9  # kg m^2


def cache_dir() -> Path:
    """ATTRACTOR_CACHE_DIR, else $XDG_CACHE_HOME/attractor, else ~/.cache/attractor."""
    explicit = os.environ.get("ATTRACTOR_CACHE_DIR")
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "attractor"


def source_urdf() -> Path:
    try:
        import icub_models
    except ImportError:
        raise URDFError(
            "robot 'icub' needs the icub-models package (pip install icub-models)"
        ) from None
    return Path(icub_models.get_model_file(MODEL))


def icub_urdf() -> Path:
    """The path of the rewritten URDF, writing it on first use."""
    source = source_urdf()
    if not source.is_file():
        raise URDFError(f"robot 'icub': {source} does not exist")
    text = source.read_bytes()
    digest = hashlib.sha256(
        text + repr(sorted(NEUTRAL.items())).encode() + GENERATOR_VERSION.encode()
    ).hexdigest()[:12]
    target = cache_dir() / "robots" / f"icub_{MODEL}_right_arm_{digest}.urdf"
    if target.is_file():
        return target
    package_root = source.parents[2]  # .../share/iCub: what package://iCub/ names
    rewritten = rewrite(text, package_root, ARM_JOINTS, NEUTRAL, keep={EE_LINK})
    target.parent.mkdir(parents=True, exist_ok=True)
    # Atomic: a simulator and a controller starting together may both write it.
    with tempfile.NamedTemporaryFile("wb", dir=target.parent, delete=False) as handle:
        handle.write(rewritten)
    Path(handle.name).replace(target)
    return target


def rewrite(
    text: bytes,
    package_root: Path,
    movable: tuple[str, ...],
    neutral: dict[str, float],
    keep: set[str],
) -> bytes:
    """The URDF with absolute mesh paths, every joint not in `movable` fixed at `neutral`,
    empty leaf links dropped (except those in `keep`), and remaining frames given a mass."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise URDFError(f"robot 'icub': cannot parse the URDF ({exc})") from None
    for mesh in root.iter("mesh"):
        name = mesh.get("filename", "")
        if name.startswith("package://iCub/"):
            mesh.set("filename", str(package_root / name[len("package://iCub/") :]))
    for gazebo in root.findall("gazebo"):  # simulator plugins: not robot structure
        root.remove(gazebo)
    for joint in root.iter("joint"):
        if joint.get("type") in ("fixed", None) or joint.get("name") in movable:
            continue
        _freeze(joint, neutral.get(joint.get("name", ""), 0.0))
    _drop_empty_leaves(root, keep)
    for link in root.iter("link"):
        if link.find("inertial") is None:
            _add_frame_inertial(link)
    return ET.tostring(root, encoding="utf-8", xml_declaration=True)


def _freeze(joint: ET.Element, angle: float) -> None:
    """Make a revolute joint fixed at `angle`: origin <- origin * Rot(axis, angle)."""
    if joint.get("type") not in ("revolute", "continuous"):
        raise URDFError(
            f"robot 'icub': cannot freeze {joint.get('type')} joint {joint.get('name')}"
        )
    origin = joint.find("origin")
    if origin is None:
        origin = ET.SubElement(joint, "origin")
    axis_element = joint.find("axis")
    axis = np.array(
        [
            float(v)
            for v in (
                axis_element.get("xyz", "1 0 0") if axis_element is not None else "1 0 0"
            ).split()
        ]
    )
    rpy = [float(v) for v in origin.get("rpy", "0 0 0").split()]
    rotation = Rotation.from_euler("xyz", rpy) * Rotation.from_rotvec(
        axis / np.linalg.norm(axis) * angle
    )
    origin.set("rpy", " ".join(repr(float(v)) for v in rotation.as_euler("xyz")))
    for child in list(joint):
        if child.tag in ("axis", "limit", "dynamics", "safety_controller"):
            joint.remove(child)
    joint.set("type", "fixed")


def _is_empty(link: ET.Element) -> bool:
    return all(link.find(tag) is None for tag in ("inertial", "visual", "collision"))


def _drop_empty_leaves(root: ET.Element, keep: set[str]) -> None:
    parents = {j.find("parent").get("link") for j in root.iter("joint")}
    empty = {
        link.get("name")
        for link in root.findall("link")
        if _is_empty(link) and link.get("name") not in parents and link.get("name") not in keep
    }
    for link in root.findall("link"):
        if link.get("name") in empty:
            root.remove(link)
    for joint in root.findall("joint"):
        if joint.find("child").get("link") in empty:
            root.remove(joint)


def _add_frame_inertial(link: ET.Element) -> None:
    inertial = ET.SubElement(link, "inertial")
    ET.SubElement(inertial, "origin", xyz="0 0 0", rpy="0 0 0")
    ET.SubElement(inertial, "mass", value=repr(FRAME_MASS))
    i = repr(FRAME_INERTIA)
    ET.SubElement(inertial, "inertia", ixx=i, ixy="0", ixz="0", iyy=i, iyz="0", izz=i)
