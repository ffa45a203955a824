"""The DMP baseline driving the controller (shared.control.dmp_policy) on the KUKA iiwa's real
kinematics and a kinematic plant; and the DMP file format."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from shared.control import (
    Controller,
    ControllerOptions,
    DMPPolicy,
    DSPolicy,
    Mode,
    Observation,
    TargetFrame,
    step_batch,
)
from shared.ds import ModelFileError
from shared.ds.dmp import DMP, fit_dmp, load_dmp
from tests.support.reaching import posture_at, reaching_demos

TARGET = TargetFrame.at(np.array([0.55, 0.1, 0.35]))
PERIOD = 0.02


@pytest.fixture(scope="module")
def demos():
    return reaching_demos()


@pytest.fixture(scope="module")
def dmp(demos) -> DMP:
    return fit_dmp(demos, demo=0)


def dmp_controller(spec, kinematics, dmp: DMP) -> Controller:
    controller = Controller(spec, ControllerOptions(period_s=PERIOD), kinematics)
    controller.set_policy(DMPPolicy(DMP.from_dict(dmp.to_dict()), "dmp.json", PERIOD))
    return controller


def drive(controller, q, frames, ticks, push=None):
    """Close the loop on a kinematic plant; frames(k) gives the target at tick k, push(k)
    an offset added to the joints before tick k (None: none)."""
    path, modes = [], []
    for k in range(ticks):
        if push is not None:
            q = q + push(k)
        out = controller.step(Observation(q=q, state_stamp_ns=k + 1, target=frames(k)), k)
        path.append(controller.kinematics.fk(q))
        modes.append(out.mode)
        q = q + out.velocities * PERIOD
    return q, np.array(path), modes


def test_a_dmp_file_round_trips_and_bad_files_name_the_field(tmp_path, dmp) -> None:
    path = tmp_path / "dmp.json"
    dmp.save(path)
    again = load_dmp(path)
    for name in ("weights_", "centers_", "widths_", "x0_", "goal_"):
        np.testing.assert_array_equal(getattr(again, name), getattr(dmp, name))
    assert (again.tau_, again.stiffness, again.n_basis) == (dmp.tau_, dmp.stiffness, dmp.n_basis)
    _, a, _ = dmp.rollout(dt=0.01)
    _, b, _ = again.rollout(dt=0.01)
    np.testing.assert_array_equal(a, b)
    data = json.loads(path.read_text())
    cases = {
        "weights: expected shape (50, 3)": {**data, "weights": data["weights"][:-1]},
        "tau: must be positive": {**data, "tau": 0.0},
        "stiffness: must be a number": {**data, "stiffness": "stiff"},
        "not an Attractor DMP file": {**data, "format": "attractor.stable-ds"},
        "goal: has NaN": {**data, "goal": [float("nan")] * 3},
    }
    for expected, content in cases.items():
        path.write_text(json.dumps(content))
        with pytest.raises(ModelFileError, match=re.escape(expected)):
            load_dmp(path)
    path.write_text("{")
    with pytest.raises(ModelFileError, match="not JSON"):
        load_dmp(path)


def test_fit_dmp_pools_or_takes_one_demonstration(demos) -> None:
    pooled = fit_dmp(demos)
    one = fit_dmp(demos, demo=2)
    np.testing.assert_allclose(one.x0_, demos[2].x[0])
    assert not np.allclose(pooled.weights_, one.weights_)
    np.testing.assert_allclose(pooled.goal_, np.mean([d.x[-1] for d in demos], axis=0))
    with pytest.raises(ValueError, match="no demonstration 99: there are 5"):
        fit_dmp(demos, demo=99)


def test_dmp_reproduces_its_demonstration_in_the_loop(iiwa, iiwa_kinematics, demos, dmp) -> None:
    demo = demos[0]
    controller = dmp_controller(iiwa, iiwa_kinematics, dmp)
    q0 = posture_at(iiwa_kinematics, TARGET.to_world(demo.x[0]))
    _, path, modes = drive(controller, q0, lambda k: TARGET, 300)
    assert modes[-1] == Mode.CONVERGED
    assert np.linalg.norm(path[-1] - TARGET.to_world(dmp.goal_)) < 0.005
    gap = np.linalg.norm(TARGET.to_local(path)[:, None] - demo.x[None], axis=2).min(axis=1)
    assert gap.max() < 0.01, f"the DMP strays {gap.max():.4f} m from its demonstration"
    policy = controller.policy
    assert policy.motions == 1
    # The phase ran one period per driving tick.
    driving = sum(m == Mode.RUNNING for m in modes)
    assert policy.ticks == driving
    assert policy.phase == pytest.approx(dmp.phase(driving * PERIOD), rel=1e-9)


def test_a_target_jump_mid_motion_keeps_the_phase_and_reaches(
    iiwa, iiwa_kinematics, demos, dmp
) -> None:
    controller = dmp_controller(iiwa, iiwa_kinematics, dmp)
    q0 = posture_at(iiwa_kinematics, TARGET.to_world(demos[0].x[0]))
    moved = TargetFrame.at(TARGET.position + np.array([0.0, 0.06, -0.04]))
    _, path, modes = drive(controller, q0, lambda k: TARGET if k < 40 else moved, 400)
    assert controller.policy.motions == 1  # the jump did not restart the motion
    assert modes[-1] == Mode.CONVERGED
    assert np.linalg.norm(path[-1] - moved.to_world(dmp.goal_)) < 0.005
    # Once converged, a further move of the target begins a second motion.
    again = TargetFrame.at(moved.position + np.array([0.05, 0.0, 0.0]))
    q = posture_at(iiwa_kinematics, path[-1])
    _, path2, modes2 = drive(controller, q, lambda k: again, 400)
    assert controller.policy.motions == 2 and modes2[-1] == Mode.CONVERGED
    assert np.linalg.norm(path2[-1] - again.to_world(dmp.goal_)) < 0.005


def test_a_push_mid_motion_acts_on_the_measured_state(iiwa, iiwa_kinematics, demos, dmp) -> None:
    controller = dmp_controller(iiwa, iiwa_kinematics, dmp)
    q0 = posture_at(iiwa_kinematics, TARGET.to_world(demos[0].x[0]))
    kick = np.zeros(iiwa.dof)
    kick[1] = 0.15
    _, path, modes = drive(
        controller, q0, lambda k: TARGET, 400, push=lambda k: kick if k == 30 else 0.0
    )
    jump = np.linalg.norm(np.diff(path, axis=0), axis=1)
    assert jump[29] > 0.03, "the push did not move the hand"
    assert controller.policy.motions == 1
    assert modes[-1] == Mode.CONVERGED
    assert np.linalg.norm(path[-1] - TARGET.to_world(dmp.goal_)) < 0.005


def test_a_dmp_robot_and_a_ds_robot_share_a_batch(
    iiwa, iiwa_kinematics, demos, dmp, reach_model
) -> None:
    a = dmp_controller(iiwa, iiwa_kinematics, dmp)
    b = Controller(iiwa, ControllerOptions(period_s=PERIOD), iiwa_kinematics)
    b.set_policy(DSPolicy(reach_model, "reach@1"))
    alone = dmp_controller(iiwa, iiwa_kinematics, dmp)
    q = posture_at(iiwa_kinematics, TARGET.to_world(demos[0].x[0]))
    for k in range(5):
        obs = Observation(q=q, state_stamp_ns=k + 1, target=TARGET)
        out_a, out_b = step_batch([a, b], [obs, obs], k)
        np.testing.assert_allclose(out_a.velocities, alone.step(obs, k).velocities, atol=1e-12)
        np.testing.assert_allclose(out_b.velocities, b.step(obs, k).velocities, atol=1e-12)
        q = q + out_a.velocities * PERIOD


def test_a_dmp_of_the_wrong_dimension_is_refused() -> None:
    from shared.control import UnsuitableModelError

    t = np.linspace(0, 1, 50)
    planar = DMP().fit(np.c_[1 - t, t], t)
    with pytest.raises(UnsuitableModelError, match="dimension 2"):
        DMPPolicy(planar, "planar.json", PERIOD)
