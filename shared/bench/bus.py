"""`attractor bench bus`: hop latency between two processes, recorder throughput.

Real processes on loopback: a hub (`attractor bus`), a sink process that timestamps each
typed message on arrival, and the recorder service. Latency is one way, publisher stamp
to the subscriber's typed callback (the same wall clock: one machine). Throughput is
messages published as fast as the publisher can (congestion control BLOCK) until all of
them are in the MCAP file, checked message by message (zero loss or the bench fails).

Helper role, run by the bench itself: `python -m shared.bench.bus sink KEY COUNT OUT.json`.
"""

from __future__ import annotations

import argparse
import json
import signal
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

from shared.cli.paths import check_files
from shared.files import write_json


def _percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(q * (len(ordered) - 1))))]


def _count_messages(path: Path) -> int:
    from mcap.reader import NonSeekingReader

    count = 0
    try:
        with open(path, "rb") as f:
            for _ in NonSeekingReader(f).iter_messages(log_time_order=False):
                count += 1
    except Exception:  # a file being written ends mid-chunk: count what is complete
        pass
    return count


def _wait_until_written(path: Path, count: int, t0: float, timeout_s: float = 120) -> float:
    """When the file last grew, once it holds `count` messages (or the timeout)."""
    # Watch the size (cheap) and parse the file only when it has stopped growing for a
    # few flush intervals, so that the bench does not steal the recorder's CPU.
    last_size, last_growth = -1, time.monotonic()
    while time.monotonic() < t0 + timeout_s:
        size = path.stat().st_size if path.exists() else 0
        now = time.monotonic()
        if size != last_size:
            last_size, last_growth = size, now
        elif now - last_growth > 0.4 and _count_messages(path) >= count:
            return last_growth
        time.sleep(0.02)
    return time.monotonic()


def _latency(bus, supervisor, count: int) -> dict[str, float]:
    from shared.bus.lifecycle import wait_for_services
    from shared.bus.messages import JointVelocityCommand

    key = bus.keys.command("bench_latency")
    out = supervisor.log_dir / "latency.json"
    sink = supervisor.spawn(
        ["-m", "shared.bench.bus", "sink", key, str(count), str(out)], None, "sink"
    )
    try:
        if not wait_for_services(bus, ["bench-sink"], timeout_s=30):
            raise RuntimeError("the sink process did not come up")
        publisher = bus.publisher(key)
        for _ in range(count):
            message = JointVelocityCommand(
                header=publisher.header(), names=["a"] * 7, velocities=[0.1] * 7, state_stamp_ns=0
            )
            publisher.put(message)
            time.sleep(0.001)  # a 1 kHz control rate, not a burst
        sink.wait(30)
    finally:
        if sink.poll() is None:
            sink.stop(signal.SIGKILL, None)
    latencies_us = json.loads(out.read_text())["latencies_us"]
    return {
        "messages": count,
        "received": len(latencies_us),
        "p50_us": _percentile(latencies_us, 0.50),
        "p99_us": _percentile(latencies_us, 0.99),
        "max_us": max(latencies_us),
        "mean_us": statistics.fmean(latencies_us),
    }


def _throughput(bus, supervisor, count: int) -> dict[str, float]:
    from shared.bus.lifecycle import wait_for_services
    from shared.bus.mcap_log import read_log
    from shared.bus.messages import JointVelocityCommand

    log = supervisor.log_dir / "throughput.mcap"
    recorder = supervisor.spawn(
        ["-m", "services.recorder", "--out", str(log), "--flush-interval", "0.1"],
        None,
        "recorder",
    )
    try:
        if not wait_for_services(bus, ["recorder"], timeout_s=30):
            raise RuntimeError("the recorder did not come up")
        publisher = bus.publisher(bus.keys.command("bench_throughput"))
        # Serialise first: the figure is the bus and the recorder, not pydantic in the
        # publisher.
        payloads = [
            JointVelocityCommand(
                header=publisher.header(), names=["a"] * 7, velocities=[0.1] * 7, state_stamp_ns=0
            )
            .model_dump_json()
            .encode()
            for _ in range(count)
        ]
        t0 = time.monotonic()
        for payload in payloads:
            publisher.put_raw(payload)
        published_s = time.monotonic() - t0
        on_disk_s = _wait_until_written(log, count, t0) - t0
        recorder.stop(signal.SIGTERM, 10)
    finally:
        if recorder.poll() is None:
            recorder.stop(signal.SIGKILL, None)
    messages, report = read_log(log)
    seqs = [m.message.header.seq for m in messages if m.message is not None]
    lost = count - len(messages)
    return {
        "messages": count,
        "recorded": len(messages),
        "lost": lost,
        "in_order": seqs == list(range(count)),
        "complete_file": not report.damaged,
        "publish_msgs_per_s": count / published_s,
        "recorder_msgs_per_s": count / on_disk_s,
        "file_bytes": log.stat().st_size,
    }


