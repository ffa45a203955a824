"""Measures the viewer: update rate, CPU share, and launch-to-first-drawn-robot time, with
one and with three simulated robots on a real bus, held still or (`--moving`) driven by
sinusoidal joint-velocity commands from this script. Writes
out/viewer_measure_RATEhz[_moving].json (or --out).

    PYTHONPATH=. .venv/bin/python scripts/viewer_measure.py [--seconds 20] [--rate 20] [--moving]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CASES = {"1 robot": ["kuka_iiwa"], "3 robots": ["kuka_iiwa", "panda", "xarm6"]}


def start(args: list[str], env: dict[str, str], log: Path) -> subprocess.Popen:
    out = open(log, "wb")  # noqa: SIM115 - the child holds it
    return subprocess.Popen(
        [sys.executable, "-m", "shared.cli", *args], env=env, cwd=REPO, stdout=out, stderr=out
    )


def drive(robots: list[str], endpoint: str, stop: threading.Event) -> None:
    """Joint-velocity commands at 50 Hz: the first two joints of each robot swing."""
    from shared.bus.messages import JointVelocityCommand
    from shared.bus.session import Bus
    from shared.bus.settings import BusSettings
    from shared.robots.catalogue import get_robot

    names = {r: list(get_robot(r).joint_names) for r in robots}
    with Bus.open(BusSettings(connect=[endpoint], hub_fallback=False)) as bus:
        pubs = {r: bus.publisher(bus.keys.command(r)) for r in robots}
        t0 = time.monotonic()
        while not stop.wait(0.02):
            w = 0.6 * math.sin(1.5 * (time.monotonic() - t0))
            for r, pub in pubs.items():
                v = [w, 0.5 * w] + [0.0] * (len(names[r]) - 2)
                pub.put(
                    JointVelocityCommand(
                        header=pub.header(), names=names[r], velocities=v, state_stamp_ns=0
                    )
                )


def measure(robots: list[str], seconds: float, rate: float, tmp: Path, moving: bool) -> dict:
    from shared.launch.ports import free_endpoint

    endpoint = free_endpoint()
    env = dict(os.environ, ATTRACTOR_ZENOH_CONNECT=endpoint, PYTHONPATH=str(REPO))
    started: list[subprocess.Popen] = []
    stop_driving = threading.Event()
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
        if moving:
            threading.Thread(target=drive, args=(robots, endpoint, stop_driving)).start()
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
        stop_driving.set()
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
    parser.add_argument("--moving", action="store_true", help="drive the arms while measuring")
    parser.add_argument("--out", default=None, help="JSON (out/viewer_measure_RATEhz.json)")
    args = parser.parse_args()
    results = {}
    for name, robots in CASES.items():
        with tempfile.TemporaryDirectory() as tmp:
            results[name] = measure(robots, args.seconds, args.rate, Path(tmp), args.moving)
        r = results[name]
        print(
            f"{name}: {r['rate_hz']} Hz (asked {args.rate:g}), "
            f"viewer CPU {100 * r['cpu_share']:.1f} %, "
            f"meshcat server CPU {100 * (r['server_cpu_share'] or 0):.1f} %, "
            f"scene ready to first robot {r['first_robot_drawn_s']:.2f} s, "
            f"launch to first robot {r['launch_to_first_robot_s']} s, "
            f"load {r['load_average_1min']:.1f}"
        )
    suffix = "_moving" if args.moving else ""
    default = REPO / "out" / f"viewer_measure_{args.rate:g}hz{suffix}.json"
    out = Path(args.out or default)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(
        json.dumps({"rate": args.rate, "moving": args.moving, "cases": results}, indent=2)
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
