"""Finding every wheeled base in a URDF (mobman.robot.bases): kinds, roles, Campion's degrees, refusals.

URDFs of our own (tests/support/base_urdfs.py, tests/support/urdfs.py). Each test fails on the code before
issue 19, which refused all of these robots ("name them with wheels=(left, right)").
"""

from __future__ import annotations

import math
import re
import warnings

import numpy as np
import pytest

from mobman.errors import RobotError
from mobman.robot.robot import load_robot, robot_info
from tests.support import base_urdfs as bu
from tests.support.urdfs import joint, link, robot_text, wheel, write


def _load(tmp_path, text: str, **options):  # type: ignore[no-untyped-def]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_robot(write(tmp_path, text), **options)


def test_four_fixed_wheels_are_a_mecanum_base_only_when_named(tmp_path):
    text = bu.mecanum_urdf(bu.Base())
    with pytest.raises(RobotError) as info:
        _load(tmp_path, text)
    message = str(info.value)
    assert 'base = "mecanum" or base = "skid_steer"' in message and "wheels=" not in message and "\n" not in message
    robot = _load(tmp_path, text, base="mecanum")
    assert robot.base_kind == "mecanum" and (robot.base.mobility, robot.base.steerability) == (3, 0)
    assert robot.base.redundancy == 1 and robot.actuators[:4] == robot.base.wheel_joints
    gammas = {w.joint: math.degrees(w.roller_angle) for w in robot.base.wheels}
    assert gammas == pytest.approx({"wheel_front_left_joint": 45.0, "wheel_front_right_joint": -45.0,
                                    "wheel_rear_left_joint": -45.0, "wheel_rear_right_joint": 45.0})  # fmt: skip
    assert robot.reduced_model.nq == 3 + len(bu.ARM_JOINTS)  # wheels locked: q = [x_F, y_F, phi, arm...]
    info_text = robot_info(robot)
    assert "base: mecanum" in info_text and "(delta_m, delta_s) = (3, 0)" in info_text
    assert "Swedish (mecanum), rollers at +45.0 deg" in info_text


def test_a_wheel_name_saying_mecanum_or_skid_decides(tmp_path):
    text = bu.mecanum_urdf(bu.Base()).replace("wheel_front_left_link", "mecanum_front_left_link")
    assert _load(tmp_path, text).base_kind == "mecanum"
    skid = bu.skid_steer_urdf(bu.Base()).replace("wheel_rear_right_joint", "skid_rear_right_joint")
    robot = _load(tmp_path, skid)
    assert robot.base_kind == "skid_steer" and robot.base.rule == "from the wheel names"
    assert all(w.role == "fixed" for w in robot.base.wheels) and robot.base.mobility == 1


def test_tiago_pro_is_refused_with_its_omni_base_clue_and_loads_as_mecanum():
    with pytest.raises(RobotError) as info:
        load_robot("tiago_pro")
    message = str(info.value)
    assert "omni_base" in message and "no roller is modelled" in message and "wheels=" not in message
    robot = load_robot("tiago_pro", base="mecanum")
    assert robot.base_kind == "mecanum" and len(robot.base.wheels) == 4
    assert {round(math.degrees(w.roller_angle)) for w in robot.base.wheels} == {45, -45}


def test_pr2_like_casters_are_steered_wheel_pairs_and_every_motor_is_an_actuator(tmp_path):
    robot = _load(tmp_path, bu.caster_pr2_urdf())
    base = robot.base
    assert base.kind == "caster" and len(base.wheels) == 8 and len(base.steering_joints) == 4
    assert all(w.role == "steered" and abs(abs(w.beside) - 0.049) < 1e-9 for w in base.wheels)
    assert len(base.actuated) == 12 and robot.actuators[:12] == base.actuated
    assert (base.mobility, base.steerability) == (1, 2) and base.mobility + base.steerability == 3
    assert all(robot.joint_kind(s) == "steering" for s in base.steering_joints)


def test_off_centred_casters_powered_or_passive(tmp_path):
    passive = _load(tmp_path, bu.offset_caster_urdf(bu.Base(caster_offset=0.03)))
    assert passive.is_differential  # the passive casters are support points, as before
    powered = _load(tmp_path, bu.offset_caster_urdf(bu.Base(caster_offset=0.03), powered=True))
    assert powered.base_kind == "caster" and powered.base.mobility == 3
    assert all(
        w.role == "caster" and w.trail == pytest.approx(0.03) and w.steering_powered for w in powered.base.wheels
    )
    assert "off-centred caster" in robot_info(powered)


