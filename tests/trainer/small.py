"""Small demonstration sets and options that keep the trainer's fits to a fraction of a second."""

from __future__ import annotations

from pathlib import Path

from shared.ds import Demonstration, FitOptions, RegionOptions, load_demos

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SSHAPE = EXAMPLES / "sshape_2d.csv"


def sshape(n_demos: int = 2) -> list[Demonstration]:
    return load_demos(SSHAPE)[:n_demos]


def quick_options() -> FitOptions:
    return FitOptions(k_max=4, restarts=1, region=RegionOptions(mesh_per_dim=4, max_steps=300))


def demos_json(demos: list[Demonstration], name: str = "sshape") -> dict:
    """The `POST /v1/datasets` body of a demonstration set."""
    return {"name": name, "demos": [{"t": d.t.tolist(), "x": d.x.tolist()} for d in demos]}
