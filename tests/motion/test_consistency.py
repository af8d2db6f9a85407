"""A sampled motion whose velocities contradict its positions is refused, naming the joint and time."""

from __future__ import annotations

import numpy as np
import pytest


class _Frozen:
    """A joint that holds its position while claiming a velocity: a motion that cannot exist."""

    def at(self, t):
        n = len(np.atleast_1d(t))
        return np.zeros((n, 1)), np.full((n, 1), 0.3), np.zeros((n, 1)), np.zeros((n, 1))


def test_an_inconsistent_motion_is_refused_naming_the_joint_and_time(robot):
    from mobman import JointMotions, TrajectoryError, published_platform, sample_motion, time_grid
    from mobman.motion import Hold

    names = ("x_F", "y_F", "phi", "theta_1", "theta_2")
    with pytest.raises(TrajectoryError, match=r"the motion of theta_2 is inconsistent at t=0 s: its velocities"):
        sample_motion(published_platform(), JointMotions([Hold(0.1), _Frozen()]), time_grid(1.0, 0.01), names)
