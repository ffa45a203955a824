import numpy as np
import pytest

from shared.ds import DemoError, FitOptions, OptionsError, fit, load_demos
from shared.launch.environment import REPO
from tests.support.curves import curve_demos

EXAMPLES = REPO / "examples"


@pytest.fixture(scope="module")
def sshape():
    demos = load_demos(EXAMPLES / "sshape_2d.csv")
    return demos, fit(demos)


def test_table_iii_loop_learns_a_nonlinear_2d_motion_needing_more_than_two_components(sshape):
    demos, model = sshape
    report = model.report
    assert report.passed, report.summary()
    assert model.n_components > 2
    assert report.locally_stable and report.converged_fraction == 1.0
    assert report.volume_ratio >= 1.0
    # K rose from 2: every attempt before the first accepted one says why it failed.
    assert report.attempts[0].k == 2
    first = next(i for i, a in enumerate(report.attempts) if a.passed)
    assert report.attempts[first].k > 2
    assert all(a.failure for a in report.attempts[:first])
    assert any(a.passed and a.k == report.k for a in report.attempts)
    extent = np.ptp(np.concatenate([d.x for d in demos]), axis=0).max()
    ends = model.rollout(np.array([d.x[0] for d in demos]), dt=0.02, steps=1500)[-1]
    assert np.linalg.norm(ends - model.attractors[0], axis=1).max() < 0.01 * extent


def test_3d_example_converges_from_every_start():
    demos = load_demos(EXAMPLES / "pingpong_3d.csv")
    model = fit(demos)
    assert model.report.passed, model.report.summary()
    ends = model.rollout(np.array([d.x[0] for d in demos]), dt=0.01, steps=800)[-1]
    assert np.linalg.norm(ends - model.attractors[0], axis=1).max() < 0.005


def test_several_attractors_each_stable_with_its_own_flow():
    left, right = np.array([-5.0, 0.0]), np.array([5.0, 0.0])
    demos = curve_demos(left, sign=-1.0) + curve_demos(right, seed=1)
    model = fit(demos, FitOptions(multi_attractor=True))
    report = model.report
    assert len(model.attractors) == 2
    assert report.passed, report.summary()
    assert len(report.stability) == 2 and report.locally_stable
    assert len(report.regions) == 2
    ends = model.rollout(np.array([d.x[0] for d in demos]), dt=0.02, steps=800)[-1]
    reached = model.nearest_attractor(ends)
    expected = model.nearest_attractor(np.array([d.x[-1] for d in demos]))
    assert np.array_equal(reached, expected)
    assert np.linalg.norm(ends - model.attractors[reached], axis=1).max() < 0.05


def test_demonstrations_ending_far_apart_are_refused_unless_asked():
    demos = curve_demos(np.array([-5.0, 0.0])) + curve_demos(np.array([5.0, 0.0]), seed=1)
    with pytest.raises(DemoError, match="several attractors"):
        fit(demos)


def test_k_max_below_two_is_refused():
    with pytest.raises(OptionsError, match="k_max"):
        fit(curve_demos(np.zeros(2)), FitOptions.from_dict({"k_max": 1}))


def test_an_explicit_target_becomes_the_attractor():
    target = np.array([0.1, -0.1])
    model = fit(curve_demos(np.zeros(2)), targets=target)
    assert np.allclose(model.attractors[0], target)
    assert np.allclose(model.means_[model.attractor_components_[0]], [*target, 0, 0])


def _settled_at_held_out_k(report, restarts: int) -> bool:
    """The loop ends at the held-out K, or every restart there failed (or left the paths)."""
    at_target = [a for a in report.attempts if a.k == report.k_target]
    tries = {a.restart for a in at_target}
    gave_up = len(tries) == restarts or any(a.off_path for a in at_target)
    return report.k == report.k_target or (gave_up and not any(a.passed for a in at_target))


def test_the_held_out_k_gets_every_restart_before_a_coarser_k_is_kept(sshape):
    """LASA LShape, seed 0: the first try at the held-out K fails its region check, and a
    later restart there passes (at 5001427 the loop kept K = 3 after that first try). The
    demonstrations as recorded (rest_speed=None): with their resting starts dropped, the
    first try passes."""
    from shared.eval import lasa

    train, _ = lasa.load_split("LShape")
    report = fit(train, FitOptions(random_state=0, rest_speed=None)).report
    assert report.passed and report.k_target is not None
    assert _settled_at_held_out_k(report, FitOptions().restarts), report.summary()
    assert report.k == report.k_target
    assert _settled_at_held_out_k(sshape[1].report, FitOptions().restarts)


def test_a_fit_whose_reproductions_run_past_the_corner_is_not_kept():
    """LASA LShape, seed 2: at 0916697 the loop kept K = 3 (test DTWD 9580), whose
    reproductions run past the corner and back; the detour check sends it on to K = 5.
    A fit refused only for its detour counts as reached for the restarts, so the Ks after it
    draw what they drew without the check: the first fit at K = 4 is the same. The
    demonstrations as recorded (rest_speed=None), where the case was found."""
    from shared.eval import lasa

    train, _ = lasa.load_split("LShape")
    recorded = FitOptions(random_state=2, rest_speed=None)
    before = fit(train, recorded.with_overrides({"detour_tolerance": None})).report
    after = fit(train, recorded).report
    assert before.k < 5 and after.k == 5, (before.summary(), after.summary())
    checked = [a for a in after.attempts if a.k in (2, 3) and a.path_detour]
    assert checked and all("detour" in a.failure for a in checked)
    first_at_4 = [next(a for a in r.attempts if a.k == 4) for r in (before, after)]
    assert first_at_4[0].seed == first_at_4[1].seed
    assert first_at_4[0].log_likelihood == first_at_4[1].log_likelihood


def test_a_fit_that_extrapolates_far_faster_than_the_demonstrations_is_rejected():
    """LASA Angle, seed 5, at K = 10 (the K its held-out error once chose): without the check
    the loop kept a fit whose flow reached 630 mm/s 4-5 mm off the training paths (fastest
    demonstration 66 mm/s)."""
    from shared.eval import lasa

    train, _ = lasa.load_split("Angle")
    model = fit(train, FitOptions(random_state=5, k_min=10, select_k=False))
    report = model.report
    assert report.passed
    assert any("steep component" in (a.failure or "") for a in report.attempts)
    X = np.concatenate([d.x for d in train])
    top = np.linalg.norm(np.concatenate([d.velocities for d in train]), axis=1).max()
    near = X + np.random.default_rng(1).normal(scale=0.05 * np.ptp(X, axis=0).max(), size=X.shape)
    assert np.linalg.norm(model.velocity(near), axis=1).max() < 9 * top


def test_two_attractors_drop_the_far_field_that_sends_starts_to_the_other_one():
    """Fig. 15 (System 5 with two attractors) at K = 8: with the far field 30 % of C's starts
    reached the other attractor and the fit failed; without it, after shrinking C, both
    regions converge."""
    from shared.eval.systems import get_system, system5_second_attractor

    b, a = get_system("system5"), system5_second_attractor()
    demos = b.demonstrations(random_state=0) + a.demonstrations(random_state=0)
    options = FitOptions(k_min=8, k_max=8, restarts=1, select_k=False)
    report = fit(demos, options, targets=np.stack([b.target, a.target])).report
    assert report.passed
    assert [region["converged_fraction"] for region in report.regions] == [1.0, 1.0]
    misrouted = [a for a in report.attempts if a.background and a.regions]
    assert misrouted and misrouted[0].regions[0]["counts"]["other_attractor"] > 0
