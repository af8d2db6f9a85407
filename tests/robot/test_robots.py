"""Other robots: TIAGo from example-robot-data, URDF files, wheel detection, gravity, errors."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from mobman import RobotError, load_robot, sample_motion, soft_motion, time_grid
from mobman.cli import main
from mobman.dynamics.inverse import torques, wheels_have_inertia
from mobman.robot.robot import ANGULAR, LINEAR, Units
from mobman.trajectories import Unicycle
from tests.support.dissipation import dissipated_power
from tests.support.rolling import largest_contact_speed

POWER_RTOL = 1e-6
LIMIT_TOL = 1e-12  # URDF limits read by two parsers


@pytest.fixture(scope="module")
def tiago():
    return load_robot("tiago_no_hand")


def test_tiago_loads_with_its_base_mass_and_wheels(tiago):
    full = load_robot("tiago")
    assert sum(i.mass for i in full.model.inertias) == pytest.approx(65.894067, abs=1e-6)  # base moves with it
    assert tiago.wheels[0].joint == "wheel_left_joint" and tiago.wheels[1].joint == "wheel_right_joint"
    assert tiago.wheels[0].radius == pytest.approx(0.0985, abs=1e-4)
    assert tiago.track == pytest.approx(0.4044, abs=1e-4)
    assert tiago.reference_offset == pytest.approx(0.0, abs=1e-12)
    assert "arm_7_joint" in tiago.arm_joints and "torso_lift_joint" in tiago.arm_joints
    assert wheels_have_inertia(tiago)


def test_paper_urdf_file_loads_like_the_bundled_robot(robot):
    from mobman.robot.paper_description import DEFAULT_PATH

    loaded = load_robot(DEFAULT_PATH)
    assert loaded.wheels == robot.wheels
    assert loaded.track == pytest.approx(0.6, abs=1e-12)
    assert loaded.reference_offset == pytest.approx(0.5, abs=1e-12)
    assert loaded.arm_joints == ("joint_1", "joint_2")


def _arc(robot, duration=3.0):
    n = len(robot.arm_joints)
    arm = soft_motion(np.zeros(n), np.linspace(0.05, 0.4, n), jmax=2.0, amax=1.0, vmax=0.5)
    platform = Unicycle([0.0, 0.3, -0.05], [0.0, 0.2], robot.reference_offset, (0.0, duration))
    return platform, arm


def test_tiago_power_balance_with_gravity(tiago):
    """sum tau * rate = d/dt (kinetic + potential energy), energies from Pinocchio's own energy functions."""
    platform, arm = _arc(tiago)
    t = np.linspace(0.2, 2.8, 40)
    h = 1e-5
    res = torques(tiago, sample_motion(platform, arm, t))
    assert np.max(np.abs(res.residual)) < 1e-12

    def energy(times):
        m = sample_motion(platform, arm, times)
        r = torques(tiago, m)
        q, v, _ = tiago.full_state(m.q, m.q_dot, m.q_ddot, r.wheel_angle, r.wheel_rate, r.wheel_acc)
        data = tiago.model.createData()
        return np.array([pin.computeKineticEnergy(tiago.model, data, qi, vi)
                         + pin.computePotentialEnergy(tiago.model, data, qi) for qi, vi in zip(q, v)])  # fmt: skip

    rates = np.hstack([res.wheel_rate, res.motion.q_dot[:, 3:]])
    power = np.sum(res.tau * rates, axis=1)
    d_energy = (energy(t + h) - energy(t - h)) / (2 * h)
    lost = dissipated_power(tiago, tiago.actuators, rates)  # the URDF's joint damping and friction
    assert np.max(lost) > 0.01 * np.max(np.abs(power))
    np.testing.assert_allclose(power, d_energy + lost, atol=POWER_RTOL * np.max(np.abs(power)))
    # Gravity is in the hub torques: the torso lift holds up what it carries.
    torso = tiago.actuators.index("torso_lift_joint")
    assert np.min(res.tau[:, torso]) > 100.0


def test_wheel_contact_points_do_not_slip(tiago):
    platform, arm = _arc(tiago)
    m = sample_motion(platform, arm, time_grid(3.0, 0.1))
    res = torques(tiago, m)
    assert largest_contact_speed(tiago, m, res) < 1e-12


WHEELLESS = '<robot name="box"><link name="base"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>'  # noqa: E501


@pytest.mark.parametrize(
    "content, wheels, message",
    [
        ("<robot", None, "does not parse as URDF"),
        ("<robot><link/></robot>", None, "lacks its 'name' attribute"),
        (WHEELLESS, None, "no coaxial pair of wheels"),
        (WHEELLESS, ("left", "right"), "has no joint named 'left'"),
        (WHEELLESS, ("only_one",), "name exactly two driven wheels"),
    ],
)
def test_bad_robots_are_named(tmp_path, content, wheels, message):
    path = tmp_path / "robot.urdf"
    path.write_text(content)
    with pytest.raises(RobotError, match=message):
        load_robot(path, wheels=wheels)


