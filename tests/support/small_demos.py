"""Small demonstration sets and options that keep the trainer's fits to a fraction of a second."""

from __future__ import annotations

from shared.bench.trainer import QUICK
from shared.ds import Demonstration, FitOptions, load_demos
from shared.launch.environment import REPO

EXAMPLES = REPO / "examples"
SSHAPE = EXAMPLES / "sshape_2d.csv"


def sshape(n_demos: int = 2) -> list[Demonstration]:
    return load_demos(SSHAPE)[:n_demos]


def quick_options() -> FitOptions:
    """The bench trainer's quick fits (`shared.bench.trainer.QUICK`): a coarse region
    check, K up to 6 and two restarts."""
    return FitOptions.from_dict(QUICK)


def quick_options_json() -> dict:
    """quick_options as a request body's `options`."""
    return quick_options().model_dump(mode="json")


def slow_options_json() -> dict:
    """A fit of tens of seconds that reports often: every K up to 25 is tried (the path
    tolerance is out of reach), each checked on a dense mesh."""
    return {
        "k_max": 25,
        "select_k": False,
        "tracking_tolerance": 1e-4,
        "region": {"mesh_per_dim": 30, "interior": True, "max_starts": 10000},
    }


def demos_json(demos: list[Demonstration], name: str = "sshape") -> dict:
    """The `POST /v1/datasets` body of a demonstration set."""
    return {"name": name, "demos": [{"t": d.t.tolist(), "x": d.x.tolist()} for d in demos]}


def demos_csv(demos: list[Demonstration]) -> str:
    d = demos[0].dim
    lines = [",".join(["demo", "t", *[f"x{i + 1}" for i in range(d)]])]
    for index, demo in enumerate(demos):
        for t, x in zip(demo.t, demo.x, strict=True):
            lines.append(",".join([str(index), repr(float(t)), *(repr(float(v)) for v in x)]))
    return "\n".join(lines) + "\n"
