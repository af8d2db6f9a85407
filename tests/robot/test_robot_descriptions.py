"""Robot descriptions as they come: wheel radius sources, passive joints, end effector; URDFs that must be refused."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from mobman import RobotError, load_robot, sample_motion, soft_motion, time_grid
from mobman.dynamics.inverse import torques
from mobman.robot.paper_parameters import PaperParameters
from mobman.trajectories import Unicycle

DATA = Path(__file__).parents[1] / "data"
WHEELS = ("wheel_left_joint", "wheel_right_joint")
RADIUS_TOL = 1e-12  # [m] radius against its closed form
POSE_TOL = 1e-12  # [m]
TORQUE_TOL = 1e-9  # [N m or N]
MESH_VERTEX_RADIUS, MESH_SCALE = 0.2, 0.5  # tests/data/wheel_prism.stl and its scale in mesh_wheels.urdf
SUSPENSION_LOWER = 0.002  # [m] lower limit of suspension.urdf's prismatic joints (0 lies outside their travel)


def test_sphere_wheels_are_found_and_can_be_named():
    assert load_robot(DATA / "sphere_wheels.urdf").actuators[:2] == WHEELS  # not below a swivel: driven wheels
    robot = load_robot(DATA / "sphere_wheels.urdf", wheels=WHEELS)
    assert robot.wheels[0].radius == pytest.approx(0.1, abs=RADIUS_TOL)
    assert robot.wheel_radius_source == "collision sphere"
    assert robot.track == pytest.approx(0.5, abs=POSE_TOL)


def test_mesh_wheel_radius_is_its_extent_about_the_axle():
    """The prism's vertices lie at 0.2 m from its axis, scaled by 0.5: a radius of 0.1 m."""
    robot = load_robot(DATA / "mesh_wheels.urdf", wheels=WHEELS)
    assert robot.wheels[0].radius == pytest.approx(MESH_VERTEX_RADIUS * MESH_SCALE, abs=RADIUS_TOL)
    assert robot.wheel_radius_source == "collision mesh (circumradius about the axle)"


def test_missing_mesh_is_named(tmp_path):
    text = (DATA / "mesh_wheels.urdf").read_text().replace("wheel_prism.stl", "/nonexistent/wheel.stl")
    (tmp_path / "robot.urdf").write_text(text)
    with pytest.raises(RobotError, match=r"mesh '/nonexistent/wheel.stl' is not found"):
        load_robot(tmp_path / "robot.urdf", wheels=WHEELS)


def test_trimesh_is_imported_only_for_mesh_wheels():
    code = (
        "import sys; from mobman.robot import load_robot; load_robot('tiago_no_hand'); print('trimesh' in sys.modules)"
    )
    env = {**os.environ, "PYTHONPATH": str(Path(__file__).parents[2])}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert out.stdout.strip() == "False"


def test_named_wheel_without_geometry_needs_a_radius():
    with pytest.raises(RobotError, match=r"wheel 'wheel_left_joint'.*give it with wheel_radius="):
        load_robot(DATA / "bare_wheels.urdf", wheels=WHEELS)
    robot = load_robot(DATA / "bare_wheels.urdf", wheels=WHEELS, wheel_radius=0.1)
    assert robot.wheels[1].radius == 0.1 and robot.wheel_radius_source == "given (wheel_radius)"
    with pytest.raises(RobotError, match="wheel_radius must be a positive number of metres, got -0.1"):
        load_robot(DATA / "bare_wheels.urdf", wheels=WHEELS, wheel_radius=-0.1)


def _motion(robot, duration=1.5):
    n = len(robot.arm_joints)
    arm = soft_motion(np.zeros(n), np.linspace(0.05, 0.2, n), jmax=2.0, amax=1.0, vmax=0.5)
    platform = Unicycle([0.1, 0.3], [0.0, 0.4], robot.reference_offset, (0.0, duration))
    return sample_motion(platform, arm, time_grid(duration, 0.05))


