"""Demonstration builders and fitted models shared by the learning-core tests."""

from __future__ import annotations

import numpy as np
import pytest

from shared.ds import StableDS, fit
from tests.support.curves import curve_demos


@pytest.fixture(scope="session")
def curve_model() -> StableDS:
    """A model of `curve_demos` ending at the origin."""
    return fit(curve_demos(np.zeros(2)))
