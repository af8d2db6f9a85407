"""Shared fixtures: each robot is loaded once per session; randomness is seeded."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import settings

from mobman import load_robot
from mobman.robot import Robot


@pytest.fixture(scope="session")
def robot() -> Robot:
    return load_robot()


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261213)


# Property tests draw the same examples on every run (CI included); failures are reproducible.
settings.register_profile("mobman", derandomize=True, deadline=None, print_blob=True)
settings.load_profile("mobman")