def test_passive_suspension_is_locked_and_not_an_actuator(tmp_path):
    """Locked at its lower limit (0 is outside its travel): the same as the URDF with fixed joints there."""
    passive = ("suspension_left_joint", "suspension_right_joint")
    free = load_robot(DATA / "suspension.urdf")
    assert free.suspension == passive and not set(passive) & set(free.actuators)  # found: they carry the wheels
    robot = load_robot(DATA / "suspension.urdf", passive=passive)
    assert not set(passive) & set(robot.actuators)
    assert robot.actuators == (*WHEELS, "lift_joint", "shoulder_joint", "elbow_joint")
    assert [robot.joint_kind(n) for n in passive] == ["passive", "passive"] and robot.passive == passive
    assert not any(robot.model.existJointName(n) for n in passive)
    # The independent twin: the suspension written as fixed joints at the lower limit.
    text = (DATA / "suspension.urdf").read_text()
    for side, y in (("left", 0.25), ("right", -0.25)):
        text = text.replace(
            f'name="suspension_{side}_joint" type="prismatic"', f'name="suspension_{side}_joint" type="fixed"'
        )
        text = text.replace(
            f'<origin xyz="0 {y} 0.1"/><axis xyz="0 0 1"/>', f'<origin xyz="0 {y} {0.1 + SUSPENSION_LOWER!r}"/>'
        )
    (tmp_path / "fixed.urdf").write_text(text)
    twin = load_robot(tmp_path / "fixed.urdf")
    for model, other in ((robot.model, twin.model),):
        data, odata = model.createData(), other.createData()
        pin.forwardKinematics(model, data, pin.neutral(model))
        pin.forwardKinematics(other, odata, pin.neutral(other))
        for wheel in WHEELS:
            np.testing.assert_allclose(data.oMi[model.getJointId(wheel)].translation,
                                       odata.oMi[other.getJointId(wheel)].translation, atol=POSE_TOL)  # fmt: skip
    np.testing.assert_allclose(torques(robot, _motion(robot)).tau, torques(twin, _motion(twin)).tau, atol=TORQUE_TOL)


@pytest.mark.parametrize(
    "passive, message",
    [
        (
            ("suspension_lft_joint",),
            "has no joint 'suspension_lft_joint' to make passive; did you mean 'suspension_left_joint'",
        ),
        (("wheel_left_joint",), "'wheel_left_joint' cannot be passive: it is a driven wheel"),
        (("tool_joint",), "'tool_joint' cannot be passive: it is fixed"),
    ],
)
def test_bad_passive_joints_are_named(passive, message):
    with pytest.raises(RobotError, match=message):
        load_robot(DATA / "suspension.urdf", passive=passive)


def test_end_effector_default_rule_and_names():
    robot = load_robot(DATA / "sphere_wheels.urdf", wheels=WHEELS)
    # The deepest actuated joint is the elbow (lift -> shoulder -> elbow); tool_link is 0.35 m from it.
    assert robot.end_effector == "tool_link"
    assert "the link farthest (0.3500 m) from 'elbow_joint'" in robot.end_effector_rule
    named = load_robot(DATA / "sphere_wheels.urdf", wheels=WHEELS, end_effector="forearm_link")
    assert named.end_effector == "forearm_link" and named.end_effector_rule == "given"
    with pytest.raises(RobotError, match="has no frame named 'tool_lnk'; did you mean 'tool_link'"):
        load_robot(DATA / "sphere_wheels.urdf", wheels=WHEELS, end_effector="tool_lnk")
    # TIAGo with its hand: the deepest chains are four fingers; they branch at arm_7_joint.
    tiago = load_robot("tiago")
    assert tiago.end_effector_rule.startswith("the link farthest") and "'arm_7_joint', where the 4 deepest" in (
        tiago.end_effector_rule
    )
    frame = tiago.reduced_model.frames[tiago.reduced_model.getFrameId(tiago.end_effector)]
    assert tiago.reduced_model.names[frame.parentJoint] == "arm_7_joint"


def _two_arms(tmp_path: Path) -> Path:
    """TIAGo++'s structure: a torso (prismatic) carrying two arms of two revolute joints each, on two wheels and
    a ball caster."""
    from tests.support.urdfs import joint, link, robot_text, wheel, write

    limit = '<limit lower="-2" upper="2" effort="20" velocity="2"/>'
    lift = '<limit lower="0" upper="0.3" effort="500" velocity="0.1"/>'
    parts = [link("ball", '<geometry><sphere radius="0.03"/></geometry>'),
             joint("ball_joint", "base_link", "ball", "-0.3 0 0.03", kind="fixed"),
             link("torso_link"),
             joint("torso_joint", "base_link", "torso_link", "0 0 0.5", kind="prismatic", axis="0 0 1", extra=lift)]
    for side, y in (("left", 0.2), ("right", -0.2)):
        parts += [link(f"arm_{side}_1_link"),
                  joint(f"arm_{side}_1_joint", "torso_link", f"arm_{side}_1_link", f"0 {y} 0", kind="revolute",
                        axis="0 0 1", extra=limit),
                  link(f"arm_{side}_2_link"),
                  joint(f"arm_{side}_2_joint", f"arm_{side}_1_link", f"arm_{side}_2_link", "0.3 0 0", kind="revolute",
                        extra=limit),
                  link(f"hand_{side}_link"),
                  joint(f"hand_{side}_joint", f"arm_{side}_2_link", f"hand_{side}_link", "0.3 0 0",
                        kind="fixed")]  # fmt: skip
    return write(tmp_path, robot_text(wheel("left"), wheel("right"), *parts))


