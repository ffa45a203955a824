"""A learned model carried into another space (shared.ds.transform): exact on the flow,
stability and region C re-checked; and System 5 mapped onto the KATANA."""

from __future__ import annotations

import numpy as np
import pytest

from shared.ds import FitOptions, fit, load_model
from shared.ds.transform import MappingError, ModelMap, map_model
from tests.support.reaching import reaching_demos


@pytest.fixture(scope="module")
def reach():
    model = fit(reaching_demos(), FitOptions(k_max=4, random_state=0))
    assert model.report.passed
    return model


def test_the_mapped_flow_is_the_source_flow_moved_scaled_turned_and_sped_up(reach) -> None:
    mapping = ModelMap.from_axes(
        "-y,x,z", source=reach.attractors_[0], origin=np.array([0.3, -0.1, 0.2]), scale=2.5,
        time_scale=0.5,
    )  # fmt: skip
    mapped = map_model(reach, mapping)
    X = np.random.default_rng(0).uniform(-0.05, 0.25, (20, 3))
    np.testing.assert_allclose(
        mapped.velocity(mapping.points(X)), mapping.velocities(reach.velocity(X)), atol=1e-12
    )
    np.testing.assert_allclose(mapped.attractors_[0], [0.3, -0.1, 0.2])
    # The confidence map is a density over x: lower by 3 log s, and so is the threshold.
    shift = reach.likelihood(X) - mapped.likelihood(mapping.points(X))
    np.testing.assert_allclose(shift, 3 * np.log(2.5), atol=1e-9)
    np.testing.assert_array_equal(reach.confident(X), mapped.confident(mapping.points(X)))
    # A rollout maps onto a rollout (time runs at half the speed: twice the step).
    path = reach.rollout(X[0], dt=0.01, steps=100)
    np.testing.assert_allclose(
        mapped.rollout(mapping.points(X[0]), dt=0.02, steps=100), mapping.points(path), atol=1e-9
    )


def test_the_mapped_model_passes_its_checks_again_and_loads(reach, tmp_path) -> None:
    mapping = ModelMap.from_axes(
        "x,-z,y", source=reach.attractors_[0], origin=np.zeros(3), scale=3.0
    )
    mapped = map_model(reach, mapping)
    report = mapped.report
    assert report.passed and report.locally_stable
    stability = report.stability[0]
    assert max(stability["symmetric_eigenvalues"]) < 0 and stability["jacobian_stable"]
    np.testing.assert_allclose(
        sorted(stability["symmetric_eigenvalues"]),
        sorted(reach.report.stability[0]["symmetric_eigenvalues"]),
        rtol=1e-9,
    )
    region, source = report.regions[0], reach.report.regions[0]
    assert region["converged_fraction"] == 1.0 and region["n_starts"] > 0
    lower, upper = mapping.box(source["lower"], source["upper"])
    np.testing.assert_allclose(region["lower"], lower)
    np.testing.assert_allclose(region["upper"], upper)
    path = tmp_path / "mapped.json"
    mapped.save(path)
    again = load_model(path)
    X = np.random.default_rng(1).normal(scale=0.2, size=(10, 3))
    np.testing.assert_allclose(again.velocity(X), mapped.velocity(X), atol=1e-12)
    assert again.options.confidence_threshold == mapped.options.confidence_threshold


def test_maps_that_would_not_carry_stability_are_refused(reach) -> None:
    fields = {"source": np.zeros(3), "origin": np.zeros(3), "scale": 1.0}
    with pytest.raises(MappingError, match="signed permutation"):
        ModelMap(rotation=np.diag([1.0, 2.0, 1.0]), **fields)
    with pytest.raises(MappingError, match="handedness"):
        ModelMap.from_axes("-x,y,z", **fields)
    with pytest.raises(MappingError, match="not one of"):
        ModelMap.from_axes("x,y,w", **fields)
    with pytest.raises(MappingError, match="positive"):
        ModelMap.from_axes("x,y,z", **{**fields, "scale": 0.0})


def test_system5_mapped_onto_the_katana_keeps_its_checks_and_is_reachable() -> None:
    from shared.eval.system5_katana import OBJECT, REACH, system5_katana
    from shared.robots import Kinematics, get_robot, solve_position
    from shared.robots.reach import joint_path
    from shared.robots.tasks import get_task

    run = system5_katana(seed=0)
    assert run.source.report.passed
    report = run.model.report
    assert report.passed and report.locally_stable, report.summary()
    assert report.regions[0]["converged_fraction"] == 1.0
    np.testing.assert_allclose(run.goal, np.add(OBJECT, [0.0, 0.0, 0.10]))
    X = np.concatenate([d.x for d in run.demos])
    assert (X.max(axis=0) - X.min(axis=0)).max() == pytest.approx(REACH)
    # Every mapped demonstration lies within the arm's reach, on the branch it was taught on.
    kinematics = Kinematics(get_robot("katana"))
    seed = joint_path(kinematics, get_task("katana_brick").demonstrations(1)[0].x)[-1]
    for demo in run.demos:
        q = seed
        for x in (demo.x + run.object_position)[::20]:
            solution = solve_position(kinematics, x, q)
            assert solution.error < 1e-3, f"{x} out of reach"
            q = solution.q
