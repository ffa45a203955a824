"""The target's frame, the model's read-out in it, region C, confidence and the fallback."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from shared.control import DSPolicy, InvalidPoseError, TargetFrame, UnsuitableModelError
from shared.control.policy import limit_speed
from shared.ds import Demonstration, FitOptions, fit
from tests.support.reaching import DEMO_START, OFFSET_ATTRACTOR


def test_frame_round_trip_and_rotation() -> None:
    q = Rotation.from_euler("z", 90, degrees=True).as_quat()
    frame = TargetFrame.from_pose(np.array([1.0, 2.0, 3.0]), q)
    world = np.array([[1.0, 3.0, 3.0], [0.0, 0.0, 0.0]])
    local = frame.to_local(world)
    np.testing.assert_allclose(local[0], [1.0, 0.0, 0.0], atol=1e-12)  # +y world is +x local
    np.testing.assert_allclose(frame.to_world(local), world, atol=1e-12)
    np.testing.assert_allclose(
        frame.velocity_to_world([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0], atol=1e-12
    )


@pytest.mark.parametrize(
    ("position", "quaternion", "message"),
    [
        ([0.0, np.nan, 0.0], [0, 0, 0, 1], "non-finite"),
        ([0.0, 0.0, 0.0], [0, 0, 0, 0], "norm 0"),
        ([0.0, 0.0, 0.0], [0, 0, 1, 1], "norm 1.414"),
    ],
)
def test_invalid_poses_are_refused_with_the_reason(position, quaternion, message) -> None:
    with pytest.raises(InvalidPoseError, match=message):
        TargetFrame.from_pose(np.array(position), np.array(quaternion, dtype=float))


def test_model_velocity_in_the_target_frame_drives_to_the_origin(reach_model) -> None:
    policy = DSPolicy(reach_model, "reach@1")
    starts = DEMO_START + np.array([[0.0, 0.0, 0.0], [0.02, -0.02, 0.01]])
    out = policy.evaluate(starts)
    assert out.usable.all() and not out.fallback.any()
    np.testing.assert_allclose(out.velocity, reach_model.velocity(starts))
    assert np.all(np.einsum("ij,ij->i", out.velocity, -starts) > 0)  # toward the target


def test_an_attractor_off_the_origin_is_the_goal_in_the_target_frame(offset_model) -> None:
    np.testing.assert_allclose(offset_model.attractors_[0], OFFSET_ATTRACTOR)
    policy = DSPolicy(offset_model, "offset@1")
    np.testing.assert_allclose(policy.goal, OFFSET_ATTRACTOR)
    start = OFFSET_ATTRACTOR + DEMO_START
    out = policy.evaluate(np.array([OFFSET_ATTRACTOR, start]))
    # The model is read as trained: its input is the target-frame position itself.
    np.testing.assert_allclose(
        out.velocity, offset_model.velocity(np.array([OFFSET_ATTRACTOR, start]))
    )
    assert np.linalg.norm(out.velocity[0]) < 5e-3  # m/s: only the other components' leak
    assert out.velocity[1] @ (OFFSET_ATTRACTOR - start) > 0


def test_outside_region_c_stop_holds_and_fallback_heads_for_the_target(reach_model) -> None:
    far = np.array([[0.0, -0.6, 0.5]])  # beyond the verified box; the goal is the origin
    stop = DSPolicy(reach_model, "reach@1", outside="stop").evaluate(far)
    assert not stop.inside[0] and not stop.fallback[0]
    np.testing.assert_array_equal(stop.velocity, 0.0)
    fallback = DSPolicy(reach_model, "reach@1", outside="fallback").evaluate(far)
    assert fallback.fallback[0]
    v = fallback.velocity[0]
    assert v @ -far[0] > 0.9 * np.linalg.norm(v) * np.linalg.norm(far[0])  # nearly straight


def test_below_the_confidence_threshold_counts_as_outside(reach_model) -> None:
    strict = DSPolicy(reach_model, "reach@1", outside="stop", confidence_threshold=1e6)
    out = strict.evaluate(DEMO_START[None])
    assert out.inside[0] and not out.confident[0] and not out.usable[0]


def test_a_model_that_is_not_three_dimensional_is_refused() -> None:
    t = np.linspace(0, 1, 50)
    demos = [
        Demonstration(t=t, x=np.c_[(1 - t) * a, (1 - t) * b])
        for a, b in [(1, 0.2), (0.8, 0.4), (1.1, 0.1)]
    ]
    model = fit(demos, FitOptions(k_max=2, select_k=False, random_state=0))
    with pytest.raises(UnsuitableModelError, match="dimension 2; a Cartesian task needs 3"):
        DSPolicy(model, "planar@1")


def test_speed_factor_then_clamp_keeps_the_direction() -> None:
    V = np.array([[0.3, 0.4, 0.0], [0.01, 0.0, 0.0]])
    out = limit_speed(V, 2.0, 0.5)
    np.testing.assert_allclose(np.linalg.norm(out, axis=1), [0.5, 0.02])
    np.testing.assert_allclose(out[0] / 0.5, V[0] / 0.5)


def test_back_inside_only_well_within_region_c(reach_model) -> None:
    policy = DSPolicy(reach_model, "reach@1", outside="fallback")
    lower, upper = policy.region
    # Just inside the upper y face: inside for a state that was inside, not yet for one
    # coming back from outside (else model and fallback could take turns at the face).
    x = 0.5 * (lower + upper)
    x[1] = upper[1] - 0.02 * (upper[1] - lower[1])
    X = x[None]
    assert policy.evaluate(X).usable[0]
    strict = policy.evaluate(X, strict=np.array([True]))
    assert not strict.inside[0] and strict.fallback[0]
