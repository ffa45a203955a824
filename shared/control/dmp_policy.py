"""A DMP made ready for the loop: the baseline of Sec. V-G driving the same controller.

A DMP is time-indexed: its forcing term follows the phase s, a clock that starts at 1 when
a motion begins and decays whatever the robot does. In the loop:
- the phase advances by one loop period per driving tick (the clock pauses while the
  controller holds the robot: stale, invalid inputs);
- a motion begins (phase 1, internal velocity 0, start x0 = the measured position) on the
  first driving tick after the controller was idle or converged: a new model, a new start,
  a target that moved after the arm had arrived, a push after arrival;
- its state is the measured end-effector position in the target's frame, replaced before
  every integration step (as on a real robot: a push or a slow joint shows at once), and
  its internal velocity;
- its goal is the DMP's goal in the target's frame (the demonstrations' end point there),
  so the goal moves with the target; the start x0 stays where the motion began in the
  world, re-expressed in the target's frame each tick: a target jump is the goal change
  of Pastor et al. (x0 kept, phase not re-indexed), as in `bench dmp`.
The controller's safety rules apply unchanged; a DMP has no region C or confidence map
(it is globally stable), so it is always `inside` and `confident`.

One DMPPolicy drives one robot (its clock is that robot's): give each robot its own.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from shared.control.frame import TargetFrame
from shared.control.policy import CARTESIAN_DIM, OutsidePolicy, PolicyOutput, UnsuitableModelError
from shared.ds.dmp import DMP, load_dmp


class DMPPolicy:
    """One robot's DMP run: the fitted DMP, its clock and the world start of the motion."""

    autonomous = False  # evaluate() advances its clock: once per tick, at the arm

    def __init__(
        self,
        dmp: DMP,
        label: str,
        period_s: float,
        outside: OutsidePolicy | str = OutsidePolicy.FALLBACK,
    ) -> None:
        if dmp.n_dims_ != CARTESIAN_DIM:
            raise UnsuitableModelError(
                f"DMP {label} has dimension {dmp.n_dims_}; a Cartesian task needs {CARTESIAN_DIM}"
            )
        if not period_s > 0:
            raise ValueError(f"period_s must be positive, got {period_s}")
        self.dmp = dmp
        self.label = label
        self.period_s = float(period_s)
        self.outside = OutsidePolicy(outside)  # never applies: always inside (see above)
        self.goal = np.asarray(dmp.goal_, dtype=float)  # in the target's frame
        self.start_world: np.ndarray | None = None  # x0 of the current motion, world
        self.motions = 0  # motions begun so far
        self.ticks = 0  # driving ticks of the current motion

    @property
    def phase(self) -> float | None:
        """s of the current motion (None before the first)."""
        return self.dmp.phase_ if self.start_world is not None else None

    def begin(self, frame: TargetFrame, x_local: np.ndarray, restart: bool) -> None:
        """Called by the controller before each driving tick (see the module docstring)."""
        x = np.asarray(x_local, dtype=float)
        if restart or self.start_world is None:
            self.dmp.reset(x0=x, goal=self.goal)
            self.start_world = frame.to_world(x)
            self.motions += 1
            self.ticks = 0
        else:
            self.dmp.set_start(frame.to_local(self.start_world))
        self.ticks += 1

    def evaluate(self, X_local: np.ndarray, strict: np.ndarray | None = None) -> PolicyOutput:
        """The DMP's velocity after one period from the measured position (1, 3)."""
        X = np.atleast_2d(np.asarray(X_local, dtype=float))
        if len(X) != 1:
            raise ValueError(f"a DMPPolicy drives one robot; got {len(X)} positions")
        if self.start_world is None:
            raise RuntimeError("begin() must start a motion before evaluate()")
        _, v = self.dmp.step(self.period_s, X[0])
        yes, no = np.ones(1, dtype=bool), np.zeros(1, dtype=bool)
        return PolicyOutput(
            v[None], inside=yes, confident=yes, fallback=no, stalled=no, weight=np.ones(1)
        )

    def fallback_velocity(self, X_local: np.ndarray) -> np.ndarray:
        """The DMP's spring without its forcing term, at rest: x_dot = (K / D tau)(g - x).
        (The controller asks for it only when a model stalls, which a DMP never reports.)"""
        gain = self.dmp.stiffness / (self.dmp.damping_ * self.dmp.tau_)
        return gain * (self.goal - np.asarray(X_local, dtype=float))


def load_dmp_policy(path: Path, period_s: float, outside: str = "fallback") -> DMPPolicy:
    """A DMP file made ready for one robot; ModelFileError or UnsuitableModelError say why not."""
    return DMPPolicy(load_dmp(path), Path(path).name, period_s, outside)
