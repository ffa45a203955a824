"""Per-call cost of the controller's pieces on each paper arm (no bus): FK + Jacobian,
`ik_step` and `ik_step_batch` (per robot, 100 robots), the model read-out, one whole
`Controller.step`, and the CPU time of one `step_batch` tick of 1, 10 and 100 robots sharing
a model. `attractor bench controller-step [--json PATH]`; best of 5 repeats.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import timeit


def per_call(fn, number: int = 2000, repeat: int = 5) -> float:
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number


def cpu_per_call(fn, number: int, repeat: int = 5) -> float:
    """CPU time, not wall: on a shared machine the wall clock counts the waits for a core."""
    return min(timeit.repeat(fn, number=number, repeat=repeat, timer=time.process_time)) / number


def step_batch_cpu_ms(spec, kinematics, policy, obs, robots: int) -> float:
    from shared.control import Controller, ControllerOptions, step_batch

    many = [Controller(spec, ControllerOptions(stuck_s=None), kinematics) for _ in range(robots)]
    for c in many:
        c.set_policy(policy)
    observations = [obs] * robots
    return cpu_per_call(lambda: step_batch(many, observations), max(2000 // robots, 20)) * 1e3


def measure(arm: str) -> dict[str, float]:
    # Imported here: registering the bench (every `attractor` start) stays light.
    import numpy as np

    from shared.bench.arms import ArmTask
    from shared.control import Controller, ControllerOptions, DSPolicy, Observation
    from shared.robots.ik import JointLimits, ik_step, ik_step_batch

    task = ArmTask.of(arm)
    model = task.learn()
    spec, kinematics = task.spec, task.kinematics
    q = task.starts(1)[0]
    x, J = kinematics.fk_jacobian(q)
    limits = JointLimits.of(spec)
    home = np.array(spec.home)
    v = np.array([0.05, -0.02, 0.03])
    policy = DSPolicy(model, "bench")
    controller = Controller(spec, ControllerOptions(stuck_s=None), kinematics)
    controller.set_policy(policy)
    obs = Observation(q=q, state_stamp_ns=1, target=task.frame)
    local = task.frame.to_local(x)[None]
    Js, vs, qs = np.stack([J] * 100), np.stack([v] * 100), np.stack([q] * 100)
    return {
        "dof": spec.dof,
        "K": model.n_components,
        "fk_jacobian_us": per_call(lambda: kinematics.fk_jacobian(q)) * 1e6,
        "ik_step_us": per_call(lambda: ik_step(J, v, q, home, limits, 0.02)) * 1e6,
        "ik_step_batch_100_per_robot_us": per_call(
            lambda: ik_step_batch(Js, vs, qs, home, limits, 0.02), 50
        )
        * 1e6
        / 100,
        "policy_one_point_us": per_call(lambda: policy.evaluate(local)) * 1e6,
        "controller_step_us": per_call(lambda: controller.step(obs)) * 1e6,
        **{
            f"step_batch_{n}_robots_cpu_ms": step_batch_cpu_ms(spec, kinematics, policy, obs, n)
            for n in (1, 10, 100)
        },
    }


def run(args: argparse.Namespace) -> int:
    from shared.cli.paths import write_json

    figures = {arm: measure(arm) for arm in ("katana", "hoap3", "icub")}
    json.dump(figures, sys.stdout, indent=1)
    print()
    if args.json:
        write_json(args.json, figures)
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "controller-step", help="per-call cost of the controller's pieces on each paper arm"
    )
    parser.add_argument("--json", help="write the figures as JSON")
    parser.set_defaults(handler=run)
