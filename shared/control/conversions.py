"""Bus messages to the controller's arrays and back (schemas only; no session here)."""

from __future__ import annotations

import numpy as np

from shared.bus.messages import (
    ControllerStatus,
    Header,
    JointState,
    JointVelocityCommand,
    ModelProvenance,
    TargetPose,
    TickStatistics,
)
from shared.control.controller import Controller, ControlOutput
from shared.control.frame import InvalidPoseError, TargetFrame


def joint_positions(state: JointState, names: tuple[str, ...]) -> tuple[np.ndarray | None, str]:
    """The positions of `names` in that order, or (None, why) when the state lacks one."""
    index = {name: i for i, name in enumerate(state.names)}
    missing = [n for n in names if n not in index]
    if missing:
        return None, f"no position for {', '.join(missing)}"
    return np.array([state.position[index[n]] for n in names], dtype=float), ""


def target_frame(pose: TargetPose) -> tuple[TargetFrame | None, str]:
    p, o = pose.pose.position, pose.pose.orientation
    try:
        return TargetFrame.from_pose(np.array([p.x, p.y, p.z]), np.array([o.x, o.y, o.z, o.w])), ""
    except InvalidPoseError as exc:
        return None, str(exc)


def command_message(
    header: Header,
    names: tuple[str, ...],
    out: ControlOutput,
    provenance: ModelProvenance | None = None,
    state_received_ns: int | None = None,
) -> JointVelocityCommand:
    return JointVelocityCommand(
        header=header,
        names=list(names),
        velocities=out.velocities.tolist(),
        state_stamp_ns=out.state_stamp_ns,
        state_received_ns=state_received_ns,
        model=out.model,
        provenance=provenance,
    )


def status_message(
    header: Header,
    controller: Controller,
    target: str,
    rate_hz: float | None,
    ticks: dict | None,
) -> ControllerStatus:
    last = controller.last
    return ControllerStatus(
        header=header,
        robot=controller.spec.name,
        state=controller.mode.value,
        model=controller.model_label,
        target=target,
        distance_to_target=last.distance if last else None,
        inside_region=last.inside if last else None,
        confident=last.confident if last else None,
        rate_hz=rate_hz,
        detail=controller.detail,
        since_ns=controller.since_ns,
        outside_policy=controller.policy.outside.value if controller.policy else None,
        invalid_inputs=controller.invalid_inputs,
        ticks=TickStatistics(**ticks) if ticks else None,
    )
