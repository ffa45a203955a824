"""What a run of `attractor bench systems` produced: each fit's JSON summary beside what the
figures draw (the model, its demonstrations, the test trajectories)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # for the annotations only: `attractor --help` imports this module
    from shared.ds import Demonstration, StableDS
    from shared.eval.systems import DynamicalSystem


@dataclass
class Fit:
    """One fit of a system and how it scored: the JSON summary, and what figures draw."""

    summary: dict
    demos: list[Demonstration]  # what it learned from, before --subsample
    model: StableDS | None = None  # None when the fit failed
    pairs: list[tuple] = field(default_factory=list)  # test trajectories (table_iv.score)


@dataclass
class SystemRun:
    system: DynamicalSystem
    entry: dict  # the system's JSON
    clean: Fit
    noisy: Fit | None = None


@dataclass
class TwoAttractors:
    """Fig. 15: System 5 learned around both of its stable equilibria, as one model."""

    summary: dict
    systems: tuple[DynamicalSystem, DynamicalSystem]  # around B, around A
    demos: list[Demonstration]  # the first half around B, the second around A
    model: StableDS | None = None
    tests: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)  # learned, true
