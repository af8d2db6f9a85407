"""mobman export on bases that are not a differential drive: wheel and steering joints in the JointTrajectory,
the platform command as (vx, vy, omega) in /cmd_vel; read back (YAML as ros2 topic echo prints, and a bag)."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml

from mobman.dynamics.inverse import torques
from mobman.errors import ScenarioError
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


def _write_twists(path: Path, u: float, v: float, w: float, seconds: int = 3) -> None:
    """A constant TwistStamped (linear.x u, linear.y v [m/s], angular.z w [rad/s]) each second, as YAML."""
    twists = [{"header": {"stamp": {"sec": i, "nanosec": 0}, "frame_id": ""},
               "twist": {"linear": {"x": u, "y": v, "z": 0.0}, "angular": {"x": 0.0, "y": 0.0, "z": w}}}
              for i in range(seconds + 1)]  # fmt: skip
    path.write_text(yaml.safe_dump_all(twists))


def _mecanum_twist_scenario(folder: Path, duration: float):  # type: ignore[no-untyped-def]
    """The scenario of a mecanum base driven by folder/cmd.yaml for ``duration`` [s], loaded quietly."""
    from mobman.ros.scenario import load_any_scenario

    (folder / "robot.urdf").write_text(bu.mecanum_urdf(bu.Base()))
    (folder / "s.toml").write_text(f'robot = "robot.urdf"\nbase = "mecanum"\n[time]\nduration = {duration}\n'
                                   'dt = 0.05\n[platform]\ntype = "twist"\nfile = "cmd.yaml"\n')  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_any_scenario(folder / "s.toml")[0]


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


def test_a_sideways_twist_timeline_drives_a_holonomic_base(tmp_path):
    """A constant body twist (u, v, w) from the origin: phi = w t, x = (u sin wt + v (cos wt - 1)) / w,
    y = (u (1 - cos wt) + v sin wt) / w (integrated by hand); the mecanum wheels then roll without slip. The
    twist's linear.y was refused on every base (a differential drive's rule)."""
    from mobman.dynamics.bases import base_kinematics

    u, v, w = 0.2, -0.15, 0.4
    _write_twists(tmp_path / "cmd.yaml", u, v, w)
    scenario = _mecanum_twist_scenario(tmp_path, 3.0)
    motion = scenario.motion()
    t = motion.t
    expected = np.stack([(u * np.sin(w * t) + v * (np.cos(w * t) - 1)) / w,
                         (u * (1 - np.cos(w * t)) + v * np.sin(w * t)) / w, w * t], -1)  # fmt: skip
    np.testing.assert_allclose(motion.q[:, :3], expected, atol=1e-7)
    phi = motion.q[:, 2]
    np.testing.assert_allclose(-np.sin(phi) * motion.q_dot[:, 0] + np.cos(phi) * motion.q_dot[:, 1], v, atol=1e-7)
    assert base_kinematics(scenario.robot, motion).residual.max() < 1e-12


def test_a_twist_timeline_longer_than_the_scenario_is_said_to_be_cut_off(tmp_path):
    """Twists over 3 s in a 2 s scenario ended mid-motion with exit 0 and no word."""
    _write_twists(tmp_path / "cmd.yaml", 0.2, 0.1, 0.3)
    scenario = _mecanum_twist_scenario(tmp_path, 2.0)
    assert [(c.ends, c.duration) for c in scenario.cut_off] == [(3.0, 2.0)]
    assert any("cmd.yaml: its motion lasts until t=3 s, beyond the scenario's 2 s: it is cut off" in w
               for w in scenario.warnings)  # fmt: skip


def test_a_skid_steer_twist_carries_the_sideways_speed_its_icr_implies(tmp_path):
    """mobman export writes F's body twist; on a skid-steered base F lies l_G = -x_ICR ahead of the ICR point, so
    linear.y = l_G omega. Reading it back refused any linear.y ("cannot move sideways"); now that one is taken
    (the motion rolls about the ICR) and any other is refused, naming the implied value."""
    from mobman.errors import ScenarioError
    from mobman.ros.scenario import load_any_scenario

    x_icr, u, w = 0.1, 0.2, 0.4

    (tmp_path / "robot.urdf").write_text(bu.skid_steer_urdf(bu.Base()))
    (tmp_path / "s.toml").write_text(f'robot = "robot.urdf"\nbase = "skid_steer"\n[skid_steer]\nx_icr = {x_icr}\n'
                                     '[platform]\ntype = "twist"\nfile = "cmd.yaml"\n')  # fmt: skip
    _write_twists(tmp_path / "cmd.yaml", u, -x_icr * w, w)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scenario, _ = load_any_scenario(tmp_path / "s.toml")
        motion = scenario.motion()
    phi = motion.q[:, 2]
    lateral = -np.sin(phi) * motion.q_dot[:, 0] + np.cos(phi) * motion.q_dot[:, 1]
    np.testing.assert_allclose(lateral, -x_icr * w, atol=1e-9)  # F's sideways speed: the ICR's turn
    _write_twists(tmp_path / "cmd.yaml", u, 0.05, w)
    with warnings.catch_warnings(), pytest.raises(ScenarioError, match=r"linear.y = 0.05 m/s: .* = -0.04 m/s"):
        warnings.simplefilter("ignore")
        load_any_scenario(tmp_path / "s.toml")


def test_a_sweep_case_with_a_ros_platform_is_refused_saying_where_it_is_read():
    """A sweep's case with platform.type "twist" was refused as an unknown type, listing the others."""
    from mobman.errors import ScenarioError
    from mobman.files.scenario import ROS_PLATFORMS, scenario_from_data
    from mobman.ros.scenario import PLATFORM_KEYS

    assert set(ROS_PLATFORMS) == set(PLATFORM_KEYS)  # one list of ROS platform types, held equal
    data = {"robot": "paper", "time": {"duration": 1.0}, "platform": {"type": "twist", "file": "cmd.yaml"}}
    with pytest.raises(ScenarioError, match="platform.type 'twist' reads a ROS file, which .*load_any_scenario"):
        scenario_from_data(data, Path("."), "case")


