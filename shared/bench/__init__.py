"""The benchmarks behind `attractor bench NAME`: one module per single-module bench, one
sub-package per family (`tasks`, `runtime`, `systems`) with its entry in `main`;
`results` renders the results pages from their JSON (`attractor bench report`).

Each entry module provides `register(subparsers)` adding its own subcommand. Benchmarks
are not tests: they report figures (and ratios against a baseline run side by side).
"""

from __future__ import annotations

# `attractor bench NAME` -> the module under shared.bench that registers it.
BENCHES: dict[str, str] = {
    "runtime": "runtime.main",
    "lasa": "lasa",
    "bus": "bus",
    "systems": "systems.main",
    "dmp": "dmp",
    "kinematics": "kinematics",
    "sim": "sim",
    "trainer": "trainer",
    "tasks": "tasks.main",
    "soak": "soak.main",
    "controller-step": "runtime.controller_step",
    "profile-tick": "runtime.profile_tick",
    "report": "results.main",  # not a measurement: the results pages from the others' JSON
}
