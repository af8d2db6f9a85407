"""Holonomic platform motions: x, y and heading each their own trajectory, or pose waypoints (issue 19)."""

from __future__ import annotations

import numpy as np
import pytest

from mobman.errors import TrajectoryError
from mobman.trajectories import AxisPlatform, AxisPolynomial, PoseWaypoints, soft_motion


def test_each_axis_moves_on_its_own():
    motion = AxisPlatform(soft_motion(0.0, 1.0, jmax=2.0, amax=1.0, vmax=0.5), AxisPolynomial([0.0, -0.2]),
                          AxisPolynomial([0.5, 0.0, 0.1]))  # fmt: skip
    t = np.linspace(0.0, 3.0, 7)
    pose, vel, acc = motion.at(t)
    np.testing.assert_allclose(pose[:, 1], -0.2 * t, atol=1e-15)
    np.testing.assert_allclose(pose[:, 2], 0.5 + 0.1 * t**2, atol=1e-15)
    np.testing.assert_allclose(vel[:, 2], 0.2 * t, atol=1e-15)
    np.testing.assert_allclose(acc[:, 2], 0.2, atol=1e-15)
    assert pose[0, 0] == 0.0 and vel[0, 0] == 0.0 and pose[-1, 0] > 0.9


def test_pose_waypoints_pass_through_every_pose_at_rest_at_both_ends():
    points = [[0.0, 0.0, 0.0, 0.0], [1.0, 0.5, -0.3, 0.8], [2.5, 1.0, 0.2, -0.4]]
    pose, vel, acc = PoseWaypoints(points).at(np.array([0.0, 1.0, 2.5, 3.0]))
    np.testing.assert_allclose(pose[:3], np.array(points)[:, 1:], atol=1e-12)
    np.testing.assert_allclose(vel[[0, 2, 3]], 0.0, atol=1e-12)
    np.testing.assert_allclose(pose[3], pose[2], atol=0)
    with pytest.raises(TrajectoryError, match="increase strictly"):
        PoseWaypoints([[0.0, 0, 0, 0], [0.0, 1, 1, 1]])
    with pytest.raises(TrajectoryError, match=r"\[t, x, y, phi\]"):
        PoseWaypoints([[0.0, 0, 0], [1.0, 1, 1]])
