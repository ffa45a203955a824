"""Free TCP ports on loopback: a bus or an HTTP server of one's own (tests, benches)."""

from __future__ import annotations

import socket


def free_port() -> int:
    """A port nobody listens on now; bound and released, so not handed out again soon."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def free_endpoint() -> str:
    """`tcp/127.0.0.1:PORT` on a free port: where a hub of one's own listens."""
    return f"tcp/127.0.0.1:{free_port()}"
