"""Measures the viewer: update rate, CPU share, and launch-to-first-drawn-robot time, with
one and with three simulated robots on a real bus. Writes docs/notes/viewer_measure_RATEhz.json.

    PYTHONPATH=. .venv/bin/python docs/viewer_measure.py [--seconds 20] [--rate 20]
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CASES = {"1 robot": ["kuka_iiwa"], "3 robots": ["kuka_iiwa", "panda", "xarm6"]}


def start(args: list[str], env: dict[str, str], log: Path) -> subprocess.Popen:
    out = open(log, "wb")  # noqa: SIM115 - the child holds it
    return subprocess.Popen(
        [sys.executable, "-m", "cli", *args], env=env, cwd=REPO, stdout=out, stderr=out
    )


def free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def measure(robots: list[str], seconds: float, rate: float, tmp: Path) -> dict:
    env = dict(
        os.environ, ATTRACTOR_ZENOH_CONNECT=f"tcp/127.0.0.1:{free_port()}", PYTHONPATH=str(REPO)
    )
    started: list[subprocess.Popen] = []
    try:
        started.append(start(["bus"], env, tmp / "hub.log"))
        time.sleep(1.5)
        sim_args = ["simulator"] + [a for r in robots for a in ("--robot", r)]
        started.append(start(sim_args, env, tmp / "sim.log"))
        # The simulator is publishing before the viewer starts: its start-up is not ours.
        deadline = time.monotonic() + 120
        while "alive as" not in (tmp / "sim.log").read_text(errors="replace"):
            if time.monotonic() > deadline:
                raise RuntimeError("the simulator did not come up")
            time.sleep(0.2)
        time.sleep(1.0)
        stats = tmp / "viewer.json"
        launched = time.time()
        viewer = start(
            ["viewer", "--rate", str(rate), "--duration", str(seconds), "--json", str(stats)],
            env,
            tmp / "viewer.log",
        )
        viewer.wait(seconds + 60)
        result = json.loads(stats.read_text())
        drawn = result.get("first_robot_drawn_unix")
        result["launch_to_first_robot_s"] = round(drawn - launched, 3) if drawn else None
        result["load_average_1min"] = os.getloadavg()[0]
        return result
    finally:
        for proc in reversed(started):
            if proc.poll() is None:
                os.kill(proc.pid, signal.SIGTERM)
                try:
                    proc.wait(10)
                except subprocess.TimeoutExpired:
                    os.kill(proc.pid, signal.SIGKILL)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--rate", type=float, default=20.0)
    parser.add_argument("--out", default=None, help="JSON (docs/notes/viewer_measure_RATE.json)")
    args = parser.parse_args()
    results = {}
    for name, robots in CASES.items():
        with tempfile.TemporaryDirectory() as tmp:
            results[name] = measure(robots, args.seconds, args.rate, Path(tmp))
        r = results[name]
        print(
            f"{name}: {r['rate_hz']} Hz (asked {args.rate:g}), "
            f"viewer CPU {100 * r['cpu_share']:.1f} %, "
            f"meshcat server CPU {100 * (r['server_cpu_share'] or 0):.1f} %, "
            f"scene ready to first robot {r['first_robot_drawn_s']:.2f} s, "
            f"launch to first robot {r['launch_to_first_robot_s']} s, "
            f"load {r['load_average_1min']:.1f}"
        )
    out = Path(args.out or REPO / "docs" / "notes" / f"viewer_measure_{args.rate:g}hz.json")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps({"rate": args.rate, "cases": results}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
