"""Shared fixtures: each robot is loaded once per session; randomness is seeded.

mobman is imported only inside the robot fixture, so that the tests of the
generic constraints/ layer (tests/test_constraints.py) run without it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import settings

if TYPE_CHECKING:
    from mobman.robot import Robot

SEED = 20261213


@pytest.fixture(scope="session")
def robot() -> Robot:
    from mobman import load_robot

    return load_robot()


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(SEED)


@pytest.fixture(autouse=True)
def _seed_pinocchio() -> None:
    """pin.randomConfiguration draws from Pinocchio's own generator: the same states on every run."""
    pin.seed(SEED)


# Property tests draw the same examples on every run (CI included); failures are reproducible.
settings.register_profile("mobman", derandomize=True, deadline=None, print_blob=True)
settings.load_profile("mobman")
