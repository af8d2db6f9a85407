"""Steered wheels' steering accelerations exact from the platform's jerk (mobman.dynamics.bases), against a closed
form written here and against central differences of the exact rates on a fine grid.

Both fail on the code before, which took second-order finite differences of the rates on the motion's own grid
(off by about 1e-4 rad/s^2 at dt = 0.02 s here).
"""

from __future__ import annotations

import warnings

import numpy as np

from mobman.dynamics.bases import base_kinematics
from mobman.motion import Hold, JointMotions, sample_motion
from mobman.robot.robot import load_robot
from mobman.trajectories.platform import PolynomialPlatform
from tests.support import base_urdfs as bu
from tests.support.urdfs import write

EXACT_TOL = 1e-9
"""[rad/s^2] Closed form against the code: both exact, rounding apart."""


def _pr2(tmp_path):  # type: ignore[no-untyped-def]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_robot(write(tmp_path, bu.caster_pr2_urdf()))


def _kinematics(robot, platform, t):  # type: ignore[no-untyped-def]
    return base_kinematics(robot, sample_motion(platform, JointMotions([Hold() for _ in robot.arm_joints]), t))


def test_steering_acceleration_of_a_platform_veering_without_turning(tmp_path):
    """phi = 0, x = t, y = c t^3: every steering point moves at (1, 3 c t^2), so beta = s atan(3 c t^2) + const,
    beta_dot = s 6 c t / (1 + 9 c^2 t^4), beta_ddot = s 6 c (1 - 27 c^2 t^4) / (1 + 9 c^2 t^4)^2."""
    robot = _pr2(tmp_path)
    c = 0.2
    t = np.linspace(0.0, 2.0, 101)
    kin = _kinematics(robot, PolynomialPlatform([0.0, 1.0], [0.0, 0.0, 0.0, c], [0.0]), t)
    steering = {w.steering: w.steering_sign for w in robot.base.wheels}
    g = 1.0 + 9.0 * c**2 * t**4
    for name, sign in steering.items():
        k = kin.joints.index(name)
        np.testing.assert_allclose(kin.rate[:, k], sign * 6.0 * c * t / g, rtol=0, atol=EXACT_TOL)
        np.testing.assert_allclose(kin.acc[:, k], sign * 6.0 * c * (1.0 - 27.0 * c**2 * t**4) / g**2, rtol=0,
                                   atol=EXACT_TOL)  # fmt: skip


def test_steering_acceleration_while_turning_is_the_derivative_of_the_rate(tmp_path):
    """A random cubic platform (turning and veering): the accelerations at the samples equal central differences
    of the exact rates with h = 1e-4 s (error about h^2 beta'''' / 6, below 1e-7)."""
    robot = _pr2(tmp_path)
    coef = np.random.default_rng(5).uniform(-0.1, 0.1, size=(3, 4))
    coef[:, 0], coef[0, 1] = 0.0, 0.4
    platform = PolynomialPlatform(*coef)
    t = np.linspace(0.1, 1.9, 10)
    h = 1e-4
    kin = _kinematics(robot, platform, t)
    around = np.sort(np.concatenate([t - h, t + h]))  # pairs (t_i - h, t_i + h), far apart from the next pair
    fine = _kinematics(robot, platform, around)
    for name in robot.base.steering_joints:
        k = kin.joints.index(name)
        central = (fine.rate[1::2, k] - fine.rate[0::2, k]) / (2 * h)
        np.testing.assert_allclose(kin.acc[:, k], central, rtol=0, atol=1e-7)
        assert np.abs(kin.acc[:, k]).max() > 1e-2  # the wheels do steer
