"""The loop's timing and wiring: subscriptions, the two clocks, commands and status.

Timer mode: ticks on absolute deadlines t0 + k / rate (no drift), each using the latest
state and target; `timer="sleep"` is the baseline a user would write instead,
`time.sleep(1 / rate)` after each tick (it drifts by the compute time and the oversleep).
Lock-step (`--lockstep`): each joint state is answered as soon as it arrives, so the
simulator can run faster than real time.
"""

from __future__ import annotations

import logging
import queue
import time
from dataclasses import dataclass, field

from services.controller.models import ModelLoader, Swap
from services.controller.scenes import ScenePainter
from shared.bus.lifecycle import ServiceContext
from shared.bus.messages import ControllerEvent, JointState, LoopHealth, ModelProvenance
from shared.bus.session import Publisher, describe_error
from shared.control import Controller, Deadlines, Mode, TickRecorder, step_batch
from shared.control.conversions import command_message, status_message
from shared.control.health import HealthWindow, SecondFigures
from shared.control.inputs import LatestInputs
from shared.foxglove.model_scene import model_frame_transforms

log = logging.getLogger("services.controller")

LOG_EVERY_S = 10.0  # a status line per robot in the log this often
WARN_MODES = (Mode.STALE, Mode.INVALID, Mode.ERROR, Mode.OUTSIDE)


@dataclass
class RobotSlot:
    controller: Controller
    target: str
    inputs: LatestInputs = field(init=False)

    def __post_init__(self) -> None:
        self.inputs = LatestInputs(self.controller.spec.joint_names)

    @property
    def name(self) -> str:
        return self.controller.spec.name


