"""Streamlines, region C and demonstrations of a real fitted model, in model coordinates."""

from __future__ import annotations

import numpy as np

from shared.ds import Demonstration, FitOptions, fit
from shared.viewer.field import box_segments, face_seeds, region_box, streamlines
from shared.viewer.model_source import field_drawing, load_demo_paths
from shared.viewer.transforms import apply, model_to_world, pose_matrix
from tests.viewer.conftest import PINGPONG


def test_box_segments_are_the_twelve_edges() -> None:
    lower, upper = np.array([0.0, 0.0, 0.0]), np.array([1.0, 2.0, 3.0])
    pairs = box_segments(lower, upper).reshape(12, 2, 3)
    lengths = sorted(np.linalg.norm(pairs[:, 1] - pairs[:, 0], axis=1))
    assert lengths == [1.0] * 4 + [2.0] * 4 + [3.0] * 4


def test_face_seeds_lie_on_the_faces() -> None:
    lower, upper = np.array([-1.0, -1.0, -1.0]), np.array([1.0, 2.0, 3.0])
    seeds = face_seeds(lower, upper, per_side=3)
    assert seeds.shape == (6 * 9, 3)
    on_face = np.isclose(seeds, lower).any(axis=1) | np.isclose(seeds, upper).any(axis=1)
    assert on_face.all()


def test_streamlines_of_a_fitted_model_reach_its_attractor(pingpong_model) -> None:
    model, _ = pingpong_model
    lower, upper = region_box(model)
    lines = streamlines(model, lower, upper)
    assert len(lines.paths) == 54
    ends = np.array([p[-1] for p in lines.paths])
    reached = np.linalg.norm(ends - model.attractors[0], axis=1) < 1e-9
    assert reached.mean() > 0.9  # region C was verified: (nearly) every start converges
    segments = lines.segments()
    assert segments.shape[0] % 2 == 0 and segments.shape[1] == 3


def test_field_drawing_with_and_without_demonstrations(pingpong_model) -> None:
    model, _ = pingpong_model
    demos = load_demo_paths(PINGPONG)
    drawn = field_drawing(model, "pingpong@1", demos)
    assert drawn.region is not None and drawn.region.shape == (24, 3)
    assert len(drawn.demos) == len(demos) and drawn.note == ""
    assert len(drawn.streamlines) > 0
    without = field_drawing(model, "pingpong@1", None)
    assert without.demos == [] and "demonstrations" in without.note


def test_a_2d_model_is_not_drawn_but_named() -> None:
    t = np.linspace(0, 1, 50)
    demos = [Demonstration(t=t, x=np.c_[(1 - t) * s, (1 - t) * (1 + s)]) for s in (0.8, 1.0, 1.2)]
    model = fit(demos, FitOptions(random_state=0, k_max=3, select_k=False))
    drawn = field_drawing(model, "flat@1", None)
    assert len(drawn.streamlines) == 0 and drawn.region is None
    assert "2-D" in drawn.note


def test_model_to_world_puts_the_attractor_on_the_target() -> None:
    target = pose_matrix((0.4, 0.2, 0.5), (0.0, 0.0, np.sin(0.4), np.cos(0.4)))
    origin = np.array([0.01, -0.02, 0.03])
    T = model_to_world(target, origin)
    np.testing.assert_allclose(apply(T, origin), [0.4, 0.2, 0.5], atol=1e-12)
    # A unit step along the model's x is the target's x axis in the world.
    np.testing.assert_allclose(
        apply(T, origin + [1, 0, 0]) - [0.4, 0.2, 0.5], target[:3, 0], atol=1e-12
    )
