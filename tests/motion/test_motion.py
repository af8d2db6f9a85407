"""Sampling a motion: time grids, bad times, the paper formulation's constraint pieces."""

from __future__ import annotations

import numpy as np
import pytest

from mobman import TrajectoryError, poly7, published_platform, sample_motion, time_grid
from mobman.dynamics.inverse import paper_formulation
from mobman.motion import check_times

FD_STEP = 1e-6


def test_time_grid_includes_the_end():
    t = time_grid(3.5, 0.01)
    assert len(t) == 351 and t[-1] == pytest.approx(3.5)
    assert len(time_grid(1.0, 0.3)) == 4  # 0, 0.3, 0.6, 0.9


@pytest.mark.parametrize(
    "times, message",
    [
        ([0.0, 0.1, 0.1, 0.2], r"t\[2\]=0.1 s follows t\[1\]=0.1 s"),
        ([0.0, 0.2, 0.1], r"t\[2\]=0.1 s follows t\[1\]=0.2 s"),
        ([0.0, np.nan, 0.2], "time nan at sample 1 is not finite"),
        ([0.0], "at least 2 samples"),
    ],
)
def test_bad_times_are_named(times, message):
    with pytest.raises(TrajectoryError, match=message):
        check_times(times)


def test_bad_grid_is_named():
    with pytest.raises(TrajectoryError, match="dt=-0.1 s"):
        time_grid(1.0, -0.1)
    with pytest.raises(TrajectoryError, match="duration must be positive and finite, got inf s"):
        time_grid(np.inf, 0.1)


def test_sample_motion_refuses_non_monotonic_time():
    traj = poly7(0.0, 1.0, ([0.0, 0.0], 0, 0, 0), (1.0, 0, 0, 0))
    with pytest.raises(TrajectoryError, match="increase strictly"):
        sample_motion(published_platform(), traj, [0.0, 0.5, 0.4])


def test_paper_constraint_null_space_and_drift(robot, rng):
    constraint, _ = paper_formulation(robot)
    for _ in range(20):
        q = rng.uniform(-3, 3, 5)
        v = rng.uniform(-2, 2, 5)
        a = constraint.matrix(q)
        s = constraint.null_space(q)
        np.testing.assert_allclose(a @ s, 0.0, atol=1e-15)
        assert np.linalg.matrix_rank(s) == 4
        fd = (constraint.matrix(q + FD_STEP * v) - constraint.matrix(q - FD_STEP * v)) @ v / (2 * FD_STEP)
        np.testing.assert_allclose(constraint.drift(q, v), fd, atol=1e-8)
