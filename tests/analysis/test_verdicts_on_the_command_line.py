"""The verdicts on the command line: position limits, cut-off profiles, tip-over and contact, and --strict."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mobman.cli import main
from mobman.files.results import read_csv
from tests.support.scenarios import QUIET, example_scenario, write_scenario


@pytest.fixture(scope="module")
def tiago_arc(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("arc")
    assert main(["torques", str(example_scenario(tmp, "tiago_arc.toml")), "--out", str(tmp / "out")]) == 0
    return tmp / "out"


def test_position_limits_are_checked_and_strict_refuses(tmp_path, capsys):
    text = 'robot = "tiago_no_hand"\n[time]\nduration = 0.5\ndt = 0.05\n'
    text += '[joints.torso_lift_joint]\ntype = "hold"\nvalue = 1.0\n' + QUIET
    path = write_scenario(tmp_path, text)
    assert main(["torques", str(path), "--out", str(tmp_path / "o")]) == 0
    line = next(x for x in (tmp_path / "o" / "summary.txt").read_text().splitlines() if "torso_lift" in x)
    assert "!! EXCEEDS" in line and "1..1 m" in line
    assert main(["torques", str(path), "--out", str(tmp_path / "s"), "--strict"]) == 2
    assert "torso_lift_joint exceeds its URDF limit: position 1 > 0.35 m" in capsys.readouterr().err


SOFT = (
    'robot = "paper"\n[time]\nduration = {duration}\ndt = 0.01\n[platform]\ntype = "path"\nx = [0.0, 0.1]\n'
    'y = [0.0, 0.1]\n[joints.joint_1]\ntype = "soft_motion"\ngoal = {goal}\njmax = 1.0\namax = 1.0\nvmax = {vmax}\n'
    "vf = {vf}\n"
)


def test_a_profile_longer_than_the_scenario_is_a_warning_and_strict_refuses(tmp_path, capsys):
    path = write_scenario(tmp_path, SOFT.format(duration=4.0, goal=3.0, vmax=0.5, vf=0.0) + QUIET)
    assert main(["torques", str(path), "--out", str(tmp_path / "o")]) == 0
    err = capsys.readouterr().err
    assert "joints.joint_1: its motion lasts until t=" in err and "it is cut off" in err
    assert "it is cut off" in (tmp_path / "o" / "summary.txt").read_text()
    assert main(["torques", str(path), "--out", str(tmp_path / "s"), "--strict"]) == 2
    assert "it is cut off (--strict)" in capsys.readouterr().err and not (tmp_path / "s").exists()


def test_braking_hard_tips_and_slowly_does_not(tmp_path, capsys):
    hard = example_scenario(tmp_path, "tiago_brake_hard.toml")
    slow = example_scenario(tmp_path, "tiago_brake_slow.toml")
    assert main(["torques", str(hard), "--out", str(tmp_path / "h")]) == 0
    assert "!! TIPS" in (tmp_path / "h" / "summary.txt").read_text()
    assert np.min(read_csv(tmp_path / "h" / "result.csv", ("tip_margin",))["tip_margin"]) < 0
    assert main(["torques", str(slow), "--out", str(tmp_path / "s")]) == 0
    assert "!! TIPS" not in (tmp_path / "s" / "summary.txt").read_text()
    capsys.readouterr()
    assert main(["torques", str(hard), "--out", str(tmp_path / "strict"), "--strict"]) == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_contact_without_load_is_said_not_written_as_inf(tmp_path, capsys):
    path = example_scenario(tmp_path, "tiago_arc.toml", QUIET + "[payload]\nmass = 2000.0\n")
    assert main(["torques", str(path), "--out", str(tmp_path / "o")]) == 0
    err = capsys.readouterr().err
    assert "A DRIVE WHEEL LIFTS: the left drive wheel's normal load is" in err  # named, not "is not finite"
    assert "is not finite" not in err
    cols = read_csv(tmp_path / "o" / "result.csv")
    assert "friction_usage_l" not in cols and all(np.all(np.isfinite(v)) for v in cols.values())


def test_a_collision_mesh_left_out_of_the_contacts_is_a_warning_and_strict_refuses(tmp_path, capsys):
    """The contacts without a platform link whose mesh is not found: the summary says so (not a stray Python
    warning line), and --strict refuses, as for every warning."""
    from tests.support.urdfs import joint, link, robot_text, wheel, write

    ball = link("ball", '<geometry><sphere radius="0.03"/></geometry>') + joint(
        "ball_joint", "base_link", "ball", "-0.3 0 0.03", kind="fixed")
    unread = link("plate_link", '<geometry><mesh filename="package://missing_meshes/plate.stl"/></geometry>')
    unread += joint("plate_joint", "base_link", "plate_link", "0 0 0.2", kind="fixed")
    urdf = write(tmp_path, robot_text(wheel("left"), wheel("right"), ball, unread))
    text = f'robot = "{urdf}"\n[time]\nduration = 0.4\ndt = 0.05\n' + QUIET
    path = write_scenario(tmp_path, text)
    assert main(["torques", str(path), "--out", str(tmp_path / "o")]) == 0
    err = capsys.readouterr().err
    assert "MobmanWarning" not in err
    assert "'plate_link' (plate.stl: not found)" in (tmp_path / "o" / "summary.txt").read_text()
    assert main(["torques", str(path), "--out", str(tmp_path / "s"), "--strict"]) == 2
    err = capsys.readouterr().err
    assert "'plate_link' (plate.stl: not found)" in err and "(--strict)" in err and not (tmp_path / "s").exists()