def test_a_car_has_one_freedom_and_one_steering_direction(tmp_path):
    robot = _load(tmp_path, bu.car_urdf(bu.Base(arm=False)))
    assert robot.base_kind == "steered" and (robot.base.mobility, robot.base.steerability) == (1, 1)
    roles = {w.joint: (w.role, w.powered) for w in robot.base.wheels}
    assert roles["wheel_front_left_joint"] == ("steered", False) and roles["wheel_rear_left_joint"] == ("fixed", True)
    assert "wheel_front_left_joint" not in robot.actuators and "steer_front_left_joint" in robot.actuators


def test_fixed_wheels_that_cannot_all_roll_are_refused(tmp_path):
    """Two wheels on parallel axles and a third turned across them: no motion keeps all three from slipping."""
    turned = wheel("right").replace('rpy="0 0 0"', 'rpy="0 0 0.5"').replace('xyz="0.0 ', 'xyz="-0.3 ')
    front = wheel("left").replace("wheel_left", "front_left").replace('xyz="0.0 ', 'xyz="0.3 ')
    steer = (link("steer_link") + joint("steer_joint", "base_link", "steer_link", "0.3 -0.25 0.1", axis="0 0 1",
                                        extra='<limit effort="10" velocity="5"/>')  # fmt: skip
             + wheel("left").replace("wheel_left", "steered").replace('"base_link"', '"steer_link"')
             .replace('xyz="0.0 0.25 0.1"', 'xyz="0 0 0"'))  # fmt: skip
    text = robot_text(wheel("left"), front, turned, steer)
    with pytest.raises(RobotError, match="cannot all roll.*degree of mobility 0"):
        _load(tmp_path, text)


def test_bad_base_options_are_one_line(tmp_path):
    text = bu.mecanum_urdf(bu.Base())
    with pytest.raises(RobotError, match="base must be one of differential, mecanum, skid_steer, steered, caster"):
        _load(tmp_path, text, base="omni")
    with pytest.raises(RobotError, match="roller_angles names 'nope'"):
        _load(tmp_path, text, base="mecanum", roller_angles={"nope": 45.0})
    with pytest.raises(RobotError, match="track applies to a differential drive"):
        _load(tmp_path, text, base="mecanum", track=0.4)
    with pytest.raises(RobotError, match="needs a wheel below a powered vertical steering joint"):
        _load(tmp_path, text, base="caster")
    np.testing.assert_equal(_load(tmp_path, text, base="mecanum", wheel_radius=0.1).wheels[0].radius, 0.1)


def test_roller_angles_on_a_differential_drive_are_refused(tmp_path):
    """They were dropped silently (exit 0): a differential drive has no rollers, the user meant another robot."""
    text = bu.offset_caster_urdf(bu.Base(caster_offset=0.03))
    with pytest.raises(RobotError, match="roller_angles apply to a mecanum base, not to a differential drive"):
        _load(tmp_path, text, roller_angles={"wheel_left_joint": 45.0})


def test_a_steered_base_named_differential_is_refused(tmp_path):
    """A car named base = "differential" crashed (ValueError from max()) or, with an arm, ran its steered front
    wheels as arm joints off the ground: a wrong model."""
    for arm in (False, True):
        folder = tmp_path / str(arm)
        folder.mkdir()
        with pytest.raises(RobotError, match="base = 'differential', but wheels below powered steering joints"):
            _load(folder, bu.car_urdf(bu.Base(arm=arm)), base="differential")


@pytest.mark.parametrize(
    ("radius", "message"),
    [
        ("-0.08", "link 'wheel_front_left_link' collision radius must be >= 0 \\[m\\], got '-0.08'"),
        ("0", "joint 'wheel_front_left_joint' turns about a horizontal axis like a wheel, but its link"),
    ],
)
def test_a_wheel_of_negative_or_zero_radius_is_refused(tmp_path, radius, message):
    """A cylinder of radius -0.08 m (its lowest point 0.16 m up) or 0 (a locked caster then) dropped that wheel
    from the base, and the base ran on three wheels, exit 0."""
    b = bu.Base()
    text = bu.mecanum_urdf(b).replace(f'radius="{b.radius!r}"', f'radius="{radius}"', 1)
    with pytest.raises(RobotError, match=message):
        _load(tmp_path, text, base="mecanum")


