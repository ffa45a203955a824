"""The DMP comparison's synthetic data sets."""

import numpy as np
import pytest

from shared.eval import pingpong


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
