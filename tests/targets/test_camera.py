"""The simulated camera finds a ball about 1 m away within 1 cm."""

from __future__ import annotations

import numpy as np
import pytest

from shared.robots.scene import SceneObject
from shared.targets.blob import BallNotFoundError
from shared.targets.camera import PinholeCamera
from shared.targets.camera_tracker import CameraTracker

BALL = SceneObject(
    name="ball", shape="sphere", size=(0.02,), position=(0.0, 0.0, 0.3), colour=(1, 0.5, 0, 1)
)
OTHER = SceneObject(
    name="box", shape="box", size=(0.3, 0.3, 0.2), position=(0.3, 0.3, 0.1), colour=(0, 0, 1, 1)
)


@pytest.fixture
def tracker():
    camera = PinholeCamera(position=(0.0, -1.0, 0.3), target=(0.0, 0.0, 0.3))
    t = CameraTracker([OTHER, BALL], "ball", camera)
    yield t
    t.close()


def test_a_ball_1_m_from_the_camera_is_found_within_1_cm(tracker):
    rng = np.random.default_rng(0)
    errors = []
    for _ in range(12):
        # 1 m away (+-5 cm), anywhere in the middle two-thirds of the image
        ball = np.array([0.0, 0.0, 0.3]) + rng.uniform(-1, 1, 3) * [0.3, 0.05, 0.2]
        errors.append(np.linalg.norm(tracker.measure(ball) - ball))
    assert max(errors) < 0.01, errors


def test_noise_is_added_and_seeded():
    camera = PinholeCamera(position=(0.0, -1.0, 0.3), target=(0.0, 0.0, 0.3))
    a, b = (CameraTracker([BALL], "ball", camera, noise_m=0.01, random_state=3) for _ in "ab")
    try:
        ea = [a.measure(BALL.position) for _ in range(20)]
        eb = [b.measure(BALL.position) for _ in range(20)]
    finally:
        a.close()
        b.close()
    assert np.array_equal(ea, eb)
    assert 0.005 < np.std(np.array(ea) - BALL.position) < 0.02


def test_a_ball_out_of_view_is_reported(tracker):
    with pytest.raises(BallNotFoundError):
        tracker.measure((0.0, -2.0, 0.3))  # behind the camera


def test_the_camera_needs_a_sphere_named_as_asked():
    camera = PinholeCamera(position=(0.0, -1.0, 0.3), target=(0.0, 0.0, 0.3))
    with pytest.raises(ValueError, match="the scene's objects: box"):
        CameraTracker([OTHER], "ball", camera)
    with pytest.raises(ValueError, match="is a box"):
        CameraTracker([OTHER], "box", camera)
