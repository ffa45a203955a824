"""The controller reads models; it must not pay for the training code at start-up."""

from __future__ import annotations

import subprocess
import sys

from shared.launch.environment import REPO


def test_the_loop_imports_no_training_code() -> None:
    code = (
        "import sys, shared.control, shared.distribution, services.controller.loop, "
        "services.controller.models; "
        "print(sorted(m for m in ('sklearn', 'shared.ds.learn') if m in sys.modules))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "[]"
