"""`attractor bench sim` runs and reports its figures (a smoke test, not a timing test)."""

from __future__ import annotations

from shared.bench.sim import camera_error, physics_only


def test_physics_figures_and_camera_errors_are_reported():
    figures = physics_only("hoap3", ticks=100)
    assert figures["physics_steps_per_s"]["best"] >= figures["physics_steps_per_s"]["median"] > 0
    camera = camera_error(frames=3)
    assert set(camera) == {"0.5 m", "1 m", "1.5 m"}
    assert all(0 <= c["mean_error_mm"] <= c["max_error_mm"] < 10 for c in camera.values())
