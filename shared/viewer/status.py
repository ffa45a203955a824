"""The status panel: the lines it shows, and the picture of them (a PNG for Meshcat)."""

from __future__ import annotations

import io
from dataclasses import dataclass, field

from PIL import Image, ImageDraw, ImageFont

from shared.bus.messages import ControllerStatus, LoopHealth

PANEL_WIDTH = 900  # px; the height follows the number of lines
MAX_LINES = 6
TITLE_PX, BODY_PX, LINE_GAP_PX, MARGIN_PX = 38, 29, 8, 16


@dataclass
class StatusLines:
    """What the viewer knows, as the few lines a user reads at a glance."""

    robots: list[str] = field(default_factory=list)
    controllers: dict[str, ControllerStatus] = field(default_factory=dict)
    problems: list[str] = field(default_factory=list)  # one line each: a model not fetched...
    source: str = "live bus"
    health: dict[str, LoopHealth] = field(default_factory=dict)  # each controller's last second

    def lines(self) -> list[str]:
        out = [f"Attractor viewer ({self.source})"]
        if not self.robots:
            out.append("no robot on the bus yet: waiting for robots/*/joint_state")
        for robot in self.robots:
            status = self.controllers.get(robot)
            if status is None:
                out.append(f"{robot}: no controller status")
                continue
            distance = (
                "?" if status.distance_to_target is None else f"{status.distance_to_target:.3f} m"
            )
            model = status.model or "no model"
            out.append(f"{robot}: {status.state}, model {model}, distance {distance}")
        if self.health:
            out.append(loop_line(list(self.health.values())))
        out.extend(self.problems)
        return out


def _ms(seconds: float | None) -> str:
    return "?" if seconds is None else f"{seconds * 1e3:.2f}"


def loop_line(health: list[LoopHealth]) -> str:
    """The loop's last second, as its controller reported it (worst of several controllers;
    stale ticks summed over the robots)."""
    worst = max(health, key=lambda h: (h.missed, h.lateness_p99_s or 0.0))
    rate = "?" if worst.rate_hz is None else f"{worst.rate_hz:.0f} Hz"
    stale = sum(h.stale_ticks for h in health)
    return (
        f"loop: {rate}, lateness p99 {_ms(worst.lateness_p99_s)} ms "
        f"(max {_ms(worst.lateness_max_s)}), {worst.missed} missed, {stale} stale ticks"
    )


def _font(size: int) -> ImageFont.ImageFont:
    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow without FreeType: the fixed bitmap font
        return ImageFont.load_default()


def render_png(lines: list[str], width: int = PANEL_WIDTH) -> bytes:
    """The lines, dark on a light panel, as PNG bytes; as tall as the lines need."""
    lines = lines[:MAX_LINES]
    height = panel_height(len(lines))
    image = Image.new("RGBA", (width, height), (250, 250, 250, 235))
    draw = ImageDraw.Draw(image)
    title, body = _font(TITLE_PX), _font(BODY_PX)
    y = MARGIN_PX
    for i, line in enumerate(lines):
        draw.text((MARGIN_PX, y), line, fill=(20, 24, 32, 255), font=title if i == 0 else body)
        y += (TITLE_PX if i == 0 else BODY_PX) + LINE_GAP_PX
    buffer = io.BytesIO()
    image.save(buffer, format="PNG", optimize=True)
    return buffer.getvalue()


def panel_height(n_lines: int) -> int:
    """Pixels the panel needs for `n_lines` (at most MAX_LINES are shown)."""
    body_lines = max(min(n_lines, MAX_LINES) - 1, 0)
    return 2 * MARGIN_PX + TITLE_PX + body_lines * (BODY_PX + LINE_GAP_PX)
