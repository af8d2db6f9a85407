"""Shared fixtures: each robot is loaded once per session; randomness is seeded."""

from __future__ import annotations

import numpy as np
import pytest

from mobman import load_robot
from mobman.robot import Robot


@pytest.fixture(scope="session")
def robot() -> Robot:
    return load_robot()


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261213)
