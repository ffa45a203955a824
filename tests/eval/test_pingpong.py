"""The DMP comparison's synthetic data sets and the moving target of its scenarios."""

import numpy as np
import pytest

from shared.eval import pingpong


def test_min_jerk_move_rests_before_and_after_and_passes_halfway_at_the_middle():
    g0, g1 = np.zeros(2), np.array([2.0, -1.0])
    goal = pingpong.min_jerk_move(g0, g1, t0=1.0, duration=2.0)
    np.testing.assert_array_equal(goal(0.0), g0)
    np.testing.assert_array_equal(goal(1.0), g0)
    np.testing.assert_allclose(goal(2.0), 0.5 * g1)
    np.testing.assert_array_equal(goal(5.0), g1)
    r = np.linspace(0, 1, 101)
    assert np.all(np.diff(pingpong.min_jerk(r)) >= 0)


@pytest.mark.parametrize("name", pingpong.DATASETS)
def test_comparison_data_sets(name):
    full, quick = pingpong.comparison_data(name), pingpong.comparison_data(name, quick=True)
    assert len(quick.unseen) < len(full.unseen)
    assert len(full.train) == 4 and full.extent > 0
    assert any(full.dmp_demo is d for d in full.train)
    for demo in full.train:  # every demonstration ends at rest at the target
        np.testing.assert_allclose(demo.x[-1], full.dmp_demo.x[-1], atol=1e-12)
    for label, path in full.unseen:
        assert label and path.shape[1] == full.train[0].dim
        assert np.linalg.norm(path[-1] - full.dmp_demo.x[-1]) < 0.05 * full.extent
    with pytest.raises(ValueError, match="unknown data set"):
        pingpong.comparison_data("tennis")
