"""Every robot first-class: sidecars, view and replay of any result, units, position limits, F anywhere,
consistent motions, kept verdicts, ground contact and retiming on the command line."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from mobman.cli import main
from mobman.files.results import read_csv, read_result

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
QUIET = "\n[outputs]\nfigures = false\nanimation = false\n"
SLIP_TOL = 1e-12  # [m/s]


def _scenario(tmp_path: Path, text: str, name: str = "s.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _example(tmp_path: Path, name: str, extra: str = QUIET) -> Path:
    return _scenario(tmp_path, (EXAMPLES / name).read_text() + extra, name)


@pytest.fixture(scope="module")
def tiago_arc(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("arc")
    assert main(["torques", str(_example(tmp, "tiago_arc.toml")), "--out", str(tmp / "out")]) == 0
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
    assert main(["simulate", str(tiago_arc / "result.csv"), "--out", str(short), "--track", "400", "40"]) == 0
    sim = read_csv(short / "simulated.csv", ("dev_arm_1_joint",))
    assert max(np.max(np.abs(v)) for k, v in sim.items() if k.startswith("dev_")) < 1e-3


def test_a_urdf_given_by_path_is_viewed_and_a_changed_or_moved_one_refused(tmp_path, capsys):
    urdf = tmp_path / "robot.urdf"
    shutil.copy(ROOT / "urdf" / "paper_robot.urdf", urdf)
    text = f'robot = "{urdf}"\n[time]\nduration = 1.0\ndt = 0.05\n[joints.joint_1]\ntype = "poly5"\ngoal = [0.3]\n'
    assert main(["torques", str(_scenario(tmp_path, text + QUIET)), "--out", str(tmp_path / "o")]) == 0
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


def test_position_limits_are_checked_and_strict_refuses(tmp_path, capsys):
    text = 'robot = "tiago_no_hand"\n[time]\nduration = 0.5\ndt = 0.05\n'
    text += '[joints.torso_lift_joint]\ntype = "hold"\nvalue = 1.0\n' + QUIET
    path = _scenario(tmp_path, text)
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


def test_a_profile_that_ends_moving_keeps_moving(tmp_path):
    from mobman.files.scenario import load_scenario

    scenario = load_scenario(_scenario(tmp_path, SOFT.format(duration=4.0, goal=0.5, vmax=1.0, vf=0.3)))
    m = scenario.motion()
    duration = scenario.joints[0].duration
    after = m.t > duration + 1e-9
    assert after.sum() > 10
    np.testing.assert_allclose(m.q_dot[after, 3], 0.3, atol=1e-12)  # af = 0: it continues at vf
    np.testing.assert_allclose(m.q[after, 3], 0.5 + 0.3 * (m.t[after] - duration), atol=1e-12)


def test_a_profile_longer_than_the_scenario_is_a_warning_and_strict_refuses(tmp_path, capsys):
    path = _scenario(tmp_path, SOFT.format(duration=4.0, goal=3.0, vmax=0.5, vf=0.0) + QUIET)
    assert main(["torques", str(path), "--out", str(tmp_path / "o")]) == 0
    err = capsys.readouterr().err
    assert "joints.joint_1: its motion lasts until t=" in err and "it is cut off" in err
    assert "it is cut off" in (tmp_path / "o" / "summary.txt").read_text()
    assert main(["torques", str(path), "--out", str(tmp_path / "s"), "--strict"]) == 2
    assert "it is cut off (--strict)" in capsys.readouterr().err and not (tmp_path / "s").exists()


class _Frozen:
    """A joint that holds its position while claiming a velocity: a motion that cannot exist."""

    def at(self, t):
        n = len(np.atleast_1d(t))
        return np.zeros((n, 1)), np.full((n, 1), 0.3), np.zeros((n, 1)), np.zeros((n, 1))


def test_an_inconsistent_motion_is_refused_naming_the_joint_and_time(robot):
    from mobman import JointMotions, TrajectoryError, published_platform, sample_motion, time_grid
    from mobman.motion import Hold

    names = ("x_F", "y_F", "phi", "theta_1", "theta_2")
    with pytest.raises(TrajectoryError, match=r"the motion of theta_2 is inconsistent at t=0 s: its velocities"):
        sample_motion(published_platform(), JointMotions([Hold(0.1), _Frozen()]), time_grid(1.0, 0.01), names)


def test_tiago_follows_waypoints_with_f_ahead_of_the_axle(tmp_path):
    text = (
        'robot = "tiago_no_hand"\nreference_offset = 0.2\n[time]\nduration = 4.0\ndt = 0.02\n[platform]\n'
        'type = "waypoints"\npoints = [[0.0, 0.0, 0.0], [2.0, 0.5, 0.2], [4.0, 1.0, 0.6]]\n' + QUIET
    )
    from mobman.dynamics.inverse import torques
    from mobman.files.scenario import load_scenario

    scenario = load_scenario(_scenario(tmp_path, text))
    assert scenario.robot.reference_offset == pytest.approx(0.2, abs=1e-15)
    result = torques(scenario.robot, scenario.motion())
    assert result.max_residual[0] < SLIP_TOL
    np.testing.assert_allclose(result.motion.q[-1, :2], [1.0, 0.6], atol=1e-12)  # F reached the last waypoint
    assert main(["torques", str(_scenario(tmp_path, text)), "--out", str(tmp_path / "o"), "--strict"]) == 0


def test_braking_hard_tips_and_slowly_does_not(tmp_path, capsys):
    hard, slow = _example(tmp_path, "tiago_brake_hard.toml"), _example(tmp_path, "tiago_brake_slow.toml")
    assert main(["torques", str(hard), "--out", str(tmp_path / "h")]) == 0
    assert "!! TIPS" in (tmp_path / "h" / "summary.txt").read_text()
    assert np.min(read_csv(tmp_path / "h" / "result.csv", ("tip_margin",))["tip_margin"]) < 0
    assert main(["torques", str(slow), "--out", str(tmp_path / "s")]) == 0
    assert "!! TIPS" not in (tmp_path / "s" / "summary.txt").read_text()
    capsys.readouterr()
    assert main(["torques", str(hard), "--out", str(tmp_path / "strict"), "--strict"]) == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_a_retimed_motion_is_replayed_by_simulate_with_tracking(tmp_path):
    scenario = _example(tmp_path, "paper.toml")
    assert main(["retime", str(scenario), "--out", str(tmp_path / "r"), "--grid", "200"]) == 0
    assert (tmp_path / "r" / "result.json").exists()
    assert main(["simulate", str(tmp_path / "r" / "result.csv"), "--out", str(tmp_path / "sim"), "--track",
                 "400", "40"]) == 0  # fmt: skip
    sim = read_csv(tmp_path / "sim" / "simulated.csv", ("dev_theta_1",))
    assert max(np.max(np.abs(v)) for k, v in sim.items() if k.startswith("dev_")) < 1e-3


def test_csv_samples_that_end_moving_continue_and_are_said(tmp_path):
    from mobman.files.scenario import load_scenario

    t = np.arange(0.0, 1.0 + 1e-9, 0.01)
    lines = ["t,joint_1"] + [f"{x:.17g},{0.2 * x:.17g}" for x in t]  # 0.2 rad/s, ending moving at t = 1 s
    (tmp_path / "log.csv").write_text("\n".join(lines) + "\n")
    text = 'robot = "paper"\n[time]\nduration = 2.0\ndt = 0.01\n[joints.joint_1]\ntype = "csv"\nfile = "log.csv"\n'
    scenario = load_scenario(_scenario(tmp_path, text))
    assert any("its samples cover [0, 1] s" in w for w in scenario.warnings)
    m = scenario.motion()  # consistent: no error
    np.testing.assert_allclose(m.q[-1, 3], 0.4, atol=1e-9)  # continued at 0.2 rad/s to t = 2 s


def test_a_polynomial_span_too_short_is_refused_naming_tf():
    from mobman import TrajectoryError, poly7

    with pytest.raises(TrajectoryError, match=r"tf - t0 = 1e-300 s is shorter than 1e-09 s.*tf=1e-300 s"):
        poly7(0.0, 1e-300, (0, 0, 0, 0), (1, 0, 0, 0))


def test_the_heading_integration_is_bounded_in_time(monkeypatch):
    import mobman.trajectories.platform as platform
    from mobman import HeadingFromConstraint, TrajectoryError

    monkeypatch.setattr(platform, "MAX_SECONDS", 0.0)  # the first check (after 1000 steps) gives up
    with pytest.raises(TrajectoryError, match=r"heading integration gave up after 1000 steps .*limits: 500000 steps"):
        HeadingFromConstraint([0.0, 1e4], [0.0, 0.0, 1e4], 0.5, (0.0, 1.0))


def test_simulate_of_a_file_without_accelerations_is_one_line(tmp_path, capsys):
    cols = "t,x_F,y_F,phi,theta_1,theta_2,theta_l_dot,theta_r_dot,theta_1_dot,theta_2_dot,tau_l,tau_r,tau_1,tau_2"
    (tmp_path / "r.csv").write_text(cols + "\n" + "0" + ",0" * 13 + "\n" + "1" + ",0" * 13 + "\n")
    assert main(["simulate", str(tmp_path / "r.csv"), "--out", str(tmp_path / "o"), "--robot", "paper"]) == 2
    err = capsys.readouterr().err
    assert err == "mobman: error: " + str(tmp_path / "r.csv") + " lacks the column(s) theta_1_ddot, theta_2_ddot\n"
    assert not (tmp_path / "o").exists()


def test_a_payload_is_kept_in_the_sidecar_and_replayed(tmp_path):
    path = _example(tmp_path, "tiago_arc.toml", QUIET + "[payload]\nmass = 2.0\n")
    assert main(["torques", str(path), "--out", str(tmp_path / "o")]) == 0
    doc = json.loads((tmp_path / "o" / "result.json").read_text())
    assert doc["robot"]["payloads"][0]["mass"] == 2.0
    assert main(["simulate", str(tmp_path / "o" / "result.csv"), "--out", str(tmp_path / "s"), "--track", "400",
                 "40"]) == 0  # fmt: skip
    sim = read_csv(tmp_path / "s" / "simulated.csv", ("dev_arm_4_joint",))
    # 5.5e-3 rad with the payload replayed; 0.69 rad when the replay's robot lacked it
    assert max(np.max(np.abs(v)) for k, v in sim.items() if k.startswith("dev_")) < 2e-2


def test_an_output_that_would_replace_its_input_is_refused_before_any_work(tmp_path, capsys):
    scenario = _example(tmp_path, "paper.toml")
    out = tmp_path / "o"
    assert main(["torques", str(scenario), "--out", str(out)]) == 0
    before = sorted(p.name for p in out.iterdir())
    assert main(["simulate", str(out / "result.csv"), "--out", str(out)]) == 2
    assert "holds the input" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == before  # the input set is intact


def test_a_tampered_sidecar_is_one_line(tmp_path, capsys):
    scenario = _example(tmp_path, "paper.toml")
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


def test_sweeps_and_retiming_refuse_unbounded_work(tmp_path, capsys):
    from mobman.errors import MobmanError
    from mobman.sweep.spec import load_sweep

    (tmp_path / "base.toml").write_text((EXAMPLES / "paper.toml").read_text())
    for vary, message in (
        ('"payload.mass" = { start = 0.0, stop = 5.0, num = 1000000000000 }', "more than the 1000000 cases"),
        (
            '"payload.mass" = { start = 0.0, stop = 5.0, num = 100000 }\n"time.dt" = { start = 0.01, stop = 0.02, '
            "num = 100000 }",
            "the grid has 10000000000 cases",
        ),
    ):
        (tmp_path / "s.toml").write_text(f'scenario = "base.toml"\nmode = "grid"\n[vary]\n{vary}\n')
        with pytest.raises(MobmanError, match=message):
            load_sweep(tmp_path / "s.toml")
    assert main(["retime", str(EXAMPLES / "paper.toml"), "--out", str(tmp_path / "r"), "--grid", "100000000"]) == 2
    assert "more than the 1000000 a retiming may use" in capsys.readouterr().err


def test_contact_without_load_is_said_not_written_as_inf(tmp_path, capsys):
    path = _example(tmp_path, "tiago_arc.toml", QUIET + "[payload]\nmass = 2000.0\n")
    assert main(["torques", str(path), "--out", str(tmp_path / "o")]) == 0
    assert "is not finite" in capsys.readouterr().err
    cols = read_csv(tmp_path / "o" / "result.csv")
    assert "friction_usage_l" not in cols and all(np.all(np.isfinite(v)) for v in cols.values())


def test_a_robot_with_wheels_only_and_no_visuals_is_animated_and_viewed(tmp_path):
    urdf = ROOT / "tests" / "data" / "wheels_only.urdf"  # two wheels, no arm, collision shapes only
    text = (f'robot = "{urdf}"\nreference_offset = 0.2\n[time]\nduration = 2.0\ndt = 0.02\n[platform]\n'
            'type = "unicycle"\nspeed = [0.0, 0.2]\nturn_rate = [0.1]\n')  # fmt: skip
    assert main(["torques", str(_scenario(tmp_path, text)), "--out", str(tmp_path / "o")]) == 0
    assert (tmp_path / "o" / "animation.html").stat().st_size > 100_000
    assert main(["view", str(tmp_path / "o" / "result.csv"), "--out", str(tmp_path / "v.html")]) == 0