def test_an_end_effector_where_two_arms_branch_is_said_to_be_a_guess(tmp_path, capsys):
    """TIAGo++ (tiago_dual): the deepest chains are its two arms, which part at the torso joint, so the default
    end effector is the torso's own link and a [payload] without a link sat there, said nowhere. Now a warning
    says the end effector is a guess (two branches of 1 kg or more: arms, not a hand's fingers), and the summary
    names the payload's frame."""
    import warnings as w

    from mobman.errors import MobmanWarning

    urdf = _two_arms(tmp_path)
    with pytest.warns(MobmanWarning, match=r"end effector 'torso_link' is a guess: the link farthest \(0.0000 m\) "
                                           r"from 'torso_joint', where 2 arms \(chains"):  # fmt: skip
        robot = load_robot(urdf)
    assert robot.end_effector == "torso_link"
    with w.catch_warnings():
        w.simplefilter("error", MobmanWarning)
        named = load_robot(urdf, end_effector="hand_left_link")  # named: no guess, no warning
    assert named.end_effector_rule == "given"
    from mobman.cli import main

    scenario = tmp_path / "s.toml"
    scenario.write_text(f'robot = "{urdf}"\n[time]\nduration = 0.2\ndt = 0.1\n[payload]\nmass = 2.0\n'
                        '[outputs]\nfigures = false\nanimation = false\n')  # fmt: skip
    assert main(["torques", str(scenario), "--out", str(tmp_path / "o")]) == 0
    summary = (tmp_path / "o" / "summary.txt").read_text()
    assert "payload: 2 kg at frame 'torso_link' (the end effector)" in summary
    assert "end effector 'torso_link' is a guess" in summary
    assert main(["torques", str(scenario), "--out", str(tmp_path / "s"), "--strict"]) == 2
    assert "is a guess" in capsys.readouterr().err


BASE = '<link name="base"/>'
WHEEL = '<link name="{0}"/><joint name="{0}_joint" type="continuous"><parent link="{1}"/><child link="{0}"/></joint>'


