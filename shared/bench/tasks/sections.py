"""The sections of `attractor bench tasks`, in the order they run on each task's stack.

Each is a module with `run(ctx: shared.bench.tasks.context.TaskContext, quick: bool) -> dict`.
A task section's dict is merged into that task's JSON entry; a `top_level` section's
dict is the bench result's entry of its `name` (e.g. `dmp`, `system5_katana`), run only
on the tasks it names. To add one: a module and a line here.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass


@dataclass(frozen=True)
class Section:
    name: str
    module: str
    tasks: tuple[str, ...] | None = None  # None: every task
    top_level: bool = False

    def applies_to(self, task: str) -> bool:
        return self.tasks is None or task in self.tasks

    def run(self, ctx, quick: bool) -> dict:
        return importlib.import_module(self.module).run(ctx, quick)


SECTIONS: list[Section] = [
    Section("learning", "shared.bench.tasks.learning"),  # Table IV's robot rows (item 1)
    Section("generalisation", "shared.bench.tasks.generalisation"),  # Fig. 21-II (item 2)
    Section("starts", "shared.bench.tasks.starts"),  # from home, from random joint postures
    # These two change the loop (a slowed controller, a moving target), so they come last.
    Section("perturbations", "shared.bench.tasks.perturbations"),  # push, slowed robot (item 4)
    Section("shifts", "shared.bench.tasks.shifts"),  # Fig. 21-I (item 3)
    # System 5 on the KATANA (item 5), the DMP baseline in the loop on the iCub (item 6)
    Section("system5_katana", "shared.bench.tasks.system5", ("katana_brick",), top_level=True),
    Section("dmp", "shared.bench.tasks.dmp", ("icub_pingpong",), top_level=True),
]
