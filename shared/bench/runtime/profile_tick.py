"""Where one tick of N robots sharing a model goes: `step_batch` under pyinstrument.

`attractor bench profile-tick [--robots 100] [--ticks 50]`: the iCub's task model (the
one `attractor bench runtime` drives with, from the cache or fitted), N controllers at
postures along the demonstrations (all of them driving), then the call tree of `ticks`
ticks, with the wall and CPU time per tick (on a shared machine the two differ: the
process waits for a core).
"""

from __future__ import annotations

import argparse
import time


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "profile-tick", help="where one tick of N robots sharing a model goes (pyinstrument)"
    )
    parser.add_argument("--robots", type=int, default=100, help="controllers")
    parser.add_argument("--ticks", type=int, default=50, help="ticks profiled")
    parser.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from pyinstrument import Profiler

    from shared.bench.arms import ArmTask
    from shared.bench.runtime.task_model import task_model
    from shared.control import Controller, ControllerOptions, DSPolicy, Observation, step_batch
    from shared.ds import load_model
    from shared.robots.icub import cache_dir

    task = ArmTask.of("icub")
    policy = DSPolicy(load_model(task_model("icub", cache_dir())[0]), "bench")
    controllers = [
        Controller(task.spec, ControllerOptions(stuck_s=None), task.kinematics)
        for _ in range(args.robots)
    ]
    for c in controllers:
        c.set_policy(policy)
    paths = task.paths
    observations = [
        Observation(
            q=paths[i % len(paths)][len(paths[i % len(paths)]) // 3 + i % 5],
            state_stamp_ns=1,
            target=task.frame,
        )
        for i in range(args.robots)
    ]
    step_batch(controllers, observations)
    profiler = Profiler(interval=0.0005)
    wall, cpu = time.perf_counter(), time.process_time()
    profiler.start()
    for _ in range(args.ticks):
        outputs = step_batch(controllers, observations)
    profiler.stop()
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    modes = sorted({o.mode.value for o in outputs})
    print(
        f"{args.robots} robots: {wall / args.ticks * 1e3:.2f} ms wall, "
        f"{cpu / args.ticks * 1e3:.2f} ms CPU per tick; modes {modes}"
    )
    print(profiler.output_text(unicode=False, color=False))
    return 0
