"""Each service's resident memory over a long run: sampled by pid (its process and every
descendant, from /proc through psutil), and judged against a stated bound.

The bound: after the warm-up, a service's linear-fit growth stays under
`GROWTH_MB_PER_H`, and its end RSS is within `GROWTH_SHARE` of its start. A service
restarted or gone during the run is not judged (its figures are of more than one process).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from shared.launch.processes import service_pids, tree_rss

GROWTH_MB_PER_H = 20.0  # the linear fit's slope after the warm-up
GROWTH_SHARE = 0.10  # end RSS over start RSS, minus one
MB = 1024 * 1024


@dataclass
class MemoryTrace:
    """RSS samples of `attractor up`'s services (each with its descendants) and of the
    `up` process itself (alone), by service name."""

    launcher_pid: int
    t0: float = field(default_factory=time.monotonic)
    times_s: list[float] = field(default_factory=list)
    mb: dict[str, list[float | None]] = field(default_factory=dict)
    pids: dict[str, list[int]] = field(default_factory=dict)  # every pid seen per service

    def sample(self) -> dict[str, float | None]:
        """One sample of every service: MB, or None for a service not running now."""
        pids = {"up": self.launcher_pid, **service_pids(self.launcher_pid)}
        now = time.monotonic() - self.t0
        row: dict[str, float | None] = {}
        for name, pid in pids.items():
            seen = self.pids.setdefault(name, [])
            if pid not in seen:
                seen.append(pid)
            # `up` alone: its descendants are the services, each sampled on its own.
            rss = tree_rss(pid, children=name != "up")
            row[name] = None if rss is None else rss / MB
        for name in set(self.mb) | set(row):
            column = self.mb.setdefault(name, [None] * len(self.times_s))
            column.append(row.get(name))
        self.times_s.append(now)
        return row

    def figures(self, warm_up_s: float) -> dict[str, dict]:
        """Per service: start (first sample after the warm-up), end, max, growth."""
        return {
            name: _service(self.times_s, column, warm_up_s, self.pids.get(name, []))
            for name, column in sorted(self.mb.items())
        }

    def series(self) -> dict:
        """The samples as the JSON keeps them (for the plot): seconds and MB per service."""
        return {
            "t_s": [round(t, 1) for t in self.times_s],
            "mb": {
                name: [None if v is None else round(v, 2) for v in column]
                for name, column in sorted(self.mb.items())
            },
        }


def _service(times: list[float], column: list[float | None], warm_up_s: float, pids) -> dict:
    points = [(t, v) for t, v in zip(times, column, strict=True) if v is not None]
    after = [(t, v) for t, v in points if t >= warm_up_s]
    out: dict = {"pids": list(pids), "samples": len(points), "samples_judged": len(after)}
    if len(after) < 3:
        return out | {"pass": None, "note": "fewer than 3 samples after the warm-up"}
    t = np.array([p[0] for p in after])
    v = np.array([p[1] for p in after])
    slope_mb_per_s = float(np.polyfit(t, v, 1)[0]) if np.ptp(t) > 0 else 0.0
    start, end = float(v[0]), float(v[-1])
    growth_share = (end - start) / start if start > 0 else None
    out |= {
        "start_mb": round(start, 2),
        "end_mb": round(end, 2),
        "max_mb": round(float(max(p[1] for p in points)), 2),
        "growth_mb": round(end - start, 2),
        "growth_share": None if growth_share is None else round(growth_share, 4),
        "growth_mb_per_h": round(slope_mb_per_s * 3600, 2),
        "judged_s": round(float(np.ptp(t)), 1),
    }
    missing = sum(1 for tt, vv in zip(times, column, strict=True) if tt >= warm_up_s and vv is None)
    if len(pids) > 1 or missing:
        return out | {"pass": None, "note": f"{len(pids)} processes, {missing} samples missing"}
    ok = out["growth_mb_per_h"] < GROWTH_MB_PER_H and (growth_share or 0.0) < GROWTH_SHARE
    return out | {"pass": ok}
