"""Redundant base motors: the least-peak torques against an exact solution written here, and their work.

Four mecanum wheels drive three platform freedoms. In the X arrangement the rates are r w = J (v_x, v_y, omega)
with rows fl (1, -1, -l-w), fr (1, 1, l+w), rl (1, 1, -l-w), rr (1, -1, l+w) (Lynch and Park, Eq. (13.10)); the
wheel torques that move nothing solve J^T n = 0: n = (1, 1, -1, -1) / 2 (front wheels against rear ones). The
least peak of max_i |tau_i + n_i z| / L_i over the scalar z is where two of the lines cross: enumerating every
crossing gives it exactly, independently of the linear programme in mobman.dynamics.redundancy.
"""

from __future__ import annotations

import itertools
import re
import warnings

import numpy as np
import pytest

from mobman.dynamics.inverse import torques
from mobman.errors import DynamicsError, RobotError
from mobman.motion import Hold, JointMotions, sample_motion
from mobman.robot.pinocchio_model import GivenLimits
from mobman.robot.robot import load_robot, with_redundancy
from mobman.trajectories.platform import PolynomialPlatform
from tests.support import base_urdfs as bu
from tests.support.urdfs import write

WHEELS = ("wheel_front_left_joint", "wheel_front_right_joint", "wheel_rear_left_joint", "wheel_rear_right_joint")
INTERNAL = np.array([1.0, 1.0, -1.0, -1.0]) / 2.0
LIMITS = (2.0, 3.0, 4.0, 5.0)  # [N m], unequal so that the weights matter


def _robot(tmp_path, **options):  # type: ignore[no-untyped-def]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_robot(write(tmp_path, bu.mecanum_urdf(bu.Base())), base="mecanum", **options)


def _motion(robot):  # type: ignore[no-untyped-def]
    platform = PolynomialPlatform([0.0, 0.0, 0.3, -0.1], [0.0, 0.0, 0.2, -0.08], [0.0, 0.0, 0.6, -0.2])
    holds = JointMotions([Hold(0.3) for _ in robot.arm_joints])
    return sample_motion(platform, holds, np.linspace(0.0, 2.0, 41))


def _exact_least_peak(tau: np.ndarray, limits: np.ndarray) -> np.ndarray:
    """min over z of max_i |tau_i + n_i z| / L_i for one state: the best of every crossing of two lines."""
    lines = [(tau[i] / limits[i], INTERNAL[i] / limits[i]) for i in range(4)]
    lines += [(-a, -b) for a, b in lines]
    candidates = [-a1 / b1 for a1, b1 in lines if b1]
    for (a1, b1), (a2, b2) in itertools.combinations(lines, 2):
        if b1 != b2:
            candidates.append((a2 - a1) / (b1 - b2))
    peak = [max(abs(tau[i] + INTERNAL[i] * z) / limits[i] for i in range(4)) for z in candidates]
    z = candidates[int(np.argmin(peak))]
    return tau + INTERNAL * z


def test_least_peak_wheel_torques_equal_the_exact_solution_and_do_the_same_work(tmp_path):
    robot = _robot(tmp_path).with_limits({w: GivenLimits(effort=e) for w, e in zip(WHEELS, LIMITS)})
    motion = _motion(robot)
    norm = torques(robot, motion)
    peak = torques(with_redundancy(robot, "minimum_peak"), motion)
    cols = [robot.actuators.index(w) for w in WHEELS]
    limits = np.array(LIMITS)
    signs = np.sign(norm.internal[:, cols[:1], 0])
    np.testing.assert_allclose(norm.internal[:, cols, 0] * signs, np.tile(INTERNAL, (len(motion.t), 1)), atol=1e-9)
    expected = np.array([_exact_least_peak(norm.tau[k, cols], limits) for k in range(len(motion.t))])
    np.testing.assert_allclose(peak.tau[:, cols], expected, rtol=1e-6, atol=1e-9)
    assert np.all(np.max(np.abs(expected) / limits, axis=1) <= np.max(np.abs(norm.tau[:, cols]) / limits, axis=1))
    arm = [i for i in range(len(robot.actuators)) if i not in cols]
    np.testing.assert_array_equal(peak.tau[:, arm], norm.tau[:, arm])  # one motor per arm joint: nothing to share
    # the internal torques do no work: the wheels' power is the same, sum(tau w) (the front and rear rates agree)
    power = np.sum(norm.tau[:, cols] * norm.wheel_rate[:, :4], axis=1)
    np.testing.assert_allclose(np.sum(peak.tau[:, cols] * peak.wheel_rate[:, :4], axis=1), power,
                               atol=1e-9 * (1.0 + np.abs(power).max()))  # fmt: skip
    assert not np.allclose(peak.tau[:, cols], norm.tau[:, cols], atol=1e-6)  # the choice changed something


def test_least_peak_needs_every_shared_motor_limited_and_a_known_choice(tmp_path):
    # transmissions make every wheel powered (in a URDF with none, a wheel without an effort limit is passive)
    powered = bu.mecanum_urdf(bu.Base()).replace("</robot>", "".join(map(bu.transmission, WHEELS)) + "</robot>")
    text = re.sub(r'(<joint name="wheel_front_left_joint"[^>]*>(?:(?!</joint>).)*)<limit[^>]*/>', r"\1", powered,
                  flags=re.S)  # fmt: skip
    assert text != powered
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = load_robot(write(tmp_path, text), base="mecanum")
    with pytest.raises(DynamicsError, match=r"minimum_peak' weighs each motor by its effort limit.*wheel_front_left"):
        torques(with_redundancy(robot, "minimum_peak"), _motion(robot))
    with pytest.raises(RobotError, match="redundancy must be one of minimum_norm, minimum_peak, got 'least'"):
        _robot(tmp_path, redundancy="least")
    assert _robot(tmp_path, redundancy="minimum_peak").redundancy == "minimum_peak"
    with pytest.raises(RobotError, match="redundancy = 'minimum_peak' chooses .* differential base has none"):
        with_redundancy(load_robot("tiago"), "minimum_peak")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        skid = load_robot(write(tmp_path, bu.skid_steer_urdf(bu.Base())), base="skid_steer")
    with pytest.raises(RobotError, match="skid-steered wheels share theirs by the sliding model's rule"):
        with_redundancy(skid, "minimum_peak")