def test_unknown_robot_name(capsys):
    assert main(["info", "tiagoo"]) == 2
    err = capsys.readouterr().err
    assert "cannot read robot 'tiagoo'" in err and "known names: paper, tiago, tiago_no_hand" in err
    assert err.count("\n") == 1


def test_info_reports_wheels_masses_and_limits(capsys):
    assert main(["info", "tiago_no_hand"]) == 0
    out = capsys.readouterr().out
    assert "radius 0.0985 m (collision cylinder), track 0.4044 m" in out
    assert "Eq. (3) is singular" in out  # TIAGo's root frame is on the wheel axle
    assert "total mass 64.962 kg" in out
    assert "end effector: 'wrist_ft_tool_link' (the link farthest" in out
    assert "passive joints (locked, not actuators): none" in out
    rows = {line.split()[0]: line for line in out.splitlines() if line.split() and line.split()[0].endswith("_joint")}
    # Words, not Pinocchio's class labels; units on every row; limits from the URDF.
    assert "JointModel" not in out and "/../" not in out
    assert rows["torso_lift_joint"].split()[1:7] == ["prismatic", "6.932", "0", "0.35", "0.07", "2000"]
    assert rows["torso_lift_joint"].endswith("[m, m/s, N]")
    assert rows["arm_1_joint"].split()[1] == "revolute" and rows["arm_1_joint"].split()[6] == "39"
    assert rows["wheel_left_joint"].split()[1:3] == ["continuous", "wheel"]
    assert rows["wheel_left_joint"].endswith("[rad, rad/s, N m]")
    header = next(line for line in out.splitlines() if line.startswith("joint "))
    assert "mass [kg]" in header and "units" in header
    assert "limits: lower and upper position [rad or m], velocity [rad/s or m/s], effort [N m or N]" in out
    assert main(["info", "paper"]) == 0
    assert "0.5000 m ahead of the wheel axle" in capsys.readouterr().out


def test_info_lists_passive_joints_and_casters(tmp_path):
    from mobman.robot.robot import robot_info

    data = Path(__file__).parents[1] / "data"
    text = robot_info(load_robot(data / "suspension.urdf", passive=("suspension_left_joint", "suspension_right_joint")))
    assert "passive joints (locked, not actuators): suspension_left_joint, suspension_right_joint" in text
    assert any(line.split()[:2] == ["suspension_left_joint", "passive"] for line in text.splitlines())
    # A caster: a continuous joint that is not a driven wheel is locked.
    caster = '<link name="caster_link"/><joint name="caster_joint" type="continuous"><parent link="base_link"/>'
    caster += '<child link="caster_link"/><origin xyz="-0.3 0 0.05"/><axis xyz="0 0 1"/></joint></robot>'
    (tmp_path / "caster.urdf").write_text((data / "suspension.urdf").read_text().replace("</robot>", caster))
    robot = load_robot(tmp_path / "caster.urdf", passive=("suspension_left_joint", "suspension_right_joint"))
    assert robot.joint_kind("caster_joint") == "locked caster" and "caster_joint" in robot.locked
    assert "locked casters: caster_joint" in robot_info(robot)


def test_units_kinds_and_limits_follow_the_urdf(tiago):
    """Each actuator's units from its URDF type (read by yourdfpy, independently of mobman's reader)."""
    import yourdfpy

    urdf = yourdfpy.URDF.load(tiago.source, load_meshes=False, build_scene_graph=False)
    types = {j.name: j.type for j in urdf.robot.joints}
    limits = {j.name: j.limit for j in urdf.robot.joints}
    for name in tiago.actuators:
        units = tiago.actuator_units(name)
        kind = tiago.joint_kind(name)
        expected = {"prismatic": "prismatic", "revolute": "revolute", "continuous": "continuous wheel"}[types[name]]
        assert kind == expected
        assert units == (LINEAR if types[name] == "prismatic" else ANGULAR)
        lim = tiago.actuator_limits(name)
        assert lim.effort == pytest.approx(limits[name].effort, abs=LIMIT_TOL)
        assert lim.velocity == pytest.approx(limits[name].velocity, abs=LIMIT_TOL)
        if types[name] == "continuous":
            assert (lim.lower, lim.upper) == (-math.inf, math.inf)
        else:
            assert (lim.lower, lim.upper) == pytest.approx((limits[name].lower, limits[name].upper), abs=LIMIT_TOL)
    assert LINEAR == Units("m", "m/s", "m/s^2", "m/s^3", "N") and ANGULAR.effort == "N m"
    assert tiago.joint_kind("root_joint") == "planar root"
    with pytest.raises(RobotError, match="has no actuator 'arm_8_joint'; did you mean 'arm_7_joint'"):
        tiago.actuator_units("arm_8_joint")
    with pytest.raises(RobotError, match="has no joint 'torso_lift'; did you mean 'torso_lift_joint'"):
        tiago.joint_kind("torso_lift")
