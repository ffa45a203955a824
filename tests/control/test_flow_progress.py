"""The executed field's pieces: the blend with the fallback, the settling term, the chord
over a tick, and the progress watchdog with its re-posturing and reasons."""

from __future__ import annotations

import numpy as np

from shared.control import Controller, ControllerOptions, DSPolicy, Observation, TargetFrame
from shared.control.flow import cap_speed, chord, settle
from shared.control.progress import Progress, at_home, reposture_velocity, why_stalled
from shared.robots import JointLimits, Kinematics, get_robot


def test_blend_is_continuous_and_every_share_still_approaches_the_goal(reach_model) -> None:
    policy = DSPolicy(reach_model, "reach@1")
    # A line from deep inside the data to far outside: the model's share falls from 1 to
    # 0 without a jump, and the velocity always has a component toward the goal.
    far = np.array([0.6, 0.9, 0.5])
    X = np.linspace(np.array([0.0, 0.15, 0.08]), far, 400)
    out = policy.evaluate(X)
    assert out.weight[0] == 1.0 and out.weight[-1] == 0.0
    assert np.abs(np.diff(out.weight)).max() < 0.2
    toward = np.einsum("ij,ij->i", out.velocity, policy.goal - X)
    assert (toward > 0).all()
    mixed = (out.weight > 0) & (out.weight < 1)
    assert mixed.any() and out.fallback[mixed].all()


def test_settle_hands_over_to_the_position_error_near_the_goal() -> None:
    goal = np.zeros((3, 3))
    X = np.array([[0.004, 0.0, 0.0], [0.02, 0.0, 0.0], [0.0075, 0.0, 0.0]])
    V = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    out = settle(V, X, goal, np.full(3, 0.01), np.full(3, 4.0))
    np.testing.assert_allclose(out[0], [-0.016, 0.0, 0.0])  # within half the radius: alone
    np.testing.assert_allclose(out[1], V[1])  # beyond the radius: untouched
    assert -0.03 < out[2, 0] < 0.0  # between: a blend, pointing home


def test_chord_follows_a_bend_that_one_euler_step_cuts() -> None:
    def rotation(X: np.ndarray) -> np.ndarray:  # circles about the origin at 1 rad/s
        return np.column_stack([-X[:, 1], X[:, 0], np.zeros(len(X))])

    X = np.array([[1.0, 0.0, 0.0]])
    h = np.array([0.5])
    end = X + h[:, None] * chord(rotation, X, rotation(X), h, steps=2)
    np.testing.assert_allclose(end[0], [np.cos(0.5), np.sin(0.5), 0.0], atol=1e-4)
    assert np.linalg.norm(X + 0.5 * rotation(X)) > 1.1  # Euler leaves the circle
    np.testing.assert_allclose(np.linalg.norm(cap_speed(rotation(X) * 5, np.array([2.0]))), 2.0)


def test_progress_flags_a_hand_that_neither_moves_nor_approaches() -> None:
    progress = Progress(stuck_ticks=5, stuck_progress=0.002)
    here = np.zeros(3)
    # Getting closer, in place (a flow that turns the arm about the hand): not stalled.
    assert not any(progress.stalled(0.1 - 0.003 * k, here) for k in range(20))
    # Moving 3 mm a tick without approaching (the KATANA lifting the brick): not stalled.
    assert not any(progress.stalled(0.05, np.array([0.0, 0.0, 0.003 * k])) for k in range(20))
    still = np.array([0.0, 0.0, 0.06])
    # Arrived: once the low-passed position has settled, the fifth still tick is a stall.
    flags = [progress.stalled(0.05, still) for _ in range(30)]
    assert 5 <= flags.index(True) <= 15
    assert not progress.stalled(0.08, still)  # pushed away: the best is reset...
    assert not any(progress.stalled(0.08, still) for _ in range(3))


def test_progress_flags_an_arm_chattering_in_place() -> None:
    """An elbow flipping 2.4 mm from tick to tick (a stretched arm at its singularity)
    is not progress."""
    progress = Progress(stuck_ticks=75, stuck_progress=0.002)
    flip = np.array([0.0, 0.0, 0.0012])
    flags = [progress.stalled(0.69, flip * (-1) ** k) for k in range(100)]
    assert 75 <= flags.index(True) <= 85


def test_reposture_heads_home_within_the_limits_and_names_blocked_joints() -> None:
    spec = get_robot("katana")
    limits = JointLimits.of(spec)
    home = np.array(spec.home)
    q = limits.lower + 0.05
    v = reposture_velocity(q, home, limits)
    assert np.all(np.abs(v) <= limits.velocity + 1e-12)
    assert np.all(
        np.sign(v[np.abs(home - q) > 1e-9]) == np.sign((home - q)[np.abs(home - q) > 1e-9])
    )
    assert at_home(home + 0.01, home) and not at_home(q, home)
    why = why_stalled(q, spec.joint_names, limits, margin=0.05)
    assert "katana_motor3_lift_joint at its lower limit" in why


def run_plant(controller: Controller, q: np.ndarray, target: TargetFrame) -> str:
    """A kinematic plant (q += q_dot dt) until the controller converges or gives up."""
    for _ in range(3000):
        out = controller.step(Observation(q=q, target=target))
        if out.mode in ("converged", "unreachable"):
            return str(out.mode)
        q = q + out.velocities * controller.options.period_s
    return str(out.mode)


def test_random_joint_starts_stall_without_reposturing_and_reach_with_it(reach_model) -> None:
    # The KATANA from 40 seeded configurations within its joint limits: a Cartesian flow
    # through local IK stalls from some of them (folded back, the pan joint at its limit
    # with the goal the other way round); brought home first, every one reaches.
    spec = get_robot("katana")
    kinematics = Kinematics(spec)
    target = TargetFrame.at(kinematics.fk(np.array(spec.home)) - np.array([0.0, 0.22, 0.10]))
    limits = JointLimits.of(spec)
    starts = np.random.default_rng(0).uniform(limits.lower, limits.upper, (40, spec.dof))
    ends = {True: [], False: []}
    for reposture in (False, True):
        for q in starts:
            controller = Controller(spec, ControllerOptions(reposture=reposture), kinematics)
            controller.set_policy(DSPolicy(reach_model, "reach@1"))
            ends[reposture].append(run_plant(controller, q, target))
            if ends[reposture][-1] == "unreachable":
                assert "stalled" in controller.detail and "limit" in controller.detail
    assert ends[False].count("unreachable") >= 5
    assert ends[True] == ["converged"] * 40
