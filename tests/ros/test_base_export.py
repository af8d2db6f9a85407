"""mobman export on bases that are not a differential drive: wheel and steering joints in the JointTrajectory,
the platform command as (vx, vy, omega) in /cmd_vel; read back (YAML as ros2 topic echo prints, and a bag)."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml

from mobman.dynamics.inverse import torques
from mobman.files.output import write_directory
from mobman.files.results import layout, read_result, result_columns, result_files
from mobman.motion import Hold, JointMotions, sample_motion
from mobman.robot.robot import load_robot
from mobman.ros.trajectory import motion_of_result, read_joint_trajectory, write_export
from mobman.trajectories.platform import PolynomialPlatform
from tests.support import base_urdfs as bu
from tests.support.urdfs import write

ROUND_TRIP_TOL = 1e-12
"""Values go through YAML in their shortest exact form (and the bag in binary): equal to rounding."""


def _result(tmp_path: Path, text: str, **options):  # type: ignore[no-untyped-def]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = load_robot(write(tmp_path, text), **options)
    platform = PolynomialPlatform([0.0, 0.2, 0.05, -0.02], [0.0, 0.1, -0.04, 0.01], [0.0, 0.1, 0.1, -0.03])
    t = np.linspace(0.0, 2.0, 41)
    motion = sample_motion(platform, JointMotions([Hold(0.1) for _ in robot.arm_joints]), t)
    result = torques(robot, motion)
    write_directory(tmp_path / "run", result_files("result", robot, result_columns(result, layout(robot))))
    return read_result(tmp_path / "run" / "result.csv")


@pytest.mark.parametrize("name, text, options", [
    ("mecanum", bu.mecanum_urdf(), {"base": "mecanum"}),
    ("pr2", bu.caster_pr2_urdf(), {}),
])  # fmt: skip
def test_every_base_joint_and_the_holonomic_twist_round_trip(tmp_path, name, text, options):
    result = _result(tmp_path, text, **options)
    robot, cols = result.robot, result.columns
    write_export(motion_of_result(result), robot, tmp_path / "yaml", "yaml")
    back = read_joint_trajectory(tmp_path / "yaml" / "joint_trajectory.yaml")
    for joint in robot.base_joints:  # one column per wheel and steering joint
        k = back.joints.index(joint)
        for values, suffix in ((back.positions, ""), (back.velocities, "_dot"), (back.accelerations, "_ddot")):
            np.testing.assert_allclose(values[:, k], cols[f"{joint}{suffix}"], rtol=0, atol=ROUND_TRIP_TOL)
    for joint in robot.arm_joints:
        np.testing.assert_allclose(back.positions[:, back.joints.index(joint)], cols[joint], atol=ROUND_TRIP_TOL)
    twists = list(yaml.safe_load_all((tmp_path / "yaml" / "cmd_vel.yaml").read_text()))
    twists = [d for d in twists if d]
    phi, xd, yd = cols["phi"], cols["x_F_dot"], cols["y_F_dot"]
    vx = np.array([d["twist"]["linear"]["x"] for d in twists])
    vy = np.array([d["twist"]["linear"]["y"] for d in twists])
    wz = np.array([d["twist"]["angular"]["z"] for d in twists])
    # the body-frame velocity, written here: R(phi)^T (x_dot, y_dot)
    np.testing.assert_allclose(vx, np.cos(phi) * xd + np.sin(phi) * yd, atol=ROUND_TRIP_TOL)
    np.testing.assert_allclose(vy, -np.sin(phi) * xd + np.cos(phi) * yd, atol=ROUND_TRIP_TOL)
    np.testing.assert_allclose(wz, cols["phi_dot"], atol=ROUND_TRIP_TOL)
    assert np.abs(vy).max() > 0.05  # the motion moves sideways
    if name == "mecanum":  # a bag carries the same points
        write_export(motion_of_result(result), robot, tmp_path / "bag", "sqlite3")
        bag = read_joint_trajectory(tmp_path / "bag")
        np.testing.assert_allclose(bag.velocities, back.velocities, atol=ROUND_TRIP_TOL)
