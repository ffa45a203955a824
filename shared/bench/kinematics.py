"""`attractor bench kinematics`: FK + position Jacobian per catalogue robot, ours (pinocchio)
against PyBullet's `calculateJacobian` on a kinematics-only DIRECT client.

PyBullet computes from the body's current state, so its baseline includes what a
controller would have to do with it: `resetJointState` for every controlled joint, then
`getLinkState(computeForwardKinematics=True)` for the position and `calculateJacobian`.
Both sides cycle through the same random postures within the joint limits.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np

from shared.bench.provenance import code_version
from shared.bench.report import fmt as _fmt
from shared.cli.parser import Help
from shared.files import write_json

BUDGET_7DOF_S = 50e-6  # FK + Jacobian, 7 DOF (issue 9)


@dataclass
class KinematicsRow:
    robot: str
    dof: int
    fk_jacobian_s: float  # ours: position and Jacobian in one call
    fk_s: float  # ours: position only
    pybullet_s: float  # reset + getLinkState + calculateJacobian
    pybullet_jacobian_only_s: float  # calculateJacobian alone, state already set

    @property
    def ratio(self) -> float:
        return self.pybullet_s / self.fk_jacobian_s

    def line(self) -> str:
        verdict = ""
        if self.dof == 7:
            verdict = "ok" if self.fk_jacobian_s <= BUDGET_7DOF_S else "MISS"
        return (
            f"{self.robot:10s} {self.dof:3d}  {_fmt(self.fk_jacobian_s):>9s} {_fmt(self.fk_s):>9s}"
            f"  {_fmt(self.pybullet_s):>9s} {_fmt(self.pybullet_jacobian_only_s):>9s}"
            f"  {self.ratio:6.1f}x  {verdict}"
        )


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "kinematics", help="FK + Jacobian per robot: pinocchio against PyBullet"
    )
    parser.add_argument("--quick", action="store_true", help="fewer postures and repeats")
    parser.add_argument("--robots", help=Help("comma-separated robot names", "all"))
    parser.add_argument("--json", metavar="PATH", help="write the results as JSON")
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from shared.robots import robot_names

    names = args.robots.split(",") if args.robots else robot_names()
    unknown = sorted(set(names) - set(robot_names()))
    if unknown:
        print(
            f"error: unknown robot {', '.join(unknown)}; known robots: {', '.join(robot_names())}",
            file=sys.stderr,
        )
        return 2
    postures, repeats = (200, 3) if args.quick else (1000, 7)
    version = code_version()
    rows = [kinematics_row(name, postures, repeats) for name in names]
    print(
        f"{'robot':10s} {'dof':>3s}  {'FK+J ours':>9s} {'FK ours':>9s}  {'PyBullet':>9s}"
        f" {'J only':>9s}  {'ratio':>7s}  (budget 7 DOF: {_fmt(BUDGET_7DOF_S)})"
    )
    for row in rows:
        print(row.line())
    if args.json:
        out = {
            "version": version,
            "postures": postures,
            "repeats": repeats,
            "budget_7dof_s": BUDGET_7DOF_S,
            "rows": [{**asdict(row), "ratio": row.ratio} for row in rows],
        }
        write_json(args.json, out)
    return 0


def kinematics_row(name: str, postures: int, repeats: int) -> KinematicsRow:
    import pybullet as p

    from shared.robots import Kinematics, get_robot
    from shared.sim.pybullet_body import loaded

    spec = get_robot(name)
    kinematics = Kinematics(spec)
    rng = np.random.default_rng(0)
    lower = np.array([j.lower for j in spec.joints])
    upper = np.array([j.upper for j in spec.joints])
    Q = rng.uniform(lower, upper, size=(postures, spec.dof))

    with loaded(spec) as robot:
        client, body = robot.client, robot.body
        index = {name: info[0] for name, info in robot.infos.items()}
        ee = robot.links[spec.ee_link]
        infos = list(robot.infos.values())
        joints = [index[j] for j in spec.joint_names]
        movable = [info[0] for info in infos if info[2] != p.JOINT_FIXED]
        for joint_name, value in spec.fixed_joints.items():
            p.resetJointState(body, index[joint_name], value, physicsClientId=client)
        held = {j: p.getJointState(body, j, physicsClientId=client)[0] for j in movable}
        zeros = [0.0] * len(movable)

        def pybullet(q: np.ndarray) -> None:
            for j, value in zip(joints, q, strict=True):
                p.resetJointState(body, j, value, physicsClientId=client)
            held.update(zip(joints, q, strict=True))
            p.getLinkState(body, ee, computeForwardKinematics=True, physicsClientId=client)
            p.calculateJacobian(
                body, ee, [0, 0, 0], [held[j] for j in movable], zeros, zeros,
                physicsClientId=client,
            )  # fmt: skip

        q_all = [held[j] for j in movable]

        def pybullet_jacobian_only(_q: np.ndarray) -> None:
            p.calculateJacobian(body, ee, [0, 0, 0], q_all, zeros, zeros, physicsClientId=client)

        pybullet_s = _per_call(pybullet, Q, repeats)
        jacobian_only_s = _per_call(pybullet_jacobian_only, Q, repeats)
    return KinematicsRow(
        robot=name,
        dof=spec.dof,
        fk_jacobian_s=_per_call(kinematics.fk_jacobian, Q, repeats),
        fk_s=_per_call(kinematics.fk, Q, repeats),
        pybullet_s=pybullet_s,
        pybullet_jacobian_only_s=jacobian_only_s,
    )


def _per_call(fn: Callable[[np.ndarray], object], Q: np.ndarray, repeats: int) -> float:
    """Median over repeats of the mean time per call, cycling through the postures."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        for q in Q:
            fn(q)
        times.append((time.perf_counter() - start) / len(Q))
    return float(np.median(times))
