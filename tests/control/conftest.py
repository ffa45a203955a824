from __future__ import annotations

import pytest

from shared.ds import FitOptions, StableDS, fit
from shared.robots import Kinematics, RobotSpec, get_robot
from tests.support.reaching import OFFSET_ATTRACTOR, reaching_demos


@pytest.fixture(scope="session")
def reach_model() -> StableDS:
    """A reach learned in the target's frame: attractor at the origin."""
    model = fit(reaching_demos(), FitOptions(k_max=4, random_state=0))
    assert model.report.passed
    return model


@pytest.fixture(scope="session")
def offset_model() -> StableDS:
    """The same reach with its attractor stored away from the origin."""
    model = fit(reaching_demos(end=OFFSET_ATTRACTOR), FitOptions(k_max=4, random_state=0))
    assert model.report.passed
    return model


@pytest.fixture(scope="session")
def iiwa() -> RobotSpec:
    return get_robot("kuka_iiwa")


@pytest.fixture(scope="session")
def iiwa_kinematics(iiwa: RobotSpec) -> Kinematics:
    return Kinematics(iiwa)
