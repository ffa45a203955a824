"""Files the command-line tests start from: demonstrations, a fitted model, an MCAP log."""

import json
from pathlib import Path

import numpy as np
import pytest

from shared.bus.mcap_log import LogWriter
from shared.ds import Demonstration, FitOptions, fit
from shared.ds.demos import save_demos


def converging_demos() -> list[Demonstration]:
    """Three 2-D motions from negative starts to the origin (as the ping-pong data)."""
    t = np.linspace(0.0, 3.0, 60)
    demos = []
    for label, start in enumerate([(-5.0, 3.0), (-4.0, -2.0), (-6.0, 1.0)]):
        decay = np.exp(-1.5 * t)[:, None]
        bend = np.column_stack([np.zeros_like(t), 0.5 * np.sin(np.pi * t / 3)])
        demos.append(Demonstration(t=t, x=np.array(start) * decay + bend, label=label))
    return demos


@pytest.fixture(scope="session")
def learned(tmp_path_factory) -> dict:
    """A valid demonstrations CSV, model file (as text and dict) and MCAP log."""
    folder = tmp_path_factory.mktemp("learned")
    demos = converging_demos()
    save_demos(folder / "demos.csv", demos)
    options = FitOptions(k_max=3, check_region=False, select_k=False, tracking_tolerance=None)
    model = fit(demos, options)
    writer = LogWriter(folder / "log.mcap")
    writer.finish()
    return {
        "demos": (folder / "demos.csv").read_bytes(),
        "model": model.to_dict(),
        "mcap": (folder / "log.mcap").read_bytes(),
    }


@pytest.fixture
def workdir(tmp_path, monkeypatch, learned) -> Path:
    """A folder (the current directory) holding demos.csv, model.json and log.mcap."""
    (tmp_path / "demos.csv").write_bytes(learned["demos"])
    (tmp_path / "model.json").write_text(json.dumps(learned["model"]))
    (tmp_path / "log.mcap").write_bytes(learned["mcap"])
    monkeypatch.chdir(tmp_path)
    for name in list(__import__("os").environ):
        if name.startswith("ATTRACTOR_"):
            monkeypatch.delenv(name)
    return tmp_path
