"""One tick of the 50 Hz loop for one robot, piece by piece, beside the usual alternatives.

The pieces, in the order the controller runs them: decode the joint state (JSON to the
typed message, then the catalogue's joint order), forward kinematics and the Jacobian
(pinocchio), the frame transform into the target's frame, the read-out (GMR with region
C, confidence and the stall check), the IK solve (`ik_step`), then encode and publish the
command (on a real Zenoh session when one is given). Beside them: the `gmr` package's
prediction of the same model at the same point, and `np.linalg.pinv(J) @ v` (the IK a
user writes first, without limits or damping). Seconds per call, median and spread.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from shared.bench.spread import time_call

ARM = "icub"  # the paper's 7-DOF arm (icub_pingpong)


def measure(
    model_path: Path, repeats: int, inner: int = 300, bus=None, arm: str = ARM
) -> dict[str, dict]:
    from gmr import GMM

    from shared.bench.arms import ArmTask
    from shared.bus.messages import Header, JointState
    from shared.control import Controller, ControllerOptions, DSPolicy, Observation
    from shared.control.conversions import command_message, joint_positions
    from shared.ds import load_model
    from shared.robots.ik import JointLimits, ik_step

    task = ArmTask.of(arm)
    model = load_model(model_path)
    spec, kinematics, frame = task.spec, task.kinematics, task.frame
    q = task.paths[0][len(task.paths[0]) // 3]  # a third of the way along a demonstration
    policy = DSPolicy(model, "bench")
    controller = Controller(spec, ControllerOptions(stuck_s=None), kinematics)
    controller.set_policy(policy)
    observation = Observation(q=q, state_stamp_ns=1, target=frame)
    payload = (
        JointState(header=Header(stamp_ns=1), names=list(spec.joint_names), position=q.tolist())
        .model_dump_json()
        .encode()
    )
    x, J = kinematics.fk_jacobian(q)
    local = frame.to_local(x)
    v_world = frame.velocity_to_world(policy.evaluate(local[None]).velocity[0])
    limits, home = JointLimits.of(spec), np.array(spec.home)
    out = controller.step(observation)
    reference = GMM(len(model.weights_), model.weights_, model.means_, model.covariances_)
    d = model.dim

    def decode():
        joint_positions(JointState.model_validate_json(payload), spec.joint_names)

    pieces: dict[str, tuple[str, object]] = {
        "state decode": ("", decode),
        "FK + Jacobian": ("", lambda: kinematics.fk_jacobian(q)),
        "frame transform": ("", lambda: frame.to_local(x)),
        "GMR read-out (region, confidence, stall)": ("", lambda: policy.evaluate(local[None])),
        "GMR alone": ("gmr 2.0 GMM.predict", lambda: model.dynamics_.velocity(local)),
        "IK solve (ik_step)": (
            "np.linalg.pinv(J) @ v",
            lambda: ik_step(J, v_world, q, home, limits, 0.02),
        ),
        "whole Controller.step": ("", lambda: controller.step(observation)),
    }
    baselines = {
        "gmr 2.0 GMM.predict": lambda: reference.predict(np.arange(d), local[None]),
        "np.linalg.pinv(J) @ v": lambda: np.linalg.pinv(J) @ v_world,
    }
    if bus is not None:
        publisher = bus.publisher(bus.keys.command("bench_tick_cost"))
        pieces["encode + publish"] = (
            "",
            lambda: publisher.put(command_message(publisher.header(), spec.joint_names, out)),
        )
    result: dict[str, dict] = {"arm": {"name": arm, "dof": spec.dof, "K": model.n_components}}
    for name, (baseline, fn) in pieces.items():
        row = {"ours_s": time_call(fn, repeats, inner).as_dict()}
        if baseline:
            row["baseline"] = baseline
            row["baseline_s"] = time_call(baselines[baseline], repeats, inner // 10).as_dict()
            row["ratio"] = row["baseline_s"]["median"] / row["ours_s"]["median"]
        result[name] = row
    total = [result[k]["ours_s"]["median"] for k in ("state decode", "whole Controller.step")]
    if bus is not None:
        total.append(result["encode + publish"]["ours_s"]["median"])
    result["one tick (decode + step + publish)"] = {"ours_s": {"median": sum(total)}}
    return result


def lines(result: dict[str, dict]) -> list[str]:
    """The table rows of `measure`'s result."""
    from shared.bench.report import fmt

    out = []
    for name, row in result.items():
        if name == "arm":
            continue
        ours = row["ours_s"]
        spread = (
            f"[{fmt(ours['low'])} .. {fmt(ours['high'])}]" if "low" in ours else "(sum of medians)"
        )
        text = f"  {name:42s} {fmt(ours['median']):>9s} {spread:24s}"
        if "baseline" in row:
            text += (
                f" {row['baseline']:24s} {fmt(row['baseline_s']['median']):>9s}"
                f" {row['ratio']:6.1f}x"
            )
        out.append(text)
    return out
