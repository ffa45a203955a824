"""The robot catalogue: each robot's URDF, controlled joints in order, limits, home posture.

Limits come from the URDF itself unless a robot overrides them (with the reason in
`source`), so the numbers live in one place.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from shared.robots import icub
from shared.robots.urdf_limits import URDFError, read_joints, read_links


class UnknownRobotError(ValueError):
    """A robot name that the catalogue does not hold; the message lists the known ones."""


@dataclass(frozen=True)
class JointSpec:
    name: str
    lower: float  # rad (m for prismatic)
    upper: float
    velocity: float  # rad/s
    effort: float  # N m


@dataclass(frozen=True)
class RobotSpec:
    name: str
    urdf: Path
    joints: tuple[JointSpec, ...]  # the controlled joints, in command order
    ee_link: str
    home: tuple[float, ...]  # one value per controlled joint
    base_position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    base_orientation: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)  # x, y, z, w
    fixed_joints: Mapping[str, float] = field(default_factory=dict)  # others held here (else 0)
    source: str = ""

    @property
    def dof(self) -> int:
        return len(self.joints)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints)


@dataclass(frozen=True)
class RobotEntry:
    """How to build a spec: the URDF path is found lazily (packages may be missing)."""

    urdf: Callable[[], Path]
    joints: tuple[str, ...]
    ee_link: str
    home: tuple[float, ...]
    source: str
    base_position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    base_orientation: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)
    fixed_joints: Mapping[str, float] = field(default_factory=dict)
    velocity_override: Mapping[str, float] = field(default_factory=dict)
    effort_override: Mapping[str, float] = field(default_factory=dict)


URDF_DIR = Path(__file__).parent / "urdf"  # our own URDFs, shipped as package data


def _bundled(name: str) -> Callable[[], Path]:
    return lambda: URDF_DIR / name


def _pybullet_data(relative: str) -> Callable[[], Path]:
    def find() -> Path:
        import pybullet_data  # only for the path: no simulation here

        return Path(pybullet_data.getDataPath()) / relative

    return find


CATALOGUE: dict[str, RobotEntry] = {
    # The paper's three arms.
    "icub": RobotEntry(
        urdf=icub.icub_urdf,  # writes the rewritten copy on first use
        joints=icub.ARM_JOINTS,
        ee_link=icub.EE_LINK,
        home=(-0.52, 0.52, 0.0, 0.79, 0.0, 0.0, 0.0),  # the iCub's home: -30, 30, 0, 45 deg
        # The root link (waist) at the standing height: soles on the plane. Its x axis
        # points backward, so a half turn about z makes the robot face +x.
        base_position=(0.0, 0.0, 0.6194),
        base_orientation=(0.0, 0.0, 1.0, 0.0),
        # The URDF's 50000 rad/s is a placeholder; jntVelMax of icub-models'
        # conf/gazebo_icub_right_arm_*.ini is 100 deg/s for every arm joint.
        velocity_override={j: 1.7453292519943295 for j in icub.ARM_JOINTS},
        # The URDF's 50000 N m efforts are placeholders too (no push could ever move the
        # arm in the simulator). The iCub team's figure for the arm joints is 12 N m, the
        # largest torque they let the arms apply in torque control (robotology/community
        # issue 186, 2017): the shoulder and the elbow get it. The wrists have no
        # published figure; their 1 N m is six times their largest gravity torque
        # (0.17 N m, pinocchio, no payload, 20000 random postures).
        effort_override={
            "r_shoulder_pitch": 12.0,
            "r_shoulder_roll": 12.0,
            "r_shoulder_yaw": 12.0,
            "r_elbow": 12.0,
            "r_wrist_prosup": 1.0,
            "r_wrist_pitch": 1.0,
            "r_wrist_yaw": 1.0,
        },
        source="icub-models 3.2.0 iCubGazeboV2_7/model.urdf (official), rewritten: mesh "
        "paths resolved, every joint but the 7 right-arm ones fixed (legs, torso, head at 0; "
        "left arm at -30, 30, 0, 45 deg); velocity limits 100 deg/s from its gazebo conf; "
        "efforts 12 N m at the shoulder and elbow (the iCub team's arm torque limit, "
        "robotology/community#186), 1 N m at the wrists (the URDF's are placeholders)",
    ),
    "katana": RobotEntry(
        urdf=_bundled("katana.urdf"),
        joints=(
            "katana_motor1_pan_joint",
            "katana_motor2_lift_joint",
            "katana_motor3_lift_joint",
            "katana_motor4_lift_joint",
            "katana_motor5_wrist_roll_joint",
        ),
        ee_link="katana_gripper_tool_frame",
        # Upper arm upright, forearm and wrist bent forward over the table (the tool 0.42 m
        # out, 0.49 m up): elbow up with the wrist (motor 4) on the positive side, the
        # branch the tasks are shown on. The controller's null-space term pulls toward
        # home, so a home on the other branch (the earlier wrist-back -1.3 rad) led the
        # arm from home into a joint-limit dead end 10 cm short of the katana_brick goal.
        home=(0.0, 1.57, -1.0, 0.5, 0.0),
        # The gripper (motor 6, two finger joints) is the paper's 6th DOF. It is held open,
        # not commanded: it does not move the tool point, so a Cartesian model of the
        # end effector has nothing to say about it (its Jacobian column is zero).
        fixed_joints={"katana_r_finger_joint": 0.3, "katana_l_finger_joint": 0.3},
        # The source's efforts (1.5, 0.6, 0.25, 0.1, 0.01 N m) are what its Gazebo
        # controller used, not the motors' torque: under gravity the arm collapses with
        # them in PyBullet. These are twice the largest gravity torque over the joint
        # ranges (0, 6.9, 2.8, 0.92, 0.01 N m, pinocchio, no payload), at least 0.5.
        effort_override={
            "katana_motor1_pan_joint": 8.0,
            "katana_motor2_lift_joint": 14.0,
            "katana_motor3_lift_joint": 6.0,
            "katana_motor4_lift_joint": 2.0,
            "katana_motor5_wrist_roll_joint": 0.5,
        },
        source="our URDF (shared/robots/urdf/katana.urdf) from uos/katana_driver "
        "katana_description/urdf/katana_300_6m180.urdf.xacro: origins, axes, limits, "
        "inertias; primitive geometry; 5 arm joints commanded, gripper held open; efforts "
        "raised to hold the arm against gravity",
    ),
    "hoap3": RobotEntry(
        urdf=_bundled("hoap3_arm.urdf"),
        joints=("r_shoulder_pitch", "r_shoulder_roll", "r_shoulder_yaw", "r_elbow"),
        ee_link="r_hand",
        home=(0.5, -0.3, 0.0, -1.0),
        base_position=(0.0, 0.0, 0.305),  # the waist above the soles
        source="our URDF (shared/robots/urdf/hoap3_arm.urdf) from the HOAP-3 manual's link "
        "lengths and joint ranges as quoted in public MATLAB models; velocity limits assumed "
        "(3 rad/s), inertias approximated (see the file)",
    ),
    # Arms shipped with PyBullet.
    "kuka_iiwa": RobotEntry(
        urdf=_pybullet_data("kuka_iiwa/model.urdf"),
        joints=tuple(f"lbr_iiwa_joint_{i}" for i in range(1, 8)),
        ee_link="lbr_iiwa_link_7",
        home=(0.0, 0.5, 0.0, -1.2, 0.0, 1.0, 0.0),
        # The URDF says 10 rad/s for every joint; KUKA's data sheet gives 85-135 deg/s.
        velocity_override={
            **{f"lbr_iiwa_joint_{i}": 1.48 for i in (1, 2)},
            **{f"lbr_iiwa_joint_{i}": 1.75 for i in (3, 4)},
            **{f"lbr_iiwa_joint_{i}": 2.27 for i in (5, 6)},
            "lbr_iiwa_joint_7": 2.36,
        },
        source="pybullet_data kuka_iiwa/model.urdf; velocity limits from the LBR iiwa 7 R800 "
        "data sheet (the URDF's 10 rad/s is not the arm's)",
    ),
    "panda": RobotEntry(
        urdf=_pybullet_data("franka_panda/panda.urdf"),
        joints=tuple(f"panda_joint{i}" for i in range(1, 8)),
        ee_link="panda_hand",
        home=(0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8),
        fixed_joints={"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.02},
        source="pybullet_data franka_panda/panda.urdf (Franka Emika); fingers held half open",
    ),
    "xarm6": RobotEntry(
        urdf=_pybullet_data("xarm/xarm6_robot.urdf"),
        joints=tuple(f"joint{i}" for i in range(1, 7)),
        ee_link="link6",
        home=(0.0, -0.3, -0.6, 0.0, 0.9, 0.0),
        source="pybullet_data xarm/xarm6_robot.urdf (UFACTORY xArm 6)",
    ),
}


def robot_names() -> list[str]:
    return sorted(CATALOGUE)


def get_robot(name: str) -> RobotSpec:
    """The robot's spec; `UnknownRobotError` names the known robots, `URDFError` a bad file."""
    entry = CATALOGUE.get(name)
    if entry is None:
        raise UnknownRobotError(f"unknown robot {name!r}; known robots: {', '.join(robot_names())}")
    return build_spec(name, entry)


