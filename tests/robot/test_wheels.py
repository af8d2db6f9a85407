"""The wheel finder on descriptions as they come: shapes, radii, tracks, casters, refusals (URDFs built here)."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from mobman import RobotError, load_robot, sample_motion, time_grid
from mobman.dynamics import torques
from mobman.errors import MobmanWarning
from mobman.motion import JointMotions
from mobman.trajectories import Unicycle
from tests.support.urdfs import CYLINDER, B, R, caster, joint, link, mesh_geometry, prism_stl, robot_text, wheel, write

RADIUS_TOL = 1e-9  # [m] radius or track against its closed form
FACETED_TOL = 0.005  # [-] a faceted cylinder's radius within 0.5 % of its circumradius (the figure)
RATE_TOL = 1e-9  # [rad/s]


def test_sphere_wheels_are_found_without_being_named(tmp_path):
    sphere = f'<geometry><sphere radius="{R}"/></geometry>'
    robot = load_robot(write(tmp_path, robot_text(wheel("left", sphere), wheel("right", sphere))))
    assert (robot.wheels[0].joint, robot.wheels[1].joint) == ("wheel_left_joint", "wheel_right_joint")
    assert robot.wheels[0].radius == pytest.approx(R, abs=RADIUS_TOL) and robot.track == pytest.approx(B, abs=1e-12)
    assert robot.wheel_radius_source == "collision sphere" and robot.wheels_rule == "found by the wheel rule"


def test_faceted_cylinder_mesh_gives_its_circumradius(tmp_path):
    """24 facets with an edge's midpoint straight down: the extent below the axle is R cos(pi/24), 0.86 % short."""
    prism_stl(tmp_path / "tyre.stl", R, 24, 0.04, -np.pi / 2 + np.pi / 24)
    geometry = mesh_geometry("tyre.stl")
    robot = load_robot(write(tmp_path, robot_text(wheel("left", geometry), wheel("right", geometry))))
    assert abs(robot.wheels[0].radius - R) <= FACETED_TOL * R
    assert robot.wheel_radius_source == "collision mesh (circumradius about the axle)"


def test_box_shaped_mesh_gives_half_its_height_not_its_corner(tmp_path):
    """A 2r x w x 2r box mesh (8 vertices): the radius is r, not the corner's sqrt(2) r; the guess is said."""
    prism_stl(tmp_path / "block.stl", R * math.sqrt(2), 4, 0.04, np.pi / 4)  # corners at 45 deg: a square of side 2r
    geometry = mesh_geometry("block.stl")
    with pytest.warns(MobmanWarning, match=r"the wheel radius 0\.1 m is a guess"):
        robot = load_robot(write(tmp_path, robot_text(wheel("left", geometry), wheel("right", geometry))))
    assert robot.wheels[0].radius == pytest.approx(R, abs=RADIUS_TOL)
    assert "not round: its extent below the axle" in robot.wheel_radius_source


def test_box_primitive_wheel_gives_half_its_height(tmp_path):
    box = f'<geometry><box size="{2 * R} 0.04 {2 * R}"/></geometry>'
    with pytest.warns(MobmanWarning, match="is a guess"):
        robot = load_robot(write(tmp_path, robot_text(wheel("left", box), wheel("right", box))))
    assert robot.wheels[0].radius == pytest.approx(R, abs=RADIUS_TOL)
    assert robot.wheel_radius_source == "collision box (half its height below the axle)"


def test_visual_shape_is_used_when_there_is_no_collision_and_called_a_guess(tmp_path):
    text = robot_text(wheel("left", None, visual=CYLINDER), wheel("right", None, visual=CYLINDER))
    with pytest.warns(MobmanWarning, match="guessed: the link has no collision shape"):
        robot = load_robot(write(tmp_path, text))
    assert robot.wheels[0].radius == pytest.approx(R, abs=RADIUS_TOL)


HUB = 0.013  # [m] the tread's centre lies this far outward of the wheel frame (a frame on the hub face)


def _hub_face_robot(tmp_path: Path) -> Path:
    def tyre(sign: int) -> str:
        return (f'<origin xyz="0 {sign * HUB} 0" rpy="1.5707963267948966 0 0"/>'
                f'<geometry><cylinder radius="{R}" length="0.04"/></geometry>')  # fmt: skip

    return write(tmp_path, robot_text(wheel("left", tyre(1)), wheel("right", tyre(-1))))


def test_track_is_measured_between_the_treads_and_wheel_rates_follow_it(tmp_path):
    """Eq. (2) with b = 0.5 + 2 x 0.013 m: theta_dot_l,r = (v -+ omega b / 2) / r, not with the joint origins'."""
    robot = load_robot(_hub_face_robot(tmp_path))
    b = B + 2 * HUB
    assert robot.track == pytest.approx(b, abs=RADIUS_TOL)
    assert "between the treads' centres" in robot.track_source and "13.0 mm" in robot.track_source
    v, omega = 0.3, 0.4
    platform = Unicycle([v], [omega], robot.reference_offset, (0.0, 1.0))
    result = torques(robot, sample_motion(platform, JointMotions(()), time_grid(1.0, 0.05)))
    expected = np.array([(v - omega * b / 2) / R, (v + omega * b / 2) / R])
    np.testing.assert_allclose(result.wheel_rate, np.broadcast_to(expected, result.wheel_rate.shape), atol=RATE_TOL)