class Runner:
    def __init__(
        self,
        ctx: ServiceContext,
        slots: list[RobotSlot],
        *,
        rate_hz: float,
        lockstep: bool,
        status_rate_hz: float,
        loader: ModelLoader | None,
        timer: str,
        batch: bool,
        duration_s: float | None = None,
    ) -> None:
        self.ctx = ctx
        self.slots = slots
        self.rate_hz = rate_hz
        self.lockstep = lockstep
        self.status_period_s = 1.0 / status_rate_hz
        self.loader = loader
        self.duration_s = duration_s
        self.timer = timer
        self.batch = batch
        self.recorder = TickRecorder()
        self.arrivals: queue.SimpleQueue[int] = queue.SimpleQueue()
        bus, keys = ctx.bus, ctx.bus.keys
        self.command_pubs: list[Publisher] = [bus.publisher(keys.command(s.name)) for s in slots]
        self.status_pubs: list[Publisher] = [
            bus.publisher(keys.controller_status(s.name)) for s in slots
        ]
        # For the recording: loop health each second, model swaps, each model's scene.
        self.health = HealthWindow(len(slots))
        self.health_pubs = [bus.publisher(keys.controller_health(s.name)) for s in slots]
        self.event_pubs = [bus.publisher(keys.controller_events(s.name)) for s in slots]
        self.frame_pubs = [bus.publisher(keys.controller_frames(s.name)) for s in slots]
        self.painter = ScenePainter(bus, [s.name for s in slots])
        self._provenance: dict[str, ModelProvenance | None] = {}
        self._targets: list = [None] * len(slots)  # each robot's last TargetFrame
        self._subscribers = []
        for i, slot in enumerate(slots):
            self._subscribers += [
                bus.subscribe(
                    keys.joint_state(slot.name),
                    lambda m, i=i: self._on_state(i, m),
                    on_error=lambda _k, e, i=i: self._on_state_error(i, e),
                ),
                bus.subscribe(
                    keys.target_pose(slot.target),
                    lambda m, s=slot: s.inputs.set_target(m),
                    on_error=lambda _k, e, s=slot: s.inputs.set_target_error(describe_error(e)),
                ),
            ]
        self._next_status = 0.0
        self.final_status: dict[str, dict] = {}
        self._next_log = time.monotonic() + LOG_EVERY_S

    # -- inputs (Zenoh's threads: store and return) --------------------------------------

    def _on_state(self, i: int, message: JointState) -> None:
        self.slots[i].inputs.set_state(message, time.monotonic(), time.time_ns())
        if self.lockstep:
            self.arrivals.put(i)

    def _on_state_error(self, i: int, exc: Exception) -> None:
        self.slots[i].inputs.set_state_error(describe_error(exc), time.monotonic())
        if self.lockstep:
            self.arrivals.put(i)

    # -- the loops -------------------------------------------------------------------

    def run(self) -> None:
        if self.loader is not None:
            self.loader.start()
        for i, slot in enumerate(self.slots):  # the models set before the loop starts
            if slot.controller.policy is not None:
                self._announce(i, slot.controller.policy, previous="")
        self.ctx.ready()
        started = time.monotonic()
        try:
            if self.lockstep:
                self._run_lockstep(started)
            elif self.timer == "sleep":
                self._run_sleep(started)
            else:
                self._run_timer(started)
        finally:
            if self.loader is not None:
                self.loader.stop()
            self.painter.stop()
            self._publish_status()
            self._log_status()
            self.final_status = self.status_dicts()

    def _over(self, started: float) -> bool:
        return self.ctx.stop.is_set() or (
            self.duration_s is not None and time.monotonic() - started >= self.duration_s
        )

    def _run_timer(self, started: float) -> None:
        period = 1.0 / self.rate_hz
        deadlines = Deadlines(period, time.monotonic())
        while not self._over(started):
            remaining = deadlines.next_s - time.monotonic()
            if remaining > 0 and self.ctx.stop.wait(remaining):
                return
            start = time.monotonic()
            self._tick(list(range(len(self.slots))), start, deadlines.next_s)
            deadlines.advance(time.monotonic())
            self.recorder.missed = deadlines.missed

    def _run_sleep(self, started: float) -> None:
        """The plain loop: tick, then time.sleep(period). Lateness is a tick's start after
        the previous start plus one period; missed are the ticks a 50 Hz schedule had
        since the start that this loop did not run (its drift)."""
        period = 1.0 / self.rate_hz
        previous = time.monotonic() - period
        while not self._over(started):
            start = time.monotonic()
            self._tick(list(range(len(self.slots))), start, previous + period)
            previous = start
            self.recorder.missed = max(0, int((start - started) / period) + 1 - self.recorder.ticks)
            time.sleep(period)

    def _run_lockstep(self, started: float) -> None:
        while not self._over(started):
            try:
                first = self.arrivals.get(timeout=self.status_period_s / 2)
            except queue.Empty:
                self._housekeeping(time.monotonic())
                continue
            ready = {first}
            while True:  # every state that arrived meanwhile goes into the same batch
                try:
                    ready.add(self.arrivals.get_nowait())
                except queue.Empty:
                    break
            start = time.monotonic()
            received = min(self.slots[i].inputs.state_received_s or start for i in ready)
            self._tick(sorted(ready), start, received, fresh=True)

    def _tick(self, robots: list[int], start: float, due: float, fresh: bool = False) -> None:
        self._install_swaps()
        slots = [self.slots[i] for i in robots]
        observations = [s.inputs.observation(None if fresh else start) for s in slots]
        now_ns = time.time_ns()
        if self.batch:
            outputs = step_batch([s.controller for s in slots], observations, now_ns)
        else:  # the baseline: one GMR evaluation per robot
            outputs = [
                s.controller.step(o, now_ns) for s, o in zip(slots, observations, strict=True)
            ]
        for i, slot, out, obs in zip(robots, slots, outputs, observations, strict=True):
            if out.answer:
                pub = self.command_pubs[i]
                names = slot.controller.spec.joint_names
                provenance = self._provenance.get(out.model)
                received = obs.state_received_ns or None
                pub.put(command_message(pub.header(), names, out, provenance, received))
            self._log_events(slot)
            self._targets[i] = obs.target or self._targets[i]
            self.health.stale(i, slot.controller.mode is Mode.STALE)
        end = time.monotonic()
        lateness = max(start - due, 0.0)
        self.recorder.record(start, lateness, end - start)
        self.health.record(start, lateness, end - start)
        self._housekeeping(end)

    def _install_swaps(self) -> None:
        if self.loader is None:
            return
        while True:
            try:
                swap: Swap = self.loader.swaps.get_nowait()
            except queue.Empty:
                return
            controller = self.slots[swap.robot].controller
            if swap.policy is None:
                controller.set_model_error(swap.error)
                self._event(swap.robot, "model_refused", detail=swap.error)
                continue
            before = controller.model_label
            controller.set_policy(swap.policy)
            log.info(
                "robot %s: model %s in use (was %s)",
                controller.spec.name,
                swap.policy.label,
                before,
            )
            self._announce(swap.robot, swap.policy, before)

    def _announce(self, robot: int, policy, previous: str) -> None:
        """A model now drives `robot`: an event in the recording, and its scene drawn."""
        provenance = getattr(policy, "provenance", None)
        self._provenance[policy.label] = provenance
        self._event(robot, "model_swap", policy.label, previous, provenance)
        self.painter.paint(robot, policy)

    def _event(
        self,
        robot: int,
        event: str,
        model: str = "",
        previous: str = "",
        provenance=None,
        detail: str = "",
    ) -> None:
        pub = self.event_pubs[robot]
        pub.put(
            ControllerEvent(
                header=pub.header(),
                robot=self.slots[robot].name,
                event=event,
                model=model,
                previous=previous,
                provenance=provenance,
                detail=detail,
            )
        )

    # -- reporting -------------------------------------------------------------------

    def _housekeeping(self, now: float) -> None:
        figures = self.health.take(now, self.recorder.missed)
        if figures is not None:
            self._publish_health(figures)
        if now >= self._next_status:
            self._publish_status()
            self._next_status = now + self.status_period_s
        if now >= self._next_log:
            self._log_status()
            self._next_log = now + LOG_EVERY_S

    def _log_events(self, slot: RobotSlot) -> None:
        controller = slot.controller
        for event in controller.events:
            level = logging.WARNING if controller.mode in WARN_MODES else logging.INFO
            log.log(level, "robot %s: %s", slot.name, event)
        controller.events.clear()

    def statistics(self) -> dict:
        return self.recorder.summary()

    def _publish_status(self) -> None:
        ticks = self.statistics()
        for slot, pub in zip(self.slots, self.status_pubs, strict=True):
            pub.put(status_message(pub.header(), slot.controller, slot.target, self.rate_hz, ticks))
        for i, frame in enumerate(self._targets):  # where each model's scene is drawn
            if frame is not None:
                pub = self.frame_pubs[i]
                name = self.slots[i].name
                pub.put(model_frame_transforms(name, frame.position, frame.rotation, pub.header()))

    def _publish_health(self, f: SecondFigures) -> None:
        p50, p99, worst = f.lateness_s
        for i, (slot, pub) in enumerate(zip(self.slots, self.health_pubs, strict=True)):
            pub.put(
                LoopHealth(
                    header=pub.header(),
                    robot=slot.name,
                    window_s=f.window_s,
                    ticks=f.ticks,
                    rate_hz=f.rate_hz,
                    missed=f.missed,
                    lateness_p50_s=p50,
                    lateness_p99_s=p99,
                    lateness_max_s=worst,
                    compute_p99_s=f.compute_p99_s,
                    stale_ticks=f.stale_ticks[i],
                    stale_periods=f.stale_periods[i],
                )
            )

    def _log_status(self) -> None:
        s = self.statistics()
        timing = (
            f"{s['ticks']} ticks, {s['missed']} missed, compute p50/p99/max "
            f"{_ms(s.get('compute_p50_s'))}/{_ms(s.get('compute_p99_s'))}/"
            f"{_ms(s.get('compute_max_s'))} ms, lateness p99 {_ms(s.get('lateness_p99_s'))} ms"
        )
        for slot in self.slots:
            c = slot.controller
            distance = c.last.distance if c.last is not None else None
            where = f", {distance * 100:.1f} cm to {slot.target}" if distance is not None else ""
            log.info(
                "robot %s: %s (%s)%s; model %s; %s",
                slot.name,
                c.mode,
                c.detail or "-",
                where,
                c.model_label or "none",
                timing,
            )

    def status_dicts(self) -> dict[str, dict]:
        ticks = self.statistics()
        return {
            slot.name: status_message(
                pub.header(), slot.controller, slot.target, self.rate_hz, ticks
            ).model_dump(mode="json")
            for slot, pub in zip(self.slots, self.status_pubs, strict=True)
        }


def _ms(seconds: float | None) -> str:
    return "-" if seconds is None else f"{seconds * 1e3:.2f}"