@pytest.mark.parametrize(
    "content, message",
    [
        ("<robot", "does not parse as URDF: not well-formed XML"),
        ("<robt name='x'/>", "its top element is <robt>, not <robot>"),
        ("<robot name='r'><link/></robot>", "a <link> element lacks its 'name' attribute"),
        ("<robot name='r'><link name='a'/><link name='b'/><link name='c'/>"
         "<joint name='j1' type='fixed'><parent link='a'/><child link='c'/></joint>"
         "<joint name='j2' type='fixed'><parent link='b'/><child link='c'/></joint></robot>",
         "link 'c' has two parent joints, 'j1' and 'j2'"),
        ("<robot name='r'><link name='a'/><link name='b'/>"
         "<joint name='j1' type='fixed'><parent link='a'/><child link='b'/></joint>"
         "<joint name='j2' type='fixed'><parent link='b'/><child link='a'/></joint></robot>",
         "the joints j1, j2 form a loop"),
        ("<robot name='r'><link name='a'/>"
         "<joint name='j' type='fixed'><parent link='a'/><child link='z'/></joint></robot>",
         "joint 'j' names child link 'z', which is not defined"),
        ("<robot name='r'><link name='a'/>"
         "<joint name='j' type='hinge'><parent link='a'/><child link='a'/></joint></robot>",
         "joint 'j' has type 'hinge'"),
        ("<robot name='r'><link name='a'/><link name='b'/></robot>", "2 links have no parent joint"),
        ("<robot name='r'><link name='a'><visual><origin xyz='0 0'/></visual></link></robot>",
         "link 'a' visual origin xyz must be 3 finite numbers, got '0 0'"),
        ("<robot name='r'><link name='a'><inertial><origin xyz='nan 0 0'/><mass value='1'/></inertial></link></robot>",
         "link 'a' inertial origin xyz must be 3 finite numbers, got 'nan 0 0'"),
        ("<robot name='r'><link name='a'><inertial><mass value='-2'/></inertial></link></robot>",
         "link 'a' inertial mass is negative: -2.0 kg"),
        ("<robot name='r'><link name='a'><inertial><mass value='inf'/></inertial></link></robot>",
         "link 'a' inertial mass value must be a finite number, got 'inf'"),
        ("<robot name='r'><link name='a'><inertial><mass value='1'/>"
         "<inertia ixx='1' ixy='0' ixz='0' iyy='1' iyz='0' izz='-0.5'/></inertial></link></robot>",
         r"link 'a' inertial has a negative moment of inertia: izz=-0.5 kg m\^2"),
        ("<robot name='r'><link name='a'><inertial><mass value='1'/>"
         "<inertia ixx='1' ixy='nan' ixz='0' iyy='1' iyz='0' izz='1'/></inertial></link></robot>",
         "link 'a' inertial inertia ixy must be a finite number, got 'nan'"),
        # urdfdom reads these as no mass, silently; Python's float() would take them
        ("<robot name='r'><link name='a'><inertial><mass value='4 '/></inertial></link></robot>",
         "link 'a' inertial mass value must be a finite number, got '4 '"),
        ("<robot name='r'><link name='a'><inertial><mass value='4_0'/></inertial></link></robot>",
         "link 'a' inertial mass value must be a finite number, got '4_0'"),
        ("<robot name='r'><link name='a'><visual><origin xyz='0 0x1 0'/></visual></link></robot>",
         "link 'a' visual origin xyz must be 3 finite numbers, got '0 0x1 0'"),
    ],
)  # fmt: skip
def test_bad_urdfs_are_one_line_naming_the_file(tmp_path, capfd, content, message):
    path = tmp_path / "robot.urdf"
    path.write_text(content)
    with pytest.raises(RobotError, match=message) as info:
        load_robot(path)
    assert str(path) in str(info.value) and "\n" not in str(info.value)
    assert capfd.readouterr().err == ""


def test_urdfdom_errors_do_not_reach_stderr(tmp_path, capfd):
    """A revolute joint without <limit> passes mobman's checks; urdfdom refuses it, and its C++ lines are silenced."""
    text = (DATA / "sphere_wheels.urdf").read_text()
    text = text.replace('<limit lower="-2.5" upper="2.5" effort="40" velocity="2"/>', "", 1)
    (tmp_path / "robot.urdf").write_text(text)
    with pytest.raises(RobotError, match="does not load into Pinocchio") as info:
        load_robot(tmp_path / "robot.urdf", wheels=WHEELS)
    assert str(tmp_path / "robot.urdf") in str(info.value) and "\n" not in str(info.value)
    captured = capfd.readouterr()
    assert captured.err == "" and captured.out == ""


def test_paths_that_are_not_files(tmp_path):
    fifo = tmp_path / "robot.fifo"
    os.mkfifo(fifo)
    outcome: list[BaseException] = []
    worker = threading.Thread(target=lambda: _catch(outcome, fifo), daemon=True)
    worker.start()
    worker.join(timeout=10.0)
    assert not worker.is_alive(), "loading a FIFO blocked"
    assert isinstance(outcome[0], RobotError) and "is not a regular file" in str(outcome[0])
    with pytest.raises(RobotError, match="is not a regular file"):
        load_robot(tmp_path)
    with pytest.raises(RobotError, match="contains a NUL byte"):
        load_robot("robot\x00.urdf")
    (tmp_path / "binary.urdf").write_bytes(b"\xff\xfe<robot/>")
    with pytest.raises(RobotError, match="is not UTF-8 text"):
        load_robot(tmp_path / "binary.urdf")


def _catch(outcome: list[BaseException], path: Path) -> None:
    try:
        load_robot(path)
    except BaseException as exc:  # noqa: BLE001 - handed to the test thread
        outcome.append(exc)


