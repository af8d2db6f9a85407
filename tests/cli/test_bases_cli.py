"""Every base on the command line: a holonomic scenario's torques, the result columns per base joint, the
commands that do not support such a base refusing in one line (issue 19). URDFs of our own."""

from __future__ import annotations

import json

import numpy as np

from mobman.files.results import read_csv
from tests.support import base_urdfs as bu
from tests.support.cli_run import run
from tests.support.urdfs import write

SCENARIO = """robot = "{robot}"
base = "mecanum"
[time]
duration = 2.0
dt = 0.02
[platform]
type = "holonomic"
x = {{ type = "soft_motion", start = 0.0, goal = 0.3, jmax = 2.0, amax = 1.0, vmax = 0.5 }}
y = {{ type = "poly5", start = [0.0], goal = [-0.2] }}
phi = [0.0, 0.0, 0.1]
[outputs]
figures = false
animation = false
"""


def _mecanum_run(tmp_path, capsys):  # type: ignore[no-untyped-def]
    urdf = write(tmp_path, bu.mecanum_urdf(bu.Base()), "mecanum.urdf")
    scenario = tmp_path / "s.toml"
    scenario.write_text(SCENARIO.format(robot=urdf))
    done = run(capsys, "torques", str(scenario), "--out", str(tmp_path / "out"))
    return done, tmp_path / "out"


def test_torques_of_a_sideways_and_turning_mecanum_motion_end_to_end(tmp_path, capsys):
    done, out = _mecanum_run(tmp_path, capsys)
    assert done.returncode == 0, done.stderr
    assert "base: mecanum (given (base = 'mecanum'))" in done.stdout
    assert "redundant: the minimum-norm torques" in done.stdout and "no slip" in done.stdout
    cols = read_csv(out / "result.csv")
    wheels = [f"wheel_{c}_joint" for c in ("front_left", "front_right", "rear_left", "rear_right")]
    for name in wheels:
        assert {f"{name}_dot", f"{name}", f"{name}_ddot", f"tau_{name}"} <= set(cols)
    assert "theta_l_dot" not in cols
    # the textbook rates of the X arrangement (Modern Robotics 13.2), from the file's own platform columns
    b = bu.Base()
    phi = cols["phi"]
    vx = np.cos(phi) * cols["x_F_dot"] + np.sin(phi) * cols["y_F_dot"]
    vy = -np.sin(phi) * cols["x_F_dot"] + np.cos(phi) * cols["y_F_dot"]
    lw = (b.wheelbase + b.track) / 2
    np.testing.assert_allclose(cols["wheel_front_right_joint_dot"] * b.radius, vx + vy + lw * cols["phi_dot"],
                               atol=1e-12)  # fmt: skip
    side = json.loads((out / "result.json").read_text())
    assert side["base"] == {"kind": "mecanum", "joints": wheels, "motors": wheels}
    assert side["robot"]["options"]["base"] == "mecanum"


def test_view_simulate_and_export_work_on_a_mecanum_base(tmp_path, capsys):
    done, out = _mecanum_run(tmp_path, capsys)
    assert done.returncode == 0, done.stderr
    viewed = run(capsys, "view", str(out / "result.csv"), "--out", str(tmp_path / "view.html"))
    assert viewed.returncode == 0 and (tmp_path / "view.html").stat().st_size > 0
    for argv in (("simulate", str(out / "result.csv"), "--out", str(tmp_path / "sim")),
                 ("export", str(out / "result.csv"), "--out", str(tmp_path / "exp"))):  # fmt: skip
        done = run(capsys, *argv)
        assert done.returncode == 0, argv
        # the reloaded robot's warning said as torques says it (it went out raw, with a source line, or not at all)
        assert "warning: " in done.stderr and "models no rollers" in done.stderr, argv
    assert (tmp_path / "sim" / "simulated.csv").is_file() and (tmp_path / "exp").exists()  # a bag by default


def test_info_names_the_base_and_base_is_a_command_line_option(tmp_path, capsys):
    urdf = write(tmp_path, bu.mecanum_urdf(bu.Base()), "mecanum.urdf")
    refused = run(capsys, "info", str(urdf))
    assert refused.returncode != 0 and "--base mecanum | skid_steer" in refused.stderr
    assert "--wheels" not in refused.stderr
    done = run(capsys, "info", str(urdf), "--base", "mecanum")
    assert done.returncode == 0 and "base: mecanum" in done.stdout and "Swedish (mecanum)" in done.stdout


def test_a_differential_platform_type_on_a_mecanum_base_is_refused(tmp_path, capsys):
    urdf = write(tmp_path, bu.mecanum_urdf(bu.Base()), "mecanum.urdf")
    scenario = tmp_path / "s.toml"
    scenario.write_text(
        SCENARIO.format(robot=urdf).split("[platform]")[0] + '[platform]\ntype = "path"\nx = [0, 0.1]\n'
    )
    done = run(capsys, "torques", str(scenario), "--out", str(tmp_path / "out"))
    assert done.returncode != 0 and '"holonomic"' in done.stderr and "mecanum base" in done.stderr


def test_the_tiago_pro_example_slides_sideways_within_its_wheel_limits(tmp_path, capsys):
    from pathlib import Path

    example = Path(__file__).resolve().parents[2] / "examples" / "tiago_pro_sideways.toml"
    done = run(capsys, "torques", str(example), "--out", str(tmp_path / "out"), "--strict")
    assert done.returncode == 0, done.stderr  # --strict: no warning (its roller angles are given), no slide or tip
    assert "base: mecanum" in done.stdout and "no slip" in done.stdout
    wheel_rows = [line for line in done.stdout.splitlines() if line.startswith("wheel_")]
    assert len(wheel_rows) == 4 and not any("EXCEEDS" in line for line in wheel_rows)
    cols = read_csv(tmp_path / "out" / "result.csv")
    assert np.ptp(cols["y_F"]) > 0.4 and np.ptp(cols["phi"]) > 0.5  # sideways and turning