def test_track_and_radius_can_be_given(tmp_path):
    robot = load_robot(_hub_face_robot(tmp_path), track=0.55, wheel_radius=0.11)
    assert (robot.track, robot.wheels[0].radius) == (0.55, 0.11)
    assert (robot.track_source, robot.wheel_radius_source) == ("given (track)", "given (wheel_radius)")
    assert dict(robot.options)["track"] == 0.55  # a result's sidecar loads the same robot again
    with pytest.raises(RobotError, match="track must be a positive number of metres, got -1"):
        load_robot(_hub_face_robot(tmp_path), track=-1)


def test_caster_wheels_under_swivels_are_casters_not_driven_wheels(tmp_path):
    casters = [
        caster(f"caster_{i}", x, y)
        for i, (x, y) in enumerate([(0.25, 0.15), (0.25, -0.15), (-0.25, 0.15), (-0.25, -0.15)])
    ]
    robot = load_robot(write(tmp_path, robot_text(wheel("left"), wheel("right"), *casters)))
    assert robot.actuators[:2] == ("wheel_left_joint", "wheel_right_joint")
    assert sum(kind == "locked caster" for _, kind in robot.joint_kinds) == 8
    from mobman.analysis.contact import contact_geometry

    geom = contact_geometry(robot)
    assert set(geom.names[2:]) == {f"caster_{i}_wheel_link" for i in range(4)}
    np.testing.assert_allclose(geom.points[2:, 0], [0.23, 0.23, -0.27, -0.27], atol=1e-12)  # below each axle


def test_four_ground_wheels_are_refused_until_the_base_is_named_and_never_pointed_to_a_wheel_pair(tmp_path):
    front = [wheel(s).replace("wheel_", "front_") for s in ("left", "right")]
    text = robot_text(*(w.replace('xyz="0.0 ', 'xyz="0.3 ') for w in front), wheel("left"), wheel("right"))
    path = write(tmp_path, text)
    with pytest.raises(RobotError) as info:
        load_robot(path)
    message = str(info.value)
    assert "4 fixed wheels touch the ground" in message and "mecanum or a skid-steer base" in message
    assert 'base = "mecanum"' in message and "--wheels" not in message and "wheels=(" not in message
    # naming two of them as a differential drive (the old hint) would make the others frictionless casters
    with pytest.raises(RobotError, match="frictionless support points, a wrong model"):
        load_robot(path, wheels=("front_left_joint", "front_right_joint"))
    assert load_robot(path, base="skid_steer").base_kind == "skid_steer"


def test_no_wheels_names_the_candidates_and_a_command_line_that_works(tmp_path):
    bare = joint("spin_joint", "base_link", "spin_link", "0 0 0.1", axis="0 0 1") + link("spin_link")
    with pytest.raises(RobotError) as info:
        load_robot(write(tmp_path, robot_text(bare, wheel("left"))))
    message = str(info.value)
    assert "no coaxial pair of wheels" in message and "wheel_left_joint (y=0.25 m" in message
    assert "spin_joint (axis" in message and "--wheels LEFT RIGHT" in message and "wheels=(" not in message
    assert "\n" not in message


def test_wheel_joints_that_are_not_continuous_are_named_in_the_refusal(tmp_path):
    """Neobotix's MP-400 description fixes its wheel joints, MPO-700's makes them revolute (+-1e16 rad): the
    refusal said "continuous joints ...: none" and pointed at --wheels, which refuses them too."""
    fixed = wheel("left").replace('type="continuous"', 'type="fixed"')
    revolute = (
        wheel("right")
        .replace('type="continuous"', 'type="revolute"')
        .replace('effort="10"', 'lower="-1e16" upper="1e16" effort="10"')
    )
    with pytest.raises(RobotError) as info:
        load_robot(write(tmp_path, robot_text(fixed, revolute)))
    message = str(info.value)
    assert "joints named as wheels are not continuous: wheel_left_joint (fixed), wheel_right_joint (revolute)" in (
        message
    )
    assert "a wheel mobman drives is a continuous joint" in message and "\n" not in message
    assert message.endswith("make them continuous in a copy of the URDF (naming them does not: --wheels needs "
                            "continuous joints)")  # it pointed at --wheels, which refuses them  # fmt: skip


