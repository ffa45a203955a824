"""Stable equilibria other than the attractor, found by Newton's method from data points."""

import numpy as np

from shared.ds.equilibria import spurious_attractors
from shared.ds.gmr import GMRDynamics
from shared.launch.environment import REPO


def _sink(centre, spread: float) -> tuple[np.ndarray, np.ndarray]:
    """A joint (x, x_dot) Gaussian whose regression is x_dot = -(x - centre)."""
    d = len(centre)
    S = spread**2 * np.eye(d)
    cov = np.block([[S, -S], [-S, S + 1e-3 * np.eye(d)]])
    return np.concatenate([centre, np.zeros(d)]), cov


def _dynamics(*sinks) -> GMRDynamics:
    means, covs = zip(*(_sink(np.asarray(c, dtype=float), s) for c, s in sinks), strict=True)
    weights = np.full(len(sinks), 1.0 / len(sinks))
    return GMRDynamics(weights, np.array(means), np.array(covs))


def test_a_second_sink_among_the_data_is_found():
    flow = _dynamics(((0.0, 0.0), 3.0), ((5.0, 1.0), 0.5))
    starts = np.random.default_rng(0).uniform(-1, 7, size=(200, 2))
    found = spurious_attractors(flow, starts, np.zeros((1, 2)), tolerance=0.1, speed_scale=1.0)
    assert len(found) == 1
    np.testing.assert_allclose(found[0], [5.0, 1.0], atol=0.05)


def test_a_flow_with_one_sink_has_none():
    flow = _dynamics(((0.0, 0.0), 3.0), ((2.0, 0.0), 3.0))  # both pull towards 0 and 2: one root
    starts = np.random.default_rng(1).uniform(-3, 5, size=(100, 2))
    equilibrium = flow.velocity(np.array([[1.0, 0.0]]))
    assert np.linalg.norm(equilibrium) < 1e-9  # the one root, by symmetry, at (1, 0)
    found = spurious_attractors(flow, starts, np.array([[1.0, 0.0]]), 0.1, 1.0)
    assert found.shape == (0, 2)


def test_the_loop_refuses_a_fit_with_a_sink_among_the_data():
    """Two S-shape demonstrations on a coarse mesh: the K = 4 fit passes the region check
    with a stable equilibrium near (11, 9), which only the Newton check (the default)
    sees."""
    from shared.ds import FitOptions, RegionOptions, fit, load_demos

    demos = load_demos(REPO / "examples" / "sshape_2d.csv")[:2]
    coarse = FitOptions(k_max=4, restarts=1, region=RegionOptions(mesh_per_dim=4, max_steps=300))
    assert fit(demos, coarse.with_overrides({"spurious_check": False})).report_.passed
    checked = fit(demos, coarse).report_
    assert not checked.passed and "stable spurious attractor" in checked.failure