def measure(quick: bool) -> dict:
    """Hop latency and recorder throughput, on a hub of their own."""
    from shared.bus.session import Bus
    from shared.bus.settings import BusSettings
    from shared.launch.environment import REPO, child_env
    from shared.launch.ports import free_endpoint
    from shared.launch.supervisor import Supervisor

    lat_n, rec_n = (500, 5000) if quick else (3000, 30000)
    endpoint = free_endpoint()
    env = child_env(endpoint, isolated=True, ATTRACTOR_LOG_LEVEL="WARNING")
    with tempfile.TemporaryDirectory(prefix="bench-bus-") as tmp:
        supervisor = Supervisor(env, cwd=REPO, log_dir=Path(tmp))
        hub = supervisor.spawn(["-m", "shared.cli", "bus"], None, "hub")
        try:
            with Bus.open(BusSettings(connect=[endpoint], hub_fallback=False)) as bus:
                latency = _latency(bus, supervisor, lat_n)
                throughput = _throughput(bus, supervisor, rec_n)
        finally:
            hub.stop(signal.SIGTERM, 10)
            supervisor.kill_all()
    return {"quick": quick, "latency": latency, "recorder": throughput}


def ok(result: dict) -> bool:
    """Every message arrived, every one was recorded, in order."""
    latency, throughput = result["latency"], result["recorder"]
    return (
        latency["received"] == latency["messages"]
        and throughput["lost"] == 0
        and throughput["in_order"]
    )


def run(args: argparse.Namespace) -> int:
    check_files(outputs={"--json": args.json})
    from shared.cli.bus_options import setup_logging

    setup_logging("WARNING")
    result = measure(args.quick)
    latency, throughput = result["latency"], result["recorder"]
    print("bus hop latency (one way, typed, 1 kHz, two processes)")
    print(f"  messages {latency['received']}/{latency['messages']}")
    print(
        f"  p50 {latency['p50_us']:8.1f} us   p99 {latency['p99_us']:8.1f} us   "
        f"max {latency['max_us']:8.1f} us"
    )
    print("recorder throughput (publisher flat out, BLOCK)")
    print(
        f"  recorded {throughput['recorded']}/{throughput['messages']}  lost "
        f"{throughput['lost']}  in order {throughput['in_order']}"
    )
    print(
        f"  publish {throughput['publish_msgs_per_s']:9.0f} msg/s   on disk "
        f"{throughput['recorder_msgs_per_s']:9.0f} msg/s   file {throughput['file_bytes']} B"
    )
    if args.json:
        write_json(args.json, result, indent=2, newline=False)
    return 0 if ok(result) else 1


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("bus", help="bus hop latency and recorder throughput")
    parser.add_argument("--quick", action="store_true", help="a short run, same output")
    parser.add_argument("--json", help="write the figures as JSON")
    parser.set_defaults(handler=run)


def _sink(key: str, count: int, out: str) -> int:
    """Helper process: timestamps `count` typed messages on arrival, then writes them."""
    from shared.bus.lifecycle import ServiceContext, run_service

    latencies_us: list[float] = []
    done = threading.Event()

    def on_message(message) -> None:
        latencies_us.append((time.time_ns() - message.header.stamp_ns) / 1000)
        if len(latencies_us) >= count:
            done.set()

    def body(ctx: ServiceContext) -> None:
        subscriber = ctx.bus.subscribe(key, on_message)
        ctx.ready()
        while not (done.wait(0.1) or ctx.stop.is_set()):
            pass
        subscriber.undeclare()
        write_json(out, {"latencies_us": latencies_us}, indent=None, newline=False)

    return run_service("bench-sink", body, ready_at_start=False)


if __name__ == "__main__":
    if len(sys.argv) == 5 and sys.argv[1] == "sink":
        sys.exit(_sink(sys.argv[2], int(sys.argv[3]), sys.argv[4]))
    raise SystemExit("usage: python -m shared.bench.bus sink KEY COUNT OUT.json")
