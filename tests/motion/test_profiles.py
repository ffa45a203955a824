"""The minimum-jerk profile and the moving target built on it."""

import numpy as np

from shared.motion.profiles import min_jerk, min_jerk_move


def test_min_jerk_move_rests_before_and_after_and_passes_halfway_at_the_middle():
    g0, g1 = np.zeros(2), np.array([2.0, -1.0])
    goal = min_jerk_move(g0, g1, t0=1.0, duration=2.0)
    np.testing.assert_array_equal(goal(0.0), g0)
    np.testing.assert_array_equal(goal(1.0), g0)
    np.testing.assert_allclose(goal(2.0), 0.5 * g1)
    np.testing.assert_array_equal(goal(5.0), g1)
    r = np.linspace(0, 1, 101)
    assert np.all(np.diff(min_jerk(r)) >= 0)
