"""Synthetic reaching demonstrations in a target's frame and a kinematic plant for tests.

The plant integrates the commanded joint velocities exactly (q += q_dot dt): the unit
tests check the control law with real kinematics; the simulator tests add the physics.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from shared.control import Controller, ControlOutput, Observation, TargetFrame
from shared.ds import Demonstration
from shared.robots import Kinematics, solve_position

DEMO_START = np.array([0.0, 0.22, 0.10])  # m, in the target's frame
OFFSET_ATTRACTOR = np.array([0.1, -0.05, 0.02])  # a model whose attractor is off the target


def reaching_demos(
    n: int = 5,
    end: np.ndarray | None = None,
    seed: int = 0,
    duration: float = 2.0,
    start: np.ndarray = DEMO_START,
    spread: float = 0.03,
    arch: float = 0.06,
) -> list[Demonstration]:
    """Minimum-jerk reaches from around `start` (m, target frame) to `end` (default the
    origin), arched up by `arch`; starts scattered by `spread`."""
    rng = np.random.default_rng(seed)
    end = np.zeros(3) if end is None else np.asarray(end, dtype=float)
    t = np.linspace(0.0, duration, 200)
    s = t / duration
    s = 10 * s**3 - 15 * s**4 + 6 * s**5
    demos = []
    for _ in range(n):
        x0 = end + np.asarray(start) + rng.normal(0.0, spread, 3)
        x = x0 + (end - x0) * s[:, None]
        x[:, 2] += arch * np.sin(np.pi * s)
        demos.append(Demonstration(t=t, x=x))
    return demos


def posture_at(kinematics: Kinematics, position: np.ndarray) -> np.ndarray:
    """A joint posture that puts the end effector at `position` (world)."""
    solution = solve_position(kinematics, position, np.asarray(kinematics.spec.home))
    assert solution.error < 1e-3, f"unreachable start {position}"
    return solution.q


@dataclass
class Run:
    q: list[np.ndarray] = field(default_factory=list)
    x: list[np.ndarray] = field(default_factory=list)
    outputs: list[ControlOutput] = field(default_factory=list)

    @property
    def path(self) -> np.ndarray:
        return np.array(self.x)

    @property
    def velocities(self) -> np.ndarray:
        return np.array([o.velocities for o in self.outputs])


def run_plant(
    controller: Controller,
    q0: np.ndarray,
    target: TargetFrame | None,
    ticks: int,
    until_converged: bool = True,
) -> Run:
    """Close the loop on a kinematic plant for up to `ticks` periods."""
    dt = controller.options.period_s
    q = np.asarray(q0, dtype=float).copy()
    run = Run()
    for k in range(ticks):
        out = controller.step(Observation(q=q, state_stamp_ns=k + 1, target=target), k)
        run.q.append(q.copy())
        run.x.append(controller.kinematics.fk(q))
        run.outputs.append(out)
        if until_converged and out.mode == "converged":
            break
        q = q + out.velocities * dt
    return run
