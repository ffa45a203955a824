"""Joint limits read from a URDF, so that the catalogue never copies numbers from it."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path


class URDFError(ValueError):
    """A URDF that cannot be read, or lacks a joint or link the catalogue names."""


@dataclass(frozen=True)
class URDFJoint:
    name: str
    kind: str
    lower: float
    upper: float
    velocity: float
    effort: float


def read_joints(urdf: Path) -> dict[str, URDFJoint]:
    """Every joint of the URDF by name, with its <limit> (zeros where it has none)."""
    try:
        root = ET.parse(urdf).getroot()
    except (OSError, ET.ParseError) as exc:
        raise URDFError(f"{urdf}: cannot read the URDF ({exc})") from None
    joints = {}
    # Direct children only: <transmission> elements hold <joint name=...> too (xarm6).
    for joint in root.findall("joint"):
        limit = joint.find("limit")
        attrs = limit.attrib if limit is not None else {}
        joints[joint.get("name", "")] = URDFJoint(
            name=joint.get("name", ""),
            kind=joint.get("type", ""),
            lower=float(attrs.get("lower", 0.0)),
            upper=float(attrs.get("upper", 0.0)),
            velocity=float(attrs.get("velocity", 0.0)),
            effort=float(attrs.get("effort", 0.0)),
        )
    return joints


def read_links(urdf: Path) -> set[str]:
    try:
        root = ET.parse(urdf).getroot()
    except (OSError, ET.ParseError) as exc:
        raise URDFError(f"{urdf}: cannot read the URDF ({exc})") from None
    return {link.get("name", "") for link in root.findall("link")}
