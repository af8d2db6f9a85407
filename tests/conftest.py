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


LONGEST_FIRST = (
    "tests/project/test_readme.py",  # a fresh venv: 60-150 s in one test
    "tests/sweep/test_robustness.py",  # a Dask worker killed twice: 40-120 s in one test
    "tests/cli/test_signals.py",
    "tests/ros/test_ros.py",
    "tests/project/test_api_docs.py",
    "tests/trajectories/test_compiled_planner.py",
    "tests/files/test_result_files_of_any_robot.py",
    "tests/simulation/test_replay.py",
    "tests/report/test_figure_rendering.py",
    "tests/sweep/test_sweep.py",
    "tests/report/test_browser.py",
    "tests/report/test_reproducible.py",
)
"""The modules whose tests take longest (``--durations``, 2026-12-24), run first, each whole, in this order: the
README's ``pytest -n 2 --dist worksteal`` then ends on short tests, no process waiting for the other's long one."""


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    rank = {path: k for k, path in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.nodeid.split("::")[0], len(rank)))  # stable: the rest keep their order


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
