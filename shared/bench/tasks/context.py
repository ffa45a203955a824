"""What every section of `attractor bench tasks` gets: one task's running stack, taught
and trained, and a place for its outputs.

A section is a module `bench/tasks_<name>.py` with `run(ctx: TaskContext, quick: bool)
-> dict`, listed in bench/tasks_sections.py. It finds the loop running: the controller on
`TASK@production`, the tracker holding the target still, the arm at or on its way to
the goal (`ctx.stack.settle()` waits for it at rest). It may change the loop (another
controller, a moving target) and leave it so: before each section the bench puts the
default loop back where a section changed it (`ensure_loop()`).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from shared.bench.tasks.stack import Model, Reproduction, TaskStack
from shared.ds.demos import Demonstration


@dataclass
class TaskContext:
    stack: TaskStack
    model: Model
    demos: list[Demonstration]  # as taught, in the target's frame
    out_dir: Path  # figures and recordings go here
    quick: bool = False
    seed: int = 0
    record: bool = True
    # Left by one section for the next (the learning section's reproductions, by start).
    shared: dict[str, object] = field(default_factory=dict)
    figures: list[str] = field(default_factory=list)
    recordings: list[str] = field(default_factory=list)

    @property
    def task(self) -> str:
        return self.stack.task.name

    @property
    def robot(self) -> str:
        return self.stack.robot

    def demo_world(self, k: int) -> np.ndarray:
        """Demonstration k's path in the world (where teaching put the target)."""
        return self.stack.in_world(self.demos[k].x)

    def demo_start_posture(self, k: int) -> np.ndarray:
        """The joint posture teaching had at demonstration k's start (its arm branch)."""
        return self.stack.start_posture(self.demo_world(k))

    def reproduce_from_demo(self, k: int, **options) -> Reproduction:
        return self.stack.reproduce(self.demo_start_posture(k), **options)

    def figure_path(self, name: str) -> Path:
        path = self.out_dir / f"{self.task}_{name}.png"
        self.figures.append(str(path))
        return path

    @contextlib.contextmanager
    def recording(self, section: str) -> Iterator[None]:
        """The section's topics recorded into OUT_DIR/TASK-SECTION.mcap (with --record)."""
        if not self.record:
            yield
            return
        path = self.out_dir / f"{self.task}-{section}.mcap"
        self.stack.start_recorder(path)
        try:
            yield
        finally:
            self.stack.stop_recorder()
            self.recordings.append(str(path))

    def ensure_loop(self) -> None:
        """The controller on the model and the tracker holding the target still (each
        restarted only if a section changed it)."""
        if self.stack.tracker_args != ("--scenario", "static"):
            self.stack.start_tracker()
        if self.stack.controller_args != (None, ()):
            self.stack.start_controller()
