"""Shared fixtures: each robot is loaded once per session, ``mobman paper`` runs once; randomness is seeded.

mobman is imported only inside the fixtures, so that the tests of the
generic constraints/ layer (tests/constraints/test_constraints.py) run without it.
"""

from __future__ import annotations

import contextlib
import io
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import settings

if TYPE_CHECKING:
    from mobman.robot.robot import Robot

SEED = 20261213


@pytest.fixture(scope="session")
def robot() -> Robot:
    from mobman import load_robot

    return load_robot()


@pytest.fixture(scope="session")
def paper_run(tmp_path_factory) -> tuple[Path, str, str]:
    """One ``mobman paper --svg --out DIR`` (the defaults, with the SVGs) for the whole session, in-process:
    (DIR, stdout, stderr).

    Tests read DIR and never write into it.
    """
    from mobman.cli import main

    out = tmp_path_factory.mktemp("paper")
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        code = main(["paper", "--svg", "--out", str(out)])
    assert code == 0, stderr.getvalue()
    return out, stdout.getvalue(), stderr.getvalue()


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