def test_roller_angles_on_a_steered_or_skid_base_found_by_the_rule_are_refused(tmp_path):
    """A car (steered, found from the geometry) or a base whose wheel names say skid took them silently."""
    car = tmp_path / "car"
    car.mkdir()
    with pytest.raises(RobotError, match="roller_angles apply to a mecanum base, not to one with steered wheels"):
        _load(car, bu.car_urdf(), roller_angles={"wheel_front_left_joint": 45.0})
    skid = bu.skid_steer_urdf(bu.Base(arm=False)).replace("wheel_", "skid_wheel_")
    with pytest.raises(RobotError, match="roller_angles apply to a mecanum base, not to a skid_steer one"):
        _load(tmp_path, skid, roller_angles={"skid_wheel_front_left_joint": 45.0})


def test_assumed_roller_angles_are_said_and_given_ones_are_not(tmp_path):
    """A URDF rarely models the rollers: the X arrangement's default is an assumption, warned; given angles are not."""
    from mobman.errors import MobmanWarning

    path = write(tmp_path, bu.mecanum_urdf(bu.Base()))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = load_robot(path, base="mecanum", roller_angles={"wheel_front_left_joint": 45.0})
    said = [str(w.message) for w in caught if issubclass(w.category, MobmanWarning)]
    assert len(said) == 1 and said == list(robot.notes), said
    assumed = said[0].split("the roller angles of ")[1].split(" are assumed")[0].split(", ")
    assert sorted(assumed) == ["wheel_front_right_joint", "wheel_rear_left_joint", "wheel_rear_right_joint"], said
    every = {w.joint: 45.0 for w in robot.base.wheels}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        load_robot(path, base="mecanum", roller_angles=every)
    assert not [w for w in caught if issubclass(w.category, MobmanWarning)]


def test_a_base_named_caster_or_steered_must_fit_its_wheels(tmp_path):
    """base = "caster" was taken on a car (its wheels on their steering axes) and "steered" on trailing casters:
    the kind printed and the wheels' roles then disagreed, and a caster's swivel history was not what the user said."""
    with pytest.raises(RobotError, match="base = 'caster', but every steered wheel touches the ground on its steering"):
        _load(tmp_path, bu.car_urdf(bu.Base(arm=False)), base="caster")
    offset = bu.offset_caster_urdf(bu.Base(caster_offset=0.03), powered=True)
    with pytest.raises(RobotError, match=r"base = 'steered', but wheels trail .*\+0\.0300 m.*name it base = 'caster'"):
        _load(tmp_path, offset, base="steered")
    assert _load(tmp_path, bu.car_urdf(bu.Base(arm=False)), base="steered").base_kind == "steered"
    pr2 = _load(tmp_path, bu.caster_pr2_urdf(), base="steered")  # wheel pairs beside the axis: steered wheels
    assert pr2.base_kind == "steered" and all(w.role == "steered" for w in pr2.base.wheels)
    info = robot_info(_load(tmp_path, bu.caster_pr2_urdf()))
    assert info.count("caster wheel (a steered standard wheel of a pair)") == 8, info


@pytest.mark.parametrize("angle", [0.001, -0.001, 179.999, 4.9, -175.5])
def test_roller_angles_near_the_spin_axis_are_refused(tmp_path, angle):
    """Rollers at 0.001 deg to the spin axis were taken: the wheel rate grows as cot(gamma) (57,296 times the
    sideways speed / r there), a wheel no base is built with."""
    text = bu.mecanum_urdf(bu.Base())
    with pytest.raises(RobotError, match=rf"roller angle of 'wheel_front_left_joint' is {angle!r} deg, within 5 deg"):
        _load(tmp_path, text, base="mecanum", roller_angles={"wheel_front_left_joint": angle})


def test_roller_angles_just_beyond_the_bound_load(tmp_path):
    robot = _load(tmp_path, bu.mecanum_urdf(bu.Base()), base="mecanum", roller_angles={"wheel_front_left_joint": 5.1})
    gamma = {w.joint: w.roller_angle for w in robot.base.wheels}["wheel_front_left_joint"]
    assert gamma == pytest.approx(math.radians(5.1))