def test_wheels_turning_about_the_root_z_ask_whether_the_root_frame_has_y_up(tmp_path):
    """AgileX's Ranger Mini v2 is a CAD export whose root link has y up: every wheel turns about its z. The
    refusal said each axis "is not lateral"; it now asks about the frame. Caster swivels (about z, carrying
    their wheels) do not raise the question."""
    turned = [
        link(f"wheel_{side}_link", CYLINDER.replace("1.5707963267948966 0 0", "0 0 0"))
        + joint(f"wheel_{side}_joint", "base_link", f"wheel_{side}_link", f"0 {R} {sign * B / 2}", axis="0 0 1")
        for side, sign in (("left", 1), ("right", -1))
    ]
    with pytest.raises(RobotError, match=r"turns about the root link's z \(wheel_left_joint, wheel_right_joint\)"):
        load_robot(write(tmp_path, robot_text(*turned)))
    swivels = caster("front", 0.3, 0.0) + caster("rear", -0.3, 0.0)
    with pytest.raises(RobotError) as info:
        load_robot(write(tmp_path, robot_text(swivels), "casters.urdf"))
    assert "root link's z" not in str(info.value)


def test_a_wheel_axis_along_minus_y_is_refused_saying_what_to_change(tmp_path):
    flipped = wheel("right").replace('<axis xyz="0 1 0"/>', '<axis xyz="0 -1 0"/>')
    with pytest.raises(
        RobotError, match=r"'wheel_right_joint' has its axis along -y.*axes along \+y in the root frame"
    ):
        load_robot(write(tmp_path, robot_text(wheel("left"), flipped)))


def test_joints_between_root_and_wheels_are_found_passive(tmp_path):
    """A suspension: prismatic joints carrying the wheels are locked without being named, and said so."""

    def suspended(side: str, sign: int) -> str:
        return (link(f"susp_{side}_link") + joint(f"susp_{side}_joint", "base_link", f"susp_{side}_link",
                                                  f"0 {sign * B / 2} {R}", kind="prismatic", axis="0 0 1",
                                                  extra='<limit lower="-0.01" upper="0.01" effort="0" velocity="0"/>')
                + link(f"wheel_{side}_link", CYLINDER)
                + joint(f"wheel_{side}_joint", f"susp_{side}_link", f"wheel_{side}_link", "0 0 0"))  # fmt: skip

    robot = load_robot(write(tmp_path, robot_text(suspended("left", 1), suspended("right", -1))))
    assert robot.suspension == ("susp_left_joint", "susp_right_joint")
    assert robot.joint_kind("susp_left_joint") == "passive" and "susp_left_joint" not in robot.actuators
    from mobman.robot.robot import robot_info

    assert "found (between the root link and a driven wheel: a suspension): susp_left_joint" in robot_info(robot)


def test_transmissions_that_name_other_joints_are_a_warning(tmp_path):
    spare = link("spare_link", CYLINDER) + joint("spare_joint", "base_link", "spare_link", "0 0 0.5", axis="0 0 1")
    transmission = '<transmission name="t"><joint name="spare_joint"/></transmission>'
    with pytest.warns(MobmanWarning, match="the URDF's transmissions name spare_joint and not wheel_left_joint"):
        load_robot(write(tmp_path, robot_text(wheel("left"), wheel("right"), spare, transmission)))


def test_wide_names_keep_the_info_table_aligned(tmp_path):
    from mobman.robot.robot import robot_info

    long_name = "a_joint_whose_name_is_much_wider_than_the_column"
    arm = link("arm_link") + joint(long_name, "base_link", "arm_link", "0 0 0.4", kind="revolute", axis="0 0 1",
                                   extra='<limit lower="0" upper="0" effort="5" velocity="1"/>')  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MobmanWarning)
        robot = load_robot(write(tmp_path, robot_text(wheel("left"), wheel("right"), arm)))
    lines = robot_info(robot).splitlines()
    header = next(line for line in lines if line.startswith("joint "))
    row = next(line for line in lines if line.startswith(long_name))
    assert row.index("revolute") == header.index("kind")
    assert row.split()[3:5] == ["-", "-"]  # equal lower and upper limits: none, as the summary prints them
    assert math.isinf(robot.actuator_limits(long_name).upper)


def test_a_transmitted_continuous_joint_an_arm_carries_is_not_taken_for_a_wheel(tmp_path):
    """LoCoBot (Create 3): its transmissions name the arm's joints, its continuous gripper among them, and none
    of its wheels; the warning said the transmissions name 'gripper' and not the wheels, as if the gripper could
    be one. A continuous joint below an arm joint is left out of that comparison."""
    arm = link("arm_link") + joint("arm_joint", "base_link", "arm_link", "0 0 0.4", kind="revolute", axis="0 0 1",
                                   extra='<limit lower="-1" upper="1" effort="5" velocity="1"/>')  # fmt: skip
    grip = link("grip_link", CYLINDER) + joint("grip_joint", "arm_link", "grip_link", "0.2 0 0")
    transmission = '<transmission name="t"><joint name="grip_joint"/></transmission>'
    with warnings.catch_warnings():
        warnings.simplefilter("error", MobmanWarning)
        robot = load_robot(write(tmp_path, robot_text(wheel("left"), wheel("right"), arm, grip, transmission)))
    assert robot.actuators[:2] == ("wheel_left_joint", "wheel_right_joint")
