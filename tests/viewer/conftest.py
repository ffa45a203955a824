from __future__ import annotations

from pathlib import Path

import pytest

from shared.ds import FitOptions, fit, load_demos
from shared.ds.model import StableDS
from shared.launch.environment import REPO

PINGPONG = REPO / "examples" / "pingpong_3d.csv"


@pytest.fixture(scope="session")
def pingpong_model(tmp_path_factory: pytest.TempPathFactory) -> tuple[StableDS, Path]:
    """A real 3-D model (the bundled ping-pong strokes), fitted once, and its file."""
    model = fit(load_demos(PINGPONG), FitOptions(random_state=0, k_max=5))
    path = tmp_path_factory.mktemp("model") / "pingpong.json"
    model.save(path)
    return model, path
