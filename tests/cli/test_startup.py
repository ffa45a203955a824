"""Every `attractor` start builds the whole parser (each service is `attractor <service>`):
building it must not import the learning core, the control loop or the simulator."""

from __future__ import annotations

import subprocess
import sys

from shared.launch.environment import REPO

HEAVY = ("shared.control", "shared.ds.learn", "sklearn", "scipy", "pybullet", "zenoh")


def test_building_the_parser_imports_nothing_heavy() -> None:
    code = (
        "import sys; from shared.cli.main import build_parser; build_parser(); "
        f"print(sorted(m for m in {HEAVY!r} if m in sys.modules))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "[]"
