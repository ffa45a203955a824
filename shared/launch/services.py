"""The one list of services the launcher starts, in start order, with their flags."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

from shared.bus.defaults import (
    DEFAULT_HUB,
    DEFAULT_TARGET,
    DEFAULT_TRAINER_HOST,
    DEFAULT_TRAINER_PORT,
)


@dataclass(frozen=True)
class ServiceSpec:
    """One service: `attractor <command> <args...>`, alive as `alive_as` on the bus.

    Services of one `stage` start together; a stage starts once the one before is alive.
    `reuse`: an instance already alive on the bus will do (else this one starts anyway).
    """

    command: str
    args: tuple[str, ...] = ()
    stage: int = 2
    ready_timeout_s: float = 60.0
    alive_as: str = ""
    reuse: bool = True

    @property
    def name(self) -> str:
        return self.alive_as or self.command


def default_task(robot: str) -> str | None:
    """The paper's task of this robot, if it has one (katana_brick, hoap3_box, ...)."""
    from shared.robots.tasks import TASKS

    return next((name for name, task in sorted(TASKS.items()) if task.robot == robot), None)


@dataclass(frozen=True)
class StackOptions:
    """What `attractor up` and `attractor demo` choose about the stack."""

    robot: str = "katana"
    task: str | None = None
    scenario: str = "shifts"
    target: str = DEFAULT_TARGET
    record: Path | None = None
    hub: str = DEFAULT_HUB
    trainer_host: str = DEFAULT_TRAINER_HOST
    trainer_port: int = DEFAULT_TRAINER_PORT
    data_dir: Path = Path("data/trainer")
    lockstep: bool = False
    viewer: bool = True

    @property
    def task_name(self) -> str | None:
        return self.task or default_task(self.robot)

    @property
    def model_name(self) -> str:
        """The model the controller follows (`NAME@production`): the task's name."""
        return self.task_name or self.robot

    @property
    def trainer_url(self) -> str:
        return f"http://{self.trainer_host}:{self.trainer_port}"


def service_names() -> list[str]:
    """The services a stack runs (what `attractor up --without` may leave out)."""
    return [spec.name for spec in stack_services(StackOptions())]


def alive_names() -> list[str]:
    """Every name a service declares itself alive under (`attractor alive SERVICE`): the
    stack's, and the commands that join the bus as services of their own."""
    return [*service_names(), "replay", "teach", "bench-loadgen", "bench-sink"]


def hub_spec(options: StackOptions) -> ServiceSpec:
    return ServiceSpec("bus", ("--listen", options.hub), stage=0, ready_timeout_s=20.0)


def recorder_spec(options: StackOptions, *, reuse: bool = True) -> ServiceSpec:
    # First after the hub, so that it misses nothing the others publish.
    record = ("--out", str(options.record)) if options.record else ()
    return ServiceSpec("recorder", record, stage=1, reuse=reuse)


def restart_spec(spec: ServiceSpec) -> ServiceSpec:
    """The spec a dead service is started again with: the recorder writes a new file
    beside the first (`run-2.mcap`, the first such name not taken), keeping what the dead
    one wrote. (Without --out it names a new file by the time anyway.)"""
    args = list(spec.args)
    if spec.command == "recorder" and "--out" in args:
        i = args.index("--out") + 1
        first, n = Path(args[i]), 2
        while (out := first.with_name(f"{first.stem}-{n}{first.suffix}")).exists():
            n += 1
        args[i] = str(out)
    return replace(spec, args=tuple(args))


def tracker_spec(options: StackOptions, *scenario: str) -> ServiceSpec:
    scenario = scenario or ("--scenario", options.scenario)
    return ServiceSpec("tracker", (*scenario, "--target", options.target))


def stack_services(options: StackOptions) -> list[ServiceSpec]:
    """Every service of the stack, hub first, in stages."""
    o = options
    task = ("--task", o.task_name) if o.task_name else ()
    lockstep = ("--lockstep",) if o.lockstep else ()
    specs = [
        hub_spec(o),
        recorder_spec(o),
        ServiceSpec(
            "trainer",
            (
                "--host",
                o.trainer_host,
                "--port",
                str(o.trainer_port),
                "--data-dir",
                str(o.data_dir),
            ),
        ),
        ServiceSpec("simulator", ("--robot", o.robot, *task, *lockstep)),
        tracker_spec(o),
        ServiceSpec(
            "controller",
            ("--robot", o.robot, "--model", f"{o.model_name}@production", "--target", o.target)
            + ("--wait-for-model", *lockstep),
        ),
    ]
    if o.viewer:
        specs.append(ServiceSpec("viewer"))
    return specs
