"""The model the loop benches drive with: the paper's task of an arm, learned in the
target's frame as the controller's tests learn it (`shared.bench.arms`).

Fitting the iCub's task takes 15-30 s here, more than the whole `--quick` budget, so the
fitted model is kept in the cache directory under a key made of the fitting code, the
task code and the options: any change to them fits afresh.
"""

from __future__ import annotations

import hashlib
import time
from pathlib import Path

SHARED = Path(__file__).resolve().parents[2]  # the `shared` package, checkout or installed
# What the fitted model depends on: the learning core, the task generator, the recipe.
SOURCES = ("ds", "robots", "bench/arms.py", "bench/runtime/task_model.py")


def source_key(arm: str) -> str:
    digest = hashlib.sha256(arm.encode())
    for name in SOURCES:
        root = SHARED / name
        for path in sorted(root.rglob("*.py")) if root.is_dir() else [root]:
            digest.update(path.relative_to(SHARED).as_posix().encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def task_model(arm: str, cache: Path) -> tuple[Path, float | None]:
    """The model file and the seconds its fit took now (None: it came from the cache)."""
    from shared.bench.arms import ArmTask

    path = cache / "bench" / f"{arm}-task-model-{source_key(arm)}.json"
    if path.exists():
        return path, None
    start = time.perf_counter()
    model = ArmTask.of(arm).learn()
    seconds = time.perf_counter() - start
    model.save(path)  # atomically: never a half-written model under the final name
    return path, seconds
