"""`attractor teach | demos-from-log`: teach an arm in the simulator, extract demonstrations.

The logic lives in shared/robots (tasks, reach) and shared/teach (playing, extraction);
this module reads flags, checks the input before anything moves, and reports.
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
import tempfile
from pathlib import Path

log = logging.getLogger("shared.cli.commands.teach")

TASK = "shared.robots.tasks:Task"  # the owners of the flags' defaults
SCHEDULE = "shared.sim.schedule:StepSchedule"


def register(subparsers: argparse._SubParsersAction) -> None:
    from shared.bus.defaults import DEFAULT_TARGET
    from shared.cli.bus_options import add_bus_arguments
    from shared.cli.names import ROBOT
    from shared.cli.names import TASK as TASK_NAME  # TASK here: the defaults' owner
    from shared.cli.parser import Help
    from shared.cli.values import bus_name, integer, number, vector_of

    teach = subparsers.add_parser(
        "teach", help="drive a simulated arm along Cartesian paths and record it (MCAP)"
    )
    source = teach.add_mutually_exclusive_group(required=True)
    source.add_argument("--paths", help="CSV demo,t,x1,x2,x3: end-effector paths, world frame")
    source.add_argument(
        "--task",
        type=TASK_NAME,
        help="a built-in task's demonstrations (katana_brick, ...)",
    )
    teach.add_argument("--robot", type=ROBOT, help=Help("catalogue robot name", "the task's"))
    teach.add_argument("--out", required=True, help="recording to write (MCAP)")
    teach.add_argument("--target", type=bus_name, default=DEFAULT_TARGET, help="target frame name")
    teach.add_argument(
        "--target-position",
        type=vector_of(3),
        metavar="X,Y,Z",
        help=Help("X,Y,Z of the target (with --paths)", "the paths' mean end point"),
    )
    teach.add_argument(
        "--demos",
        type=integer(ge=1, le=1000),
        help=Help("with --task: how many demonstrations", "one per start"),
    )
    teach.add_argument(
        "--seed",
        type=integer(ge=0, le=2**32 - 1),
        help=Help("with --task: random_state", owner=f"{TASK}.demonstrations.seed"),
    )
    teach.add_argument(
        "--rate",
        type=integer(ge=1, le=240),
        help=Help("the simulator's state rate, Hz", owner=f"{SCHEDULE}.rate_hz"),
    )
    teach.add_argument(
        "--timeout",
        type=number(gt=0, le=3600),
        help=Help("seconds to wait for a state", owner="shared.teach.session:teach.timeout_s"),
    )
    teach.add_argument("--json", metavar="PATH", help="write what was taught as JSON")
    add_bus_arguments(teach)
    teach.set_defaults(handler=run_teach)

    extract = subparsers.add_parser(
        "demos-from-log", help="demonstrations (CSV for `attractor fit`) from a recording"
    )
    extract.add_argument("log", help="recording (MCAP) made by `attractor teach`")
    extract.add_argument(
        "--robot", type=ROBOT, required=True, help="robot whose end effector to take"
    )
    extract.add_argument(
        "--target-frame", type=bus_name, default=DEFAULT_TARGET, help="target name"
    )
    extract.add_argument("--out", required=True, help="demonstrations CSV to write")
    extract.set_defaults(handler=run_demos_from_log)


def _fail(message: str) -> int:
    print(f"error: {message}", file=sys.stderr)
    return 2


def run_teach(args: argparse.Namespace) -> int:
    import numpy as np

    from shared.cli.bus_options import settings_from_args, setup_logging
    from shared.cli.parser import given
    from shared.cli.paths import check_files
    from shared.robots import Kinematics, get_robot
    from shared.robots.demo_paths import PathNoise
    from shared.robots.reach import joint_path, joint_speeds
    from shared.robots.tasks import get_task
    from shared.sim.schedule import StepSchedule
    from shared.teach.paths import load_paths, resample
    from shared.teach.session import TeachTarget

    setup_logging(args.log_level)
    # Files first, before any work: an output never destroys an input or another output.
    check_files({"--paths": args.paths}, {"--out": args.out, "--json": args.json})
    settings = settings_from_args(args)
    dt = 1.0 / (args.rate if args.rate is not None else StepSchedule().rate_hz)
    try:
        if args.task:
            task = get_task(args.task)
            if args.robot and args.robot != task.robot:
                return _fail(f"task {task.name!r} is for robot {task.robot!r}, not {args.robot!r}")
            robot = task.robot
            # No per-sample noise: an arm cannot follow white noise (it models a sensor);
            # the recording adds the simulated arm's own small tracking error instead.
            demos = task.demonstrations(
                n_demos=args.demos, dt=dt, noise=PathNoise(sample=0.0), **given(seed=args.seed)
            )
            target = TeachTarget(args.target, task.target_position, task.target_orientation)
        else:
            if not args.robot:
                return _fail("--paths needs --robot")
            robot = args.robot
            demos = load_paths(args.paths)
            position = args.target_position or np.mean([d.x[-1] for d in demos], axis=0)
            target = TeachTarget(args.target, tuple(float(v) for v in position))
        spec = get_robot(robot)
        kinematics = Kinematics(spec)
        if args.paths:  # the file's own samples first, so an error names the file's sample
            for d in demos:
                joint_path(kinematics, d.x, label=d.label, t=d.t - d.t[0])
        paths = [(int(d.label), *resample(d, dt)) for d in demos]
        joint_paths = []
        limits = np.array([j.velocity for j in spec.joints])
        for label, t, x in paths:
            Q = joint_path(kinematics, x, label=label, t=t)
            ratio = joint_speeds(Q, t) / limits
            j = int(np.argmax(ratio))
            if ratio[j] > 1.0:
                return _fail(
                    f"{robot}: demonstration {label} needs {ratio[j] * limits[j]:.2f} rad/s at "
                    f"{spec.joints[j].name} (limit {limits[j]:.2f}); give it more time"
                )
            joint_paths.append(Q)
    except ValueError as error:  # unknown robot/task, bad CSV, unreachable path, bad URDF
        return _fail(str(error))
    return _teach_on_bus(args, spec, paths, joint_paths, target, settings, dt)


def _teach_on_bus(args, spec, paths, joint_paths, target, settings, dt) -> int:
    from dataclasses import asdict

    from shared.bus.lifecycle import ServiceContext, run_service
    from shared.bus.recorder import Recorder
    from shared.cli.parser import given
    from shared.cli.paths import write_json
    from shared.files import plain_mode
    from shared.teach.session import TeachError, teach

    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    # Written beside the destination and moved over it when complete: an existing
    # recording is only ever replaced by a whole one.
    handle, partial = tempfile.mkstemp(prefix=out.name + ".", suffix=".partial", dir=out.parent)
    os.close(handle)
    result: dict = {}

    def body(ctx: ServiceContext) -> None:
        keys = ctx.bus.keys
        topics = [
            keys.key(f"robots/{spec.name}/**"),
            keys.target_pose(target.name),
            keys.demo_marker(spec.name),
            keys.sim_clock(),
        ]
        recorder = Recorder(ctx.bus, partial, topics=topics)
        recorder.start()
        try:
            result["taught"] = teach(
                ctx.bus,
                spec,
                paths,
                joint_paths,
                target,
                ctx.stop,
                dt=dt,
                **given(timeout_s=args.timeout),
            )
        except TeachError as error:
            result["error"] = str(error)
        finally:
            ctx.stop.wait(0.5)  # the last messages reach the recorder
            result["stats"] = recorder.stop()

    code = run_service("teach", body, settings)
    taught = result.get("taught", [])
    if 0 < len(taught) < len(paths):  # stopped (SIGTERM): keep what was taught, aside
        print(
            f"error: stopped after {len(taught)} of {len(paths)} demonstrations; the partial "
            f"recording is {partial} ({out} is untouched)",
            file=sys.stderr,
        )
        return 1
    if code != 0 or "error" in result or not taught:
        Path(partial).unlink(missing_ok=True)
        if "error" in result:
            print(f"error: {result['error']}", file=sys.stderr)
        return code or 1
    os.chmod(partial, plain_mode())  # mkstemp makes 0600; a plain write would not
    Path(partial).replace(out)
    for demo in taught:
        print(
            f"demonstration {demo.label}: {demo.samples} samples, largest distance from the "
            f"path {demo.max_error_m * 1000:.3f} mm"
        )
    print(f"recorded {result['stats'].written} messages to {out}")
    if args.json:
        summary = {
            "robot": spec.name,
            "target": asdict(target),
            "out": str(out),
            "demonstrations": [asdict(d) for d in taught],
        }
        write_json(args.json, summary)
    return 0


def run_demos_from_log(args: argparse.Namespace) -> int:
    from shared.cli.paths import check_files, check_recording
    from shared.ds.demos import save_demos
    from shared.teach.extract import RecordingError, demos_from_log

    check_files({"LOG": args.log}, {"--out": args.out})
    check_recording("LOG", args.log)

    try:
        demos = demos_from_log(args.log, args.robot, args.target_frame)
    except RecordingError as error:
        return _fail(str(error))
    save_demos(args.out, demos, velocities=False)
    print(
        f"{len(demos)} demonstrations of {args.robot} in the frame of {args.target_frame!r}"
        f" written to {args.out}"
    )
    return 0
