"""The Meshcat server as a child process that we start, read the URLs of, and stop by pid.

Meshcat 0.3.2's own launcher binds the web port on every interface and its
`Visualizer.close()` is broken (DESIGN), so this module runs the same bridge with the
web port bound to the host we are told (127.0.0.1 by default) and keeps the ZMQ control
socket on the loopback. The bridge moves to the next free port when one is taken, so
the URL is read from what the child reports.

Run as `python -m shared.viewer.meshcat_server --host HOST`: it prints `zmq_url=...`
and `web_url=...` and serves until terminated.
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import os
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

log = logging.getLogger(__name__)

START_TIMEOUT_S = 20.0
PARENT_CHECK_MS = 500


class MeshcatServerError(RuntimeError):
    """The Meshcat server did not start; the message carries what it said."""


@dataclass
class MeshcatServer:
    """A running Meshcat server process: `zmq_url` to drive it, `web_url` to watch it."""

    process: subprocess.Popen
    zmq_url: str
    web_url: str

    @classmethod
    def start(cls, host: str = "127.0.0.1", timeout_s: float = START_TIMEOUT_S) -> MeshcatServer:
        args = [sys.executable, "-u", "-m", "shared.viewer.meshcat_server", "--host", host]
        args += ["--parent", str(os.getpid())]
        process = subprocess.Popen(
            args, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, start_new_session=True
        )
        urls: dict[str, str] = {}
        deadline = time.monotonic() + timeout_s
        assert process.stdout is not None
        while len(urls) < 2:
            line = process.stdout.readline().decode(errors="replace").strip()
            if not line and process.poll() is not None:
                raise MeshcatServerError(f"meshcat server exited with code {process.returncode}")
            if time.monotonic() > deadline:
                process.kill()
                process.wait()
                raise MeshcatServerError(f"meshcat server gave no URL within {timeout_s:.0f} s")
            key, sep, value = line.partition("=")
            if sep and key in ("zmq_url", "web_url"):
                urls[key] = value
        process.stdout.close()
        log.info("meshcat server pid %d at %s", process.pid, urls["web_url"])
        return cls(process, urls["zmq_url"], urls["web_url"])

    @property
    def pid(self) -> int:
        return self.process.pid

    def cpu_seconds(self) -> float | None:
        """User + system CPU time of the server process so far (Linux /proc), or None."""
        try:
            fields = Path(f"/proc/{self.pid}/stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            return None
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")

    def stop(self, timeout_s: float = 3.0) -> None:
        if self.process.poll() is not None:
            return
        self.process.terminate()
        try:
            self.process.wait(timeout_s)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        log.info("meshcat server pid %d stopped", self.process.pid)


def _bridge(web_host: str):
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    class Bridge(ZMQWebSocketBridge):
        """The stock bridge with its web port bound to `web_host` (it binds all otherwise)."""

        def make_app(self):
            app = super().make_app()
            listen = app.listen
            app.listen = lambda port, **kwargs: listen(port, address=web_host, **kwargs)
            return app

    bridge = Bridge(host="127.0.0.1")
    shown = "127.0.0.1" if web_host in ("", "0.0.0.0", "::") else web_host
    bridge.web_url = f"http://{shown}:{bridge.fileserver_port}/static/"
    return bridge


def _exit_with_parent(bridge, parent: int) -> None:
    """Stop serving once the viewer that started us is gone (killed hard, it cannot stop us)."""
    from tornado.ioloop import PeriodicCallback

    def check() -> None:
        if os.getppid() != parent:
            bridge.ioloop.stop()

    PeriodicCallback(check, PARENT_CHECK_MS).start()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="A Meshcat server bound to one host.")
    parser.add_argument("--host", default="127.0.0.1", help="web interface to bind")
    parser.add_argument("--parent", type=int, default=None, help="exit when this pid is gone")
    args = parser.parse_args(argv)
    bridge = _bridge(args.host)
    if args.parent is not None:
        _exit_with_parent(bridge, args.parent)
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    with contextlib.suppress(KeyboardInterrupt):
        bridge.run()
    return 0


if __name__ == "__main__":
    sys.exit(main())