def _scenario_of_export(folder: Path, platform: bool):  # type: ignore[no-untyped-def]
    """A scenario whose arm motion is folder/yaml/joint_trajectory.yaml (and, with ``platform``, its platform
    folder/yaml/cmd_vel.yaml), on folder/robot.urdf, a mecanum base."""
    from mobman.ros.scenario import load_any_scenario

    twist = '[platform]\ntype = "twist"\nfile = "yaml/cmd_vel.yaml"\n' if platform else ""
    (folder / "s.toml").write_text('robot = "robot.urdf"\nbase = "mecanum"\n[trajectory]\n'
                                   f'file = "yaml/joint_trajectory.yaml"\n{twist}')  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_any_scenario(folder / "s.toml")[0]


def test_an_exported_trajectory_reads_back_as_a_scenario_on_a_mecanum_base(tmp_path):
    """mobman export writes every wheel joint into the JointTrajectory of a mecanum base; read back as a
    scenario's [trajectory] it was refused ("joint 'wheel_fl_joint' is not an actuated arm joint"). The wheels
    are left out, said in a warning, and the platform from cmd_vel.yaml drives them: the wheel rates of the
    scenario's motion are the file's."""
    result = _result(tmp_path, bu.mecanum_urdf(), base="mecanum")
    (tmp_path / "robot.urdf").write_text(bu.mecanum_urdf())
    write_export(motion_of_result(result), result.robot, tmp_path / "yaml", "yaml")
    scenario = _scenario_of_export(tmp_path, platform=True)
    wheels = [w.joint for w in scenario.robot.wheels]
    assert any(f"its base joints ({', '.join(wheels)}) are left out" in w for w in scenario.warnings)
    back = torques(scenario.robot, scenario.motion())
    cols = result_columns(back, layout(scenario.robot))
    for wheel in wheels:  # the twists are splines through the samples: the rates come back to their error
        np.testing.assert_allclose(np.interp(result.columns["t"], cols["t"], cols[f"{wheel}_dot"]),
                                   result.columns[f"{wheel}_dot"], atol=1e-2)  # fmt: skip
        assert np.abs(result.columns[f"{wheel}_dot"]).max() > 0.5  # the wheels turn


def test_an_exported_trajectory_that_turns_the_wheels_needs_a_platform(tmp_path):
    result = _result(tmp_path, bu.mecanum_urdf(), base="mecanum")
    (tmp_path / "robot.urdf").write_text(bu.mecanum_urdf())
    write_export(motion_of_result(result), result.robot, tmp_path / "yaml", "yaml")
    with pytest.raises(ScenarioError, match=r"moves the base's joint '\w+' \(.* rad\).*add \[platform\]"):
        _scenario_of_export(tmp_path, platform=False)
