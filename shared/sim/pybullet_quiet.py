"""PyBullet, imported without the build-time banner it prints on stderr.

The banner would be the first line of every CLI error and of any output a script pipes
on; C's buffers are flushed before the descriptor is restored, or the banner would
come out later anyway.
"""

from __future__ import annotations

import ctypes
import os
import sys


def _import_quietly():
    sys.stderr.flush()
    saved = os.dup(2)
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 2)
    try:
        import pybullet

        ctypes.CDLL(None).fflush(None)
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)
    return pybullet


p = _import_quietly()
