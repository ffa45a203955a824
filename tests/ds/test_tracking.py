import numpy as np

from shared.ds import FitOptions, fit
from shared.ds.demos import Demonstration
from shared.ds.tracking import path_deviation


def test_a_reproduction_that_runs_past_the_corner_is_seen_as_a_detour():
    """LASA LShape at K = 3: every demonstrated sample lies near the reproduction from its
    start (3 % of the extent), but the reproductions run past the corner and back (10 %)."""
    from shared.eval import lasa

    train, _ = lasa.load_split("LShape")
    options = FitOptions(k_min=3, k_max=3, select_k=False, tracking_tolerance=None)
    model = fit(train, options)
    extent = float(np.ptp(np.concatenate([d.x for d in train]), axis=0).max())
    deviation = path_deviation(model.velocity, train, extent)
    assert deviation.along.mean() < 0.04
    assert deviation.detour.mean() > 0.08


def test_a_reproduction_on_the_demonstrated_path_deviates_little_either_way():
    """x' = -x from every start: the demonstrations are the flow's own paths."""
    t = np.linspace(0.0, 5.0, 200)
    starts = np.array([[1.0, 0.5], [-0.8, 1.0], [0.3, -1.0]])
    demos = [Demonstration(t=t, x=s * np.exp(-t)[:, None]) for s in starts]
    deviation = path_deviation(lambda X: -X, demos, scale=2.0)
    assert deviation.along.max() < 0.005
    assert deviation.detour.max() < 0.005
