"""Result files of any robot: the sidecar names the robot, units and joints; view, simulate and replay reload it."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from mobman.cli import main
from mobman.files.results import read_csv, read_result
from tests.support.scenarios import QUIET, example_scenario, write_scenario

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def tiago_arc(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("arc")
    assert main(["torques", str(example_scenario(tmp, "tiago_arc.toml")), "--out", str(tmp / "out")]) == 0
    return tmp / "out"


def test_sidecar_names_the_robot_units_and_joints(tiago_arc):
    doc = json.loads((tiago_arc / "result.json").read_text())
    assert doc["format"] == "mobman-result" and doc["robot"]["kind"] == "example-robot-data"
    assert doc["robot"]["loaded_as"] == "tiago_no_hand" and len(doc["robot"]["urdf_sha256"]) == 64
    cols = doc["columns"]
    assert cols["torso_lift_joint"] == {"unit": "m", "joint": "torso_lift_joint"}  # prismatic
    assert cols["torso_lift_joint_dot"]["unit"] == "m/s" and cols["tau_torso_lift_joint"]["unit"] == "N"
    assert cols["arm_1_joint"]["unit"] == "rad" and cols["tau_arm_1_joint"]["unit"] == "N m"
    assert cols["tau_l"] == {"unit": "N m", "joint": "wheel_left_joint"} and cols["lambda"]["unit"] == "N"
    assert cols["tip_margin"]["unit"] == "m" and cols["friction_usage_l"]["unit"] == "-"
    header = (tiago_arc / "result.csv").read_text().splitlines()[0].split(",")
    assert list(cols) == header  # every column described, in file order


def test_summary_and_index_keep_the_verdicts_and_units(tiago_arc):
    summary = (tiago_arc / "summary.txt").read_text()
    assert "no slip: largest residual" in summary and "tip-over margin" in summary
    assert "peak |effort|" in summary and " N m " in summary and " m/s " in summary
    assert (tiago_arc / "index.html").read_text().count("<tr") >= 13  # header + 12 actuators


def test_view_and_tracked_replay_of_a_tiago_result(tiago_arc, tmp_path):
    assert main(["view", str(tiago_arc / "result.csv"), "--out", str(tmp_path / "v.html")]) == 0
    assert (tmp_path / "v.html").stat().st_size > 1_000_000  # TIAGo's meshes inlined
    short = tmp_path / "short"
    # --max-seconds: a hang guard; TIAGo's URDF joint friction takes LSODA about 35 s of CPU (twice the frictionless
    # DOP853 run) at the default rtol, beyond the default wall-clock budget on a loaded machine. --rtol 1e-6 (as
    # tests/simulation/test_replay.py's TRACK): the integration error stays orders below the 1e-3 checked
    assert main(["simulate", str(tiago_arc / "result.csv"), "--out", str(short), "--track", "400", "40",
                 "--rtol", "1e-6", "--max-seconds", "1200"]) == 0  # fmt: skip
    sim = read_csv(short / "simulated.csv", ("dev_arm_1_joint",))
    assert max(np.max(np.abs(v)) for k, v in sim.items() if k.startswith("dev_")) < 1e-3


def test_a_urdf_given_by_path_is_viewed_and_a_changed_or_moved_one_refused(tmp_path, capsys):
    urdf = tmp_path / "robot.urdf"
    shutil.copy(ROOT / "urdf" / "paper_robot.urdf", urdf)
    text = f'robot = "{urdf}"\n[time]\nduration = 1.0\ndt = 0.05\n[joints.joint_1]\ntype = "poly5"\ngoal = [0.3]\n'
    assert main(["torques", str(write_scenario(tmp_path, text + QUIET)), "--out", str(tmp_path / "o")]) == 0
    result = tmp_path / "o" / "result.csv"
    assert "tau_joint_1" in result.read_text().splitlines()[0]  # URDF names, not the paper's contract
    assert read_result(result).robot.source == str(urdf)
    assert main(["view", str(result), "--out", str(tmp_path / "v.html")]) == 0
    assert main(["simulate", str(result), "--out", str(tmp_path / "sim")]) == 0
    expected = json.loads((tmp_path / "o" / "result.json").read_text())["robot"]["urdf_sha256"]
    urdf.write_text(urdf.read_text().replace('<mass value="50"', '<mass value="51"', 1))
    capsys.readouterr()
    assert main(["view", str(result), "--out", str(tmp_path / "w.html")]) == 2
    err = capsys.readouterr().err
    assert "has changed" in err and expected in err and err.count("\n") == 1
    urdf.unlink()
    assert main(["simulate", str(result), "--out", str(tmp_path / "sim2")]) == 2
    assert "is not there any more; give it with --robot" in capsys.readouterr().err
    assert not (tmp_path / "w.html").exists() and not (tmp_path / "sim2").exists()


def test_simulate_of_a_file_without_accelerations_is_one_line(tmp_path, capsys):
    cols = "t,x_F,y_F,phi,theta_1,theta_2,theta_l_dot,theta_r_dot,theta_1_dot,theta_2_dot,tau_l,tau_r,tau_1,tau_2"
    (tmp_path / "r.csv").write_text(cols + "\n" + "0" + ",0" * 13 + "\n" + "1" + ",0" * 13 + "\n")
    assert main(["simulate", str(tmp_path / "r.csv"), "--out", str(tmp_path / "o"), "--robot", "paper"]) == 2
    err = capsys.readouterr().err
    assert err == "mobman: error: " + str(tmp_path / "r.csv") + " lacks the column(s) theta_1_ddot, theta_2_ddot\n"
    assert not (tmp_path / "o").exists()


def test_a_payload_is_kept_in_the_sidecar_and_replayed(tmp_path):
    path = example_scenario(tmp_path, "tiago_arc.toml", QUIET + "[payload]\nmass = 2.0\n")
    assert main(["torques", str(path), "--out", str(tmp_path / "o")]) == 0
    doc = json.loads((tmp_path / "o" / "result.json").read_text())
    assert doc["robot"]["payloads"][0]["mass"] == 2.0
    assert main(["simulate", str(tmp_path / "o" / "result.csv"), "--out", str(tmp_path / "s"), "--track", "400",
                 "40", "--rtol", "1e-6", "--max-seconds", "1200"]) == 0  # fmt: skip (as above)
    sim = read_csv(tmp_path / "s" / "simulated.csv", ("dev_arm_4_joint",))
    # 2.1e-5 rad with the payload replayed (the same at rtol 1e-8 and 1e-6); 0.69 rad when the replay's robot lacked it
    assert max(np.max(np.abs(v)) for k, v in sim.items() if k.startswith("dev_")) < 2e-2


def test_a_tampered_sidecar_is_one_line(tmp_path, capsys):
    scenario = example_scenario(tmp_path, "paper.toml")
    assert main(["torques", str(scenario), "--out", str(tmp_path / "o")]) == 0
    side = tmp_path / "o" / "result.json"
    good = side.read_text()
    for bad, message in (
        (good.replace('"format_version": 1', '"format_version": 2'), "this mobman reads format_version 1"),
        (good.replace('"format_version": 1', '"format_version": 1' + "0" * 5000), "cannot read the sidecar"),
        (good.replace('"l_G": 0.5', '"l_G": 1e300'), "the robot entry cannot be loaded"),
    ):
        side.write_text(bad)
        assert main(["view", str(tmp_path / "o" / "result.csv"), "--out", str(tmp_path / "v.html")]) == 2
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1, err