def build_spec(name: str, entry: RobotEntry) -> RobotSpec:
    urdf = entry.urdf()
    if not urdf.is_file():
        raise URDFError(f"robot {name!r}: URDF {urdf} does not exist")
    in_file = read_joints(urdf)
    missing = [j for j in entry.joints if j not in in_file]
    if missing:
        raise URDFError(f"robot {name!r}: {urdf.name} has no joint {', '.join(missing)}")
    if entry.ee_link not in read_links(urdf):
        raise URDFError(f"robot {name!r}: {urdf.name} has no link {entry.ee_link!r}")
    if len(entry.home) != len(entry.joints):
        raise URDFError(
            f"robot {name!r}: home has {len(entry.home)} values for {len(entry.joints)} joints"
        )
    joints = tuple(
        JointSpec(
            name=j,
            lower=in_file[j].lower,
            upper=in_file[j].upper,
            velocity=entry.velocity_override.get(j, in_file[j].velocity),
            effort=entry.effort_override.get(j, in_file[j].effort),
        )
        for j in entry.joints
    )
    return RobotSpec(
        name=name,
        urdf=urdf,
        joints=joints,
        ee_link=entry.ee_link,
        home=entry.home,
        base_position=entry.base_position,
        base_orientation=entry.base_orientation,
        fixed_joints=dict(entry.fixed_joints),
        source=entry.source,
    )


def describe(spec: RobotSpec) -> dict:
    """The catalogue entry as plain data: what `attractor robots --json` writes."""
    return {
        "name": spec.name,
        "dof": spec.dof,
        "joints": [
            {
                "name": j.name,
                "lower": j.lower,
                "upper": j.upper,
                "velocity": j.velocity,
                "effort": j.effort,
            }
            for j in spec.joints
        ],
        "ee_link": spec.ee_link,
        "urdf": str(spec.urdf),
        "source": spec.source,
    }
