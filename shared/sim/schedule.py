"""Which physics step ends each control tick, and the simulation time of a step.

Physics runs at a fixed rate (240 Hz) and the state is published at the control rate
(50 Hz by default). When the control period is not a whole number of physics steps
(240 / 50 = 4.8), tick k ends at the physics step nearest k periods, so ticks take 5, 5,
4, 5, 5 steps and never drift. Everything is integer arithmetic: the same tick always
ends at the same step, and the same step always has the same time in nanoseconds.
"""

from __future__ import annotations

from dataclasses import dataclass

NS_PER_S = 1_000_000_000
PHYSICS_HZ = 240


@dataclass(frozen=True)
class StepSchedule:
    rate_hz: int = 50
    physics_hz: int = PHYSICS_HZ

    def __post_init__(self) -> None:
        if not 0 < self.rate_hz <= self.physics_hz:
            raise ValueError(
                f"control rate must be in (0, {self.physics_hz}] Hz, got {self.rate_hz}"
            )

    @property
    def period_s(self) -> float:
        return 1.0 / self.rate_hz

    @property
    def physics_dt_s(self) -> float:
        return 1.0 / self.physics_hz

    def steps_at(self, tick: int) -> int:
        """The physics step count at the end of `tick` (round half up of k * 240 / rate)."""
        return (2 * tick * self.physics_hz + self.rate_hz) // (2 * self.rate_hz)

    def time_ns(self, steps: int) -> int:
        """Simulation time after `steps` physics steps, ns (rounded half up)."""
        return (2 * steps * NS_PER_S + self.physics_hz) // (2 * self.physics_hz)