def test_transmission_reductions_are_read_and_said(tmp_path):
    """PR2's wheel and caster transmissions reduce by 79.2 and TIAGo's wrist is a differential: the efforts are the
    joints' while a user sizing motors needs the motor side; said in info and the summary instead of left out."""
    from mobman.robot.urdf_tree import parse_tree

    older = ('<transmission name="t_old"><type>pr2_mechanism_model/SimpleTransmission</type>'
             '<joint name="arm_2_joint"/><actuator name="m_old"/><mechanicalReduction>50</mechanicalReduction>'
             "</transmission>")  # fmt: skip
    coupled = ('<transmission name="wrist"><type>DifferentialTransmission</type><joint name="arm_1_joint"/>'
               '<joint name="arm_3_joint"/><actuator name="a"/><actuator name="b"/></transmission>')  # fmt: skip
    text = bu.caster_pr2_urdf().replace("</robot>", older + coupled + "</robot>")
    tree = parse_tree(text, "test")
    reductions = dict(tree.reductions)
    assert reductions["fl_caster_rotation_joint"] == -bu.CASTER_REDUCTION and reductions["arm_2_joint"] == 50.0
    assert "torso_lift_joint" not in reductions  # n = 1: nothing to say
    assert tree.coupled == ("arm_1_joint", "arm_3_joint")
    info = robot_info(_load(tmp_path, text))
    assert f"|n| = {bu.CASTER_REDUCTION:.6g}: fl_caster_rotation_joint" in info and "|n| = 50: arm_2_joint" in info
    assert "transmissions couple arm_1_joint, arm_3_joint" in info


def test_four_fixed_wheels_named_differential_point_at_the_base_keys(tmp_path):
    """The refusal said mecanum and skid-steer bases were not supported yet (they are): it names the keys now."""
    with pytest.raises(RobotError) as info:
        _load(tmp_path, bu.mecanum_urdf(bu.Base()), base="differential")
    assert 'name it with base = "mecanum" or base = "skid_steer"' in str(info.value)
    assert "not support" not in str(info.value)


ROCKER_WHEELS = ("front_left_wheel_joint", "front_right_wheel_joint", "rear_left_wheel_joint", "rear_right_wheel_joint")


def test_wheels_on_an_unpowered_rocker_are_ground_wheels(tmp_path):
    """Ridgeback's front wheels hang from a roll rocker (revolute about x, no motor). They were skipped as arm
    joints: the rear pair loaded as a differential drive with the rocker and both front wheels as actuators
    turning in the air, exit 0. They are ground wheels; the rocker is a suspension, locked."""
    text = bu.rocker_urdf(bu.Base())
    with pytest.raises(RobotError, match=r"4 fixed wheels touch the ground \(front_left_wheel_joint") as info:
        _load(tmp_path, text)
    assert 'base = "mecanum" or base = "skid_steer"' in str(info.value) and "\n" not in str(info.value)
    robot = _load(tmp_path, text, base="mecanum")
    assert sorted(robot.base.wheel_joints) == sorted(ROCKER_WHEELS) and robot.actuators == robot.base.wheel_joints
    assert robot.suspension == ("front_rocker",) and robot.joint_kind("front_rocker") == "passive"
    b = bu.Base()
    centres = {w.joint: w.centre for w in robot.base.wheels}
    assert centres["front_left_wheel_joint"] == pytest.approx(b.wheel_centres()["front_left"])
    assert centres["rear_right_wheel_joint"] == pytest.approx(b.wheel_centres()["rear_right"])
    assert all(w.radius == pytest.approx(b.radius) for w in robot.base.wheels)


def test_ground_wheels_below_a_powered_tilted_joint_are_refused_unless_it_is_named_passive(tmp_path):
    """A motor on the rocker: it could be an arm joint, so the wheels below it are not taken as ground wheels,
    but they touch the ground: refused, naming them (the base would run on the rear pair with exit 0)."""
    text = bu.rocker_urdf(bu.Base(), rocker_transmission=True)
    with pytest.raises(RobotError, match=r"front_left_wheel_joint \(below front_rocker\)") as info:
        _load(tmp_path, text, base="mecanum")
    assert "passive" in str(info.value) and "\n" not in str(info.value)
    robot = _load(tmp_path, text, base="mecanum", passive=["front_rocker"])
    assert sorted(robot.base.wheel_joints) == sorted(ROCKER_WHEELS)


def test_info_of_any_base_lists_every_joint_with_its_limits(tmp_path):
    """info on a base that is not a differential drive printed only "joint kind" (no mass, limits or units, no
    word of a missing limit or of the suspension found) under the legend of the limits it did not show."""
    folder = tmp_path / "mecanum"
    folder.mkdir()
    text = robot_info(_load(folder, bu.mecanum_urdf(bu.Base()), base="mecanum"))
    row = next(line for line in text.splitlines() if line.startswith("wheel_front_left_joint "))
    assert row.split() == ["wheel_front_left_joint", "continuous", "wheel", "1.000", "-", "-", "20", "10",
                           "[rad,", "rad/s,", "N", "m]"]  # fmt: skip
    assert "mass [kg]" in text and "arm_2_joint" in text
    text = robot_info(_load(tmp_path, bu.rocker_urdf(bu.Base()).replace('<limit effort="10" velocity="20"/>', ""),
                            base="skid_steer"))  # fmt: skip
    assert "a suspension): front_rocker" in text
    assert "warning: no URDF effort limit: front_left_wheel_joint" in text


