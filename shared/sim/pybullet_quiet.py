"""PyBullet without its native chatter on stdout/stderr.

PyBullet's C code prints a build-time banner on import and `b3Warning` lines while
loading a URDF; they would bury the one clear line a CLI prints on bad input. Native
output is captured into a temporary file instead (C's buffers are flushed before the
descriptors are restored, or the text would come out later anyway), and callers log it
or put it in their error message.
"""

from __future__ import annotations

import ctypes
import os
import re
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

_SOURCE_PREFIX = re.compile(r"b3(?:Warning|Error|Printf)\[[^\]]*\]:\s*")


@dataclass
class Captured:
    text: str = ""

    def lines(self) -> list[str]:
        """The messages without Bullet's `b3Warning[file,line]:` source prefixes."""
        text = _SOURCE_PREFIX.sub("\n", self.text)
        return [line.strip() for line in text.splitlines() if line.strip()]


@contextmanager
def native_output_captured() -> Iterator[Captured]:
    """Redirect file descriptors 1 and 2 to a temporary file for the duration."""
    captured = Captured()
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    with tempfile.TemporaryFile(mode="w+b") as sink:
        os.dup2(sink.fileno(), 1)
        os.dup2(sink.fileno(), 2)
        try:
            yield captured
        finally:
            ctypes.CDLL(None).fflush(None)
            for fd, copy in zip((1, 2), saved, strict=True):
                os.dup2(copy, fd)
                os.close(copy)
            sink.seek(0)
            captured.text = sink.read().decode(errors="replace")


with native_output_captured():
    import pybullet as p  # noqa: E402 - the banner goes into the capture

__all__ = ["p", "native_output_captured"]