def test_paper_robot_by_name_and_arguments_that_do_not_apply():
    by_name, default = load_robot("paper"), load_robot()
    assert by_name.urdf == default.urdf and by_name.params == default.params and by_name.actuators == default.actuators
    for kwargs, key in (({"wheels": WHEELS}, "wheels"), ({"wheel_radius": 0.2}, "wheel_radius"),
                        ({"passive": ("joint_1",)}, "passive")):  # fmt: skip
        with pytest.raises(RobotError, match=f"{key} does not apply to the paper's robot"):
            load_robot("paper", **kwargs)
    with pytest.raises(RobotError, match="params applies to the paper's robot only"):
        load_robot("tiago_no_hand", params=PaperParameters())


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"r": -1.0}, "PaperParameters.r must be finite and positive, got -1.0"),
        ({"m_1": math.nan}, "PaperParameters.m_1 must be finite and positive, got nan"),
        ({"wheel_mass": -2.0}, "PaperParameters.wheel_mass must be finite and at least 0, got -2.0"),
        ({"l_22": 0.7}, "PaperParameters.l_22=0.7 m lies beyond the link's length l_2=0.5 m"),
    ],
)
def test_bad_paper_parameters_are_named(kwargs, message):
    with pytest.raises(RobotError, match=message):
        PaperParameters(**kwargs)


def test_platform_without_arm_has_its_root_link_as_end_effector(tmp_path):
    text = (DATA / "bare_wheels.urdf").read_text()
    start, end = text.index('<link name="lift_link">'), text.index("</robot>")
    (tmp_path / "platform.urdf").write_text(text[:start] + text[end:])
    robot = load_robot(tmp_path / "platform.urdf", wheels=WHEELS, wheel_radius=0.1)
    assert robot.actuators == WHEELS and robot.end_effector == "base_link"
    assert robot.end_effector_rule.startswith("the root link")
    with pytest.raises(RobotError, match="wheels must be a sequence of joint names, got 'ab'"):
        load_robot(tmp_path / "platform.urdf", wheels="ab")
    with pytest.raises(RobotError, match="passive must be a sequence of joint names"):
        load_robot(tmp_path / "platform.urdf", wheels=WHEELS, passive="lift_joint")


def test_continuous_joint_in_the_arm_is_not_taken_for_a_caster(tmp_path):
    wrist = '<link name="wrist_link"/><joint name="wrist_joint" type="continuous"><parent link="forearm_link"/>'
    wrist += '<child link="wrist_link"/><axis xyz="1 0 0"/></joint></robot>'
    (tmp_path / "robot.urdf").write_text((DATA / "sphere_wheels.urdf").read_text().replace("</robot>", wrist))
    arm = load_robot(tmp_path / "robot.urdf", wheels=WHEELS)  # an arm joint: an actuator without position limits
    assert arm.joint_kind("wrist_joint") == "continuous" and "wrist_joint" in arm.actuators
    assert (arm.actuator_limits("wrist_joint").lower, arm.actuator_limits("wrist_joint").upper) == (-math.inf, math.inf)
    robot = load_robot(tmp_path / "robot.urdf", wheels=WHEELS, passive=("wrist_joint",))
    assert robot.joint_kind("wrist_joint") == "passive" and "wrist_joint" not in robot.actuators


def test_odd_but_valid_inertials_load(tmp_path):
    """Indented numbers, exponents, no <inertia>, and a CAD export's -1e-19 moment (rounding) are accepted."""
    text = (DATA / "wheels_only.urdf").read_text()
    text = text.replace('<mass value="10"/>', '<mass value=" 1.0e1"/>', 1)
    text = text.replace('ixx="0.01"', 'ixx="-1e-19"', 1)
    tensor = '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/>'
    text = text.replace(f'<inertial><mass value="1"/>{tensor}', '<inertial><mass value="1"/>', 1)  # no <inertia>
    (tmp_path / "odd.urdf").write_text(text)
    robot = load_robot(tmp_path / "odd.urdf")
    assert sum(inertia.mass for inertia in robot.model.inertias) == pytest.approx(12.0)


def test_wheels_at_one_point_are_refused(tmp_path):
    """Both wheels at the same place: no track, so Eq. (1)-(2) cannot turn the platform."""
    text = (DATA / "wheels_only.urdf").read_text().replace('xyz="0 -0.2 0"', 'xyz="0 0.2 0"')
    (tmp_path / "same.urdf").write_text(text)
    with pytest.raises(RobotError, match=r"no coaxial pair of wheels on either side of the base"):
        load_robot(tmp_path / "same.urdf")
    with pytest.raises(RobotError, match=r"wheels 'jl' and 'jr' are 0 m apart sideways: a differential drive needs"):
        load_robot(tmp_path / "same.urdf", wheels=("jl", "jr"))