@pytest.mark.parametrize(
    "element",
    ['<joint name="w" type="continuous"><origin rpy="0 0 3.14" xyz="0 1 2"/></joint>',
     "<joint type='continuous' name='w'><origin xyz='0 1 2' rpy='0 0 3.14'></origin></joint>",
     '<joint name="w" type="continuous"><origin rpy="0 0 3.14"/></joint>',
     '<joint name="w" type="continuous"><parent link="a"/></joint>'],
)  # fmt: skip
def test_a_joint_origin_is_moved_whatever_its_attributes(element):
    from mobman.robot.urdf_tree import with_joint_origin

    other = '<joint name="w2" type="fixed"><origin xyz="5 5 5"/></joint>'
    text = with_joint_origin(f"<robot>{element}{other}</robot>", "w", (0.25, -1.0, 3.0))
    assert re.search(r"""<joint [^>]*name=["']w["'][^>]*>.*?xyz="0.25 -1.0 3.0".*?</joint>""", text)
    assert other in text and text.count("xyz=") == 2 and ("3.14" in text) == ("3.14" in element)


def test_a_powered_steering_joint_named_passive_is_said_to_be_one(tmp_path):
    """youBot's description puts each wheel below a powered caster joint (its mecanum wheels modelled for
    Gazebo): naming that joint passive was refused as 'a driven wheel'; the refusal names what it is."""
    with pytest.raises(RobotError, match=r"'steer_front_left_joint' cannot be passive: it is the powered steering "
                                         r"joint of wheel_front_left_joint \(a transmission"):  # fmt: skip
        _load(tmp_path, bu.steered_beside_urdf(beside=0.0), passive=("steer_front_left_joint",))
    with pytest.raises(RobotError, match=r"'wheel_front_left_joint' cannot be passive: it is a driven wheel$"):
        _load(tmp_path, bu.steered_beside_urdf(beside=0.0), passive=("wheel_front_left_joint",))


def test_wheels_below_powered_steering_joints_named_passive_make_a_named_mecanum_base(tmp_path):
    """youBot's description models each mecanum wheel below a powered caster joint (for Gazebo): mobman took it
    for a swerve drive and base = "mecanum" was refused with no way out. Its steering joints named passive are
    locked at 0 and the wheels below them are the mecanum base's fixed wheels: the spins are Lynch and Park's X
    arrangement, r w = v_x -+ v_y -+ (l + w) omega, to 1e-12."""
    from mobman.dynamics.inverse import torques
    from mobman.motion import Motion

    text = bu.steered_beside_urdf(bu.Base(arm=False), right_yaw=0.0, beside=0.0)
    steering = tuple(f"steer_{c}_joint" for c in ("front_left", "front_right", "rear_left", "rear_right"))
    with pytest.raises(RobotError, match=r"name their steering joints passive to lock them at 0 and make those "
                                         r"wheels fixed \(passive = \['steer_front_left_joint'"):  # fmt: skip
        _load(tmp_path, text, base="mecanum")
    robot = _load(tmp_path, text, base="mecanum", passive=steering)
    assert robot.base_kind == "mecanum" and [w.role for w in robot.base.wheels] == ["swedish"] * 4
    assert all(robot.joint_kind(name) == "passive" for name in steering)
    t = np.linspace(0.0, 1.0, 11)
    n = len(t)
    vel = np.tile([0.3, -0.2, 0.5], (n, 1))  # world frame, heading 0 at t = 0
    pose = np.column_stack([0.3 * t, -0.2 * t, 0.5 * t])
    result = torques(robot, Motion(t, pose, vel, np.zeros((n, 3)), np.zeros((n, 0))))
    c, s = np.cos(pose[:, 2]), np.sin(pose[:, 2])
    vx, vy, om = c * vel[:, 0] + s * vel[:, 1], -s * vel[:, 0] + c * vel[:, 1], vel[:, 2]
    b = bu.Base(arm=False)
    lw = b.wheelbase / 2 + b.track / 2
    expected = {"front_left": vx - vy - lw * om, "front_right": vx + vy + lw * om,
                "rear_left": vx + vy - lw * om, "rear_right": vx - vy + lw * om}  # fmt: skip
    for corner, rate in expected.items():
        k = robot.base_joints.index(f"wheel_{corner}_joint")
        np.testing.assert_allclose(b.radius * result.wheel_rate[:, k], rate, atol=1e-12)
