"""Every command loads every robot: --wheels, --passive, --wheel-radius, --track, --reference-offset; view and
simulate keep a result's load options when --robot replaces its path; a reference point near the axle is a warning."""

from __future__ import annotations

import json

import pytest

from tests.support.cli_run import run
from tests.support.urdfs import B, joint, link, robot_text, wheel, write

ARM = joint("lift_joint", "base_link", "lift_link", "0.1 0 0.4", kind="prismatic", axis="0 0 1",
            extra='<limit lower="0" upper="0.3" effort="300" velocity="0.2"/>') + link("lift_link")  # fmt: skip
CASTER = (link("caster_link", '<geometry><sphere radius="0.05"/></geometry>')
          + joint("caster_joint", "base_link", "caster_link", "-0.3 0 0.05", kind="fixed"))  # fmt: skip


def _robot(tmp_path):
    return write(tmp_path, robot_text(wheel("left"), wheel("right"), ARM, CASTER))


def _scenario(tmp_path, robot, platform: str, extra: str = "") -> str:
    path = tmp_path / "s.toml"
    path.write_text(f'robot = "{robot}"\n{extra}[time]\nduration = 1.0\ndt = 0.05\n[platform]\n{platform}\n'
                    "[outputs]\nfigures = false\nanimation = false\n")  # fmt: skip
    return str(path)


def test_info_takes_the_load_options(tmp_path, capsys):
    robot = _robot(tmp_path)
    done = run(capsys, "info", str(robot), "--wheel-radius", "0.1", "--track", "0.6", "--reference-offset", "0.2",
               "--passive", "lift_joint", "--wheels", "wheel_right_joint", "wheel_left_joint")  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert (
        "driven wheels: left 'wheel_left_joint', right 'wheel_right_joint'; radius 0.1000 m "
        "(given (wheel_radius)), track 0.6000 m (given (track)); wheels given"
    ) in done.stdout
    assert "reference point F: 0.2000 m ahead" in done.stdout
    assert "passive joints (locked, not actuators): lift_joint" in done.stdout
    caster = "  caster_link: x -0.5000 m, y +0.0000 m, +0.0 mm above the ground (collision sphere)"  # F: 0.2 m ahead
    assert caster in done.stdout


def test_a_robot_without_wheels_is_one_line_with_an_option_that_exists(tmp_path, capsys):
    done = run(capsys, "info", str(write(tmp_path, robot_text(wheel("left"), ARM))))
    assert done.returncode == 2 and done.stderr.count("\n") == 1
    assert done.stderr.startswith("mobman: error: ") and "--wheels LEFT RIGHT" in done.stderr


def test_view_and_simulate_keep_the_sidecar_options_when_robot_replaces_the_path(tmp_path, capsys):
    """The result was made with lift_joint passive and F 0.2 m ahead: loaded without them, its columns do not fit."""
    robot = _robot(tmp_path)
    scenario = _scenario(tmp_path, robot, 'type = "unicycle"\nspeed = [0.0, 0.2]')
    done = run(capsys, "torques", scenario, "--out", str(tmp_path / "out"), "--passive", "lift_joint",
               "--reference-offset", "0.2")  # fmt: skip
    assert done.returncode == 0, done.stderr
    sidecar = json.loads((tmp_path / "out" / "result.json").read_text())
    assert sidecar["robot"]["options"]["passive"] == ["lift_joint"] and sidecar["robot"]["reference_offset"] == 0.2
    from mobman.files.results import sidecar_robot

    again = sidecar_robot(tmp_path / "out" / "result.csv", str(robot), {})
    assert again.passive == ("lift_joint",) and again.reference_offset == pytest.approx(0.2, abs=1e-12)
    csv = str(tmp_path / "out" / "result.csv")
    view = run(capsys, "view", csv, "--robot", str(robot), "--out", str(tmp_path / "v.html"))
    assert view.returncode == 0, view.stderr
    simulated = run(capsys, "simulate", csv, "--robot", str(robot), "--out", str(tmp_path / "sim"), "--rtol", "1e-6")
    assert simulated.returncode == 0, simulated.stderr
    changed = run(capsys, "simulate", csv, "--out", str(tmp_path / "sim2"), "--wheel-track", "0.7", "--rtol", "1e-6")
    assert changed.returncode == 0, changed.stderr  # another track: loaded as asked, the hash not checked


def test_retime_takes_the_load_options(tmp_path, capsys):
    robot = _robot(tmp_path)
    scenario = _scenario(tmp_path, robot, 'type = "unicycle"\nspeed = [0.0, 0.2]')
    done = run(capsys, "retime", scenario, "--out", str(tmp_path / "r"), "--passive", "lift_joint", "--grid", "50")
    assert done.returncode == 0, done.stderr
    sidecar = json.loads((tmp_path / "r" / "result.json").read_text())
    assert sidecar["robot"]["options"]["passive"] == ["lift_joint"]


def test_a_reference_point_near_the_axle_is_a_warning_with_a_helpful_offset(tmp_path, capsys):
    """F 1.3 mm behind the axle on a waypoint path (Fetch's): the warning suggests half the track, b / 2."""
    robot = _robot(tmp_path)
    path = 'type = "waypoints"\npoints = [[0.0, 0.0, 0.0], [1.0, 0.3, 0.1]]'
    done = run(capsys, "torques", _scenario(tmp_path, robot, path, "reference_offset = -0.0013\n"),
               "--out", str(tmp_path / "out"))  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "the reference point F is 1.3 mm behind the wheel axle (l_G = -0.0013 m)" in done.stderr
    assert f"set reference_offset = {B / 2:g} (m, half the track ahead" in done.stderr
    unicycle = run(
        capsys,
        "torques",
        _scenario(tmp_path, robot, 'type = "unicycle"\nspeed = [0.1]', "reference_offset = -0.0013\n"),
        "--out",
        str(tmp_path / "u"),
    )
    assert unicycle.returncode == 0 and "reference point F is" not in unicycle.stderr  # no sideways motion asked


def test_ground_contacts_in_a_scenario_are_the_robots(tmp_path):
    from mobman.errors import ScenarioError
    from mobman.files.scenario import load_scenario

    robot = _robot(tmp_path)
    ground = '[ground]\nmu = 0.7\ncontacts = ["caster_link", [0.3, 0.0]]\n'
    scenario = load_scenario(_scenario(tmp_path, robot, 'type = "unicycle"\nspeed = [0.1]\n' + ground))
    assert scenario.robot.contacts == ("caster_link", (0.3, 0.0)) and scenario.mu == 0.7
    assert dict(scenario.robot.options)["contacts"] == ("caster_link", (0.3, 0.0))  # the sidecar keeps them
    bad = '[ground]\ncontacts = ["caster_link", [0.3]]\n'
    with pytest.raises(ScenarioError, match=r"ground.contacts\[1\] must be a link name or an \[x, y\] point"):
        load_scenario(_scenario(tmp_path, robot, 'type = "unicycle"\nspeed = [0.1]\n' + bad))
