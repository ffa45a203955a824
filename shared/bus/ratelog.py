"""A logger wrapper that says the same kind of thing at most once per interval."""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field


@dataclass
class RateLimitedLog:
    logger: logging.Logger
    interval_s: float = 1.0
    _last: dict[str, float] = field(default_factory=dict)
    _suppressed: dict[str, int] = field(default_factory=dict)

    def warning(self, kind: str, message: str, *args: object) -> None:
        """Log `message` unless `kind` was logged less than `interval_s` ago (then count it)."""
        now = time.monotonic()
        if now - self._last.get(kind, -float("inf")) < self.interval_s:
            self._suppressed[kind] = self._suppressed.get(kind, 0) + 1
            return
        skipped = self._suppressed.pop(kind, 0)
        suffix = f" ({skipped} more since the last report)" if skipped else ""
        self.logger.warning(message + suffix, *args)
        self._last[kind] = now
