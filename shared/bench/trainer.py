"""`attractor bench trainer`: jobs per minute, and /healthz latency while two jobs run.

A real trainer process (`python -m services.trainer`, the default process pool sized to
the cores) on a fresh data directory and a bus endpoint of its own:
- throughput: N small fits (2 LASA S-shape demonstrations, K <= 4, a 4x4 region mesh,
  plot included) submitted at once; jobs per minute = N / (last finished - first
  submitted);
- responsiveness: two long fits running (one per core), /healthz polled over one
  keep-alive connection every 20 ms; p50, p99 and max of the round trip, beside the same
  with no job running (first, the baseline).
"""

from __future__ import annotations

import argparse
import os
import signal
import statistics
import tempfile
import time
from pathlib import Path

from shared.files import write_json

# A coarse region check; up to K 6 with two restarts: at K 4 the fits of these S-shape
# demonstrations have a stable spurious attractor that the Newton check refuses.
QUICK = {"k_max": 6, "restarts": 2, "region": {"mesh_per_dim": 4, "max_steps": 300}}
# Every K up to 25 is tried (the path tolerance is out of reach), each on a dense mesh.
SLOW = {
    "k_max": 25,
    "select_k": False,
    "tracking_tolerance": 1e-4,
    "region": {"mesh_per_dim": 30, "interior": True, "max_starts": 10000},
}


def _dataset(n_demos: int, name: str) -> dict:
    from shared.ds import load_demos
    from shared.launch.environment import REPO

    demos = load_demos(REPO / "examples" / "sshape_2d.csv")[:n_demos]
    return {"name": name, "demos": [{"t": d.t.tolist(), "x": d.x.tolist()} for d in demos]}


def _percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(q * (len(ordered) - 1))))]


def _wait(http, job_ids: list[str], until, timeout_s: float = 600) -> list[dict]:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        jobs = [http.get(f"/v1/jobs/{j}").json() for j in job_ids]
        if all(until(job) for job in jobs):
            return jobs
        time.sleep(0.05)
    raise RuntimeError(f"jobs not done in {timeout_s} s: {[j['status'] for j in jobs]}")


def _finished(job: dict) -> bool:
    return job["status"] in ("succeeded", "failed", "cancelled")


def _throughput(http, dataset_id: str, count: int) -> dict:
    body = {"dataset_id": dataset_id, "model_name": "bench", "options": QUICK}
    t0 = time.monotonic()
    ids = [http.post("/v1/jobs", json=body).json()["id"] for _ in range(count)]
    jobs = _wait(http, ids, _finished)
    elapsed = time.monotonic() - t0
    succeeded = sum(job["status"] == "succeeded" for job in jobs)
    return {
        "jobs": count,
        "succeeded": succeeded,
        "seconds": round(elapsed, 2),
        "jobs_per_minute": round(60 * count / elapsed, 1),
    }


def _healthz(http, seconds: float) -> dict:
    """/healthz every 20 ms for `seconds`: round-trip p50, p99 and max."""
    latencies_ms: list[float] = []
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        t0 = time.perf_counter()
        assert http.get("/healthz").status_code == 200
        latencies_ms.append((time.perf_counter() - t0) * 1000)
        time.sleep(0.02)
    return {
        "requests": len(latencies_ms),
        "p50_ms": round(statistics.median(latencies_ms), 2),
        "p99_ms": round(_percentile(latencies_ms, 0.99), 2),
        "max_ms": round(max(latencies_ms), 2),
    }


def _healthz_while_two_jobs_run(http, dataset_id: str, seconds: float) -> dict:
    body = {"dataset_id": dataset_id, "model_name": "slow", "options": SLOW}
    ids = [http.post("/v1/jobs", json=body).json()["id"] for _ in range(2)]
    _wait(http, ids, lambda job: job["status"] == "running" and job["progress"]["decisions"])
    figures = _healthz(http, seconds)
    still_running = [http.get(f"/v1/jobs/{j}").json()["status"] for j in ids]
    for job_id in ids:
        http.delete(f"/v1/jobs/{job_id}")
    return {**figures, "jobs_running_at_end": still_running.count("running")}


def measure(count: int, seconds: float) -> dict:
    """A trainer process of its own: `count` small fits, then /healthz for `seconds`."""
    import httpx

    from shared.launch.environment import REPO, child_env
    from shared.launch.ports import free_endpoint, free_port
    from shared.launch.supervisor import Supervisor

    port = free_port()
    env = child_env(free_endpoint(), isolated=True, ATTRACTOR_LOG_LEVEL="WARNING")
    with tempfile.TemporaryDirectory() as data:
        supervisor = Supervisor(env, cwd=REPO, log_dir=Path(data))
        command = ["-m", "services.trainer", "--port", str(port)]
        command += ["--data-dir", str(Path(data) / "registry"), "--max-queued", str(count)]
        proc = supervisor.spawn(command, None, "trainer")
        try:
            http = httpx.Client(base_url=f"http://127.0.0.1:{port}", timeout=30)
            deadline = time.monotonic() + 60
            while True:
                try:
                    ready = http.get("/readyz")
                    if ready.status_code == 200:
                        break
                except httpx.HTTPError:
                    pass
                if time.monotonic() > deadline or proc.poll() is not None:
                    raise RuntimeError("the trainer did not become ready")
                time.sleep(0.1)
            small = http.post("/v1/datasets", json=_dataset(2, "small")).json()["id"]
            large = http.post("/v1/datasets", json=_dataset(4, "large")).json()["id"]
            result = {
                "executor": ready.json()["executor"],
                "cores": os.cpu_count(),
                "healthz_idle": _healthz(http, seconds),  # the baseline: no job running
                "throughput": _throughput(http, small, count),
                "healthz_while_two_jobs_run": _healthz_while_two_jobs_run(http, large, seconds),
            }
        finally:
            proc.stop(signal.SIGTERM, 10)
            supervisor.kill_all()
    return result


def run(args: argparse.Namespace) -> int:
    count = 6 if args.quick else 20
    seconds = 5.0 if args.quick else 15.0
    result = measure(count, seconds)
    t, h = result["throughput"], result["healthz_while_two_jobs_run"]
    print(f"trainer ({result['executor']}, {result['cores']} cores)")
    print(
        f"  throughput: {t['jobs']} small fits in {t['seconds']} s ="
        f" {t['jobs_per_minute']} jobs/min ({t['succeeded']} succeeded)"
    )
    print(
        f"  /healthz while two jobs run: {h['requests']} requests, p50 {h['p50_ms']} ms,"
        f" p99 {h['p99_ms']} ms, max {h['max_ms']} ms"
    )
    idle = result["healthz_idle"]
    print(
        f"  /healthz with no job running: {idle['requests']} requests, p50 {idle['p50_ms']} ms,"
        f" p99 {idle['p99_ms']} ms, max {idle['max_ms']} ms"
    )
    if args.json:
        write_json(args.json, result, indent=2, newline=False)
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "trainer", help="trainer jobs per minute and /healthz latency under load"
    )
    parser.add_argument("--quick", action="store_true", help="a short run, same output")
    parser.add_argument("--json", help="write the figures as JSON")
    parser.set_defaults(handler=run)
