"""The status panel: the lines it shows, and the picture of them (a PNG for Meshcat)."""

from __future__ import annotations

import io
from dataclasses import dataclass, field

from PIL import Image, ImageDraw, ImageFont

from shared.bus.messages import ControllerStatus

PANEL_PIXELS = (640, 200)


@dataclass
class StatusLines:
    """What the viewer knows, as the few lines a user reads at a glance."""

    robots: list[str] = field(default_factory=list)
    controllers: dict[str, ControllerStatus] = field(default_factory=dict)
    problems: list[str] = field(default_factory=list)  # one line each: a model not fetched...
    source: str = "live bus"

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
        out.extend(self.problems)
        return out


def _font(size: int) -> ImageFont.ImageFont:
    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow without FreeType: the fixed bitmap font
        return ImageFont.load_default()


def render_png(lines: list[str], size: tuple[int, int] = PANEL_PIXELS) -> bytes:
    """The lines, dark on a light translucent panel, as PNG bytes."""
    image = Image.new("RGBA", size, (250, 250, 250, 215))
    draw = ImageDraw.Draw(image)
    title, body = _font(30), _font(24)
    y = 14
    for i, line in enumerate(lines[:6]):
        font = title if i == 0 else body
        draw.text((18, y), line, fill=(20, 24, 32, 255), font=font)
        y += 40 if i == 0 else 30
    buffer = io.BytesIO()
    image.save(buffer, format="PNG", optimize=True)
    return buffer.getvalue()
