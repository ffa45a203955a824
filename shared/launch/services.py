"""The one list of services the launcher starts, in start order, with their flags."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from shared.bus.defaults import DEFAULT_HUB


@dataclass(frozen=True)
class ServiceSpec:
    """One service: `attractor <command> <args...>`, alive as `alive_as` on the bus."""

    command: str
    args: tuple[str, ...] = ()
    ready_timeout_s: float = 30.0
    alive_as: str = ""

    @property
    def name(self) -> str:
        return self.alive_as or self.command


@dataclass(frozen=True)
class StackOptions:
    """What `attractor up` and `attractor demo` choose about the stack."""

    robot: str = "katana"
    task: str | None = None
    scenario: str = "static"
    target: str = "target"
    record: Path | None = None
    hub: str = DEFAULT_HUB
    trainer_host: str = "127.0.0.1"
    trainer_port: int = 8000
    data_dir: Path = Path("data/trainer")
    lockstep: bool = False
    model: str = ""
    viewer: bool = True

    @property
    def model_name(self) -> str:
        return self.model or f"{self.robot}-{self.task or 'default'}"

    @property
    def trainer_url(self) -> str:
        return f"http://{self.trainer_host}:{self.trainer_port}"


def stack_services(options: StackOptions) -> list[ServiceSpec]:
    """Every service of the stack, hub first; the order is the start order."""
    o = options
    task = ("--task", o.task) if o.task else ()
    lockstep = ("--lockstep",) if o.lockstep else ()
    record = ("--out", str(o.record)) if o.record else ()
    specs = [
        ServiceSpec("bus", ("--listen", o.hub), ready_timeout_s=20.0),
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
        ServiceSpec("recorder", record),
        ServiceSpec("simulator", ("--robot", o.robot, *task, *lockstep), ready_timeout_s=60.0),
        ServiceSpec("tracker", ("--scenario", o.scenario, "--target", o.target)),
        ServiceSpec(
            "controller",
            ("--robot", o.robot, "--model", f"{o.model_name}@production", "--target", o.target)
            + lockstep,
        ),
    ]
    if o.viewer:
        specs.append(ServiceSpec("viewer", ready_timeout_s=60.0))
    return specs
