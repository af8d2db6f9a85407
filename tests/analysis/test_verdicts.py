"""One verdict: a sweep row, `torques --strict` and `simulate` judge a case alike.

Each test is a disagreement that existed: a sweep row "ok" that --strict refused for a position limit, for a
cut-off profile and for a sliding wheel; a replay that called a file's motion slipping where the scenario's
own tolerance (and `torques`) said it did not.
"""

from __future__ import annotations

import pytest

from mobman.analysis.verdicts import SLIP_TOLERANCE, CutOff, analyse
from mobman.cli import main
from mobman.dynamics.inverse import torques
from mobman.files.results import read_sidecar
from mobman.files.scenario import load_scenario
from mobman.sweep.run import run_sweep
from mobman.sweep.spec import sweep_from_data
from tests.support.scenarios import EXAMPLES, QUIET, write_scenario


def _rows_and_strict(tmp_path, base: str, key: str, values: list, value_text) -> list[tuple[dict, int]]:
    """Each case's sweep row beside the exit status of `mobman torques --strict` on the same scenario."""
    write_scenario(tmp_path, base.format(value_text(values[0])), "base.toml")
    sweep = sweep_from_data({"scenario": "base.toml", "vary": {key: values}}, tmp_path, "sweep")
    rows = run_sweep(sweep, tmp_path / "sweep").table.to_pylist()
    out = []
    for k, (row, value) in enumerate(zip(rows, values)):
        path = write_scenario(tmp_path, base.format(value_text(value)), f"case{k}.toml")
        out.append((row, main(["torques", str(path), "--out", str(tmp_path / f"o{k}"), "--strict"])))
    return out


TORSO = 'robot = "tiago_no_hand"\n[time]\nduration = 0.5\ndt = 0.05\n[joints.torso_lift_joint]\ntype = "hold"\n'
TORSO += "value = {}\n" + QUIET


def test_a_sweep_row_and_strict_agree_on_a_position_limit(tmp_path, capsys):
    """TIAGo's torso lifts 0 to 0.35 m (its URDF): held at 1 m it is beyond its upper limit."""
    (ok, ok_status), (beyond, beyond_status) = _rows_and_strict(
        tmp_path, TORSO, "joints.torso_lift_joint.value", [0.2, 1.0], repr
    )
    assert (ok["status"], ok_status) == ("ok", 0)
    assert (beyond["status"], beyond_status) == ("infeasible", 2)
    assert beyond["error"] == "torso_lift_joint position 1 > upper limit 0.35 at t=0.00 s"
    assert "torso_lift_joint exceeds its URDF limit: position 1 > 0.35 m" in capsys.readouterr().err


SOFT = (
    'robot = "paper"\n[time]\nduration = 3.5\ndt = 0.01\n[platform]\ntype = "path"\nx = [0.0, 0.1]\n'
    'y = [0.0, 0.1]\n[joints.joint_1]\ntype = "soft_motion"\ngoal = 0.5\njmax = {}\namax = 0.75\nvmax = 1.0\n' + QUIET
)


def test_a_cut_off_motion_is_not_feasible_in_a_sweep(tmp_path, capsys):
    """jmax = 1e-9 rad/s^3: jerk +J, -J, -J, +J for tau each moves D = 2 J tau^3 (acceleration J tau and speed
    J tau^2 stay far below amax and vmax), so 0.5 rad take 4 tau = (32 D / J)^(1/3) = 2520 s, not 3.5 s."""
    (ok, ok_status), (cut, cut_status) = _rows_and_strict(tmp_path, SOFT, "joints.joint_1.jmax", [0.5, 1e-9], repr)
    ends = (32 * 0.5 / 1e-9) ** (1 / 3)
    assert (ok["status"], ok_status) == ("ok", 0)
    assert (cut["status"], cut_status) == ("infeasible", 2)
    assert f"joints.joint_1: its motion lasts until t={ends:.4g} s" in cut["error"] and "cut off" in cut["error"]
    assert "it is cut off (--strict)" in capsys.readouterr().err
    assert load_scenario(tmp_path / "case1.toml").cut_off[0].ends == pytest.approx(ends, rel=1e-9)


def test_a_sweep_row_and_strict_agree_on_a_sliding_wheel(tmp_path):
    """Braking slowly, TIAGo's wheels use a quarter of mu = 0.8 (examples/tiago_brake_slow.toml); at
    mu = 0.05 the same traction is about four times what the ground can give."""
    base = (EXAMPLES / "tiago_brake_slow.toml").read_text() + QUIET + "[ground]\nmu = {}\n"
    (ok, ok_status), (slides, slides_status) = _rows_and_strict(tmp_path, base, "ground.mu", [0.8, 0.05], repr)
    assert (ok["status"], ok_status) == ("ok", 0)
    assert (slides["status"], slides_status) == ("infeasible", 2)
    assert "drive wheel slides" in slides["error"]


def test_the_verdict_is_what_strict_refuses():
    scenario = load_scenario(EXAMPLES / "tiago_brake_hard.toml")
    verdict = scenario.verdict(torques(scenario.robot, scenario.motion()))
    assert verdict.tips and not verdict.ok
    assert [c.name for c in verdict.exceeded] == ["wheel_left_joint", "wheel_right_joint"]
    errors = verdict.problems()
    assert [type(e).__name__ for e in errors] == ["LimitError", "LimitError", "ContactError"]
    with pytest.raises(type(errors[0]), match="wheel_left_joint exceeds its URDF limit: effort"):
        verdict.raise_for_strict()


def test_a_cut_off_profile_and_warnings_are_kept_by_the_verdict(robot):
    scenario = load_scenario(EXAMPLES / "paper.toml")
    result = torques(robot, scenario.motion())
    cut = CutOff("joint_1", 12.5, 3.5)
    verdict = analyse(result, cut_off=[cut], warnings=[cut.text])
    assert verdict.contact is None and verdict.cut_off == (cut,)  # mu=None: no contact analysis
    assert [str(e) for e in verdict.problems()] == [f"{cut.text} (--strict)"]
    assert analyse(result).ok and analyse(result).slip_tolerance == SLIP_TOLERANCE


SIDEWAYS = (
    'robot = "paper"\n[time]\nduration = 1.0\ndt = 0.01\n[platform]\ntype = "polynomial"\nx = [0.0, 0.1]\n'
    "y = [0.0, 1e-5]\nphi = [0.0]\n{}" + QUIET
)


def test_a_replay_judges_slip_with_the_tolerance_the_file_was_made_with(tmp_path, capsys):
    """Sideways at 1e-5 m/s, heading 0: the residual A(q) q_dot = x' sin(phi) - y' cos(phi) is -1e-5 m/s."""
    lenient = write_scenario(tmp_path, SIDEWAYS.format("[check]\nslip_tolerance = 1e-3\n"), "lenient.toml")
    strict = write_scenario(tmp_path, SIDEWAYS.format(""), "default.toml")
    for path, out in ((lenient, "l"), (strict, "d")):
        assert main(["torques", str(path), "--out", str(tmp_path / out)]) == 0
    said = capsys.readouterr().out
    assert "no slip: largest residual 1e-05 m/s" in said
    assert "!! SLIPS: the no-slip constraint is violated by 1e-05" in said
    for out, slips in (("l", False), ("d", True)):
        assert main(["simulate", str(tmp_path / out / "result.csv"), "--out", str(tmp_path / f"sim{out}")]) == 0
        assert ("the planned motion makes the wheels slip" in capsys.readouterr().out) is slips
    assert read_sidecar(tmp_path / "l" / "result.csv")["checks"] == {"slip_tolerance": 1e-3}
    assert "checks" not in read_sidecar(tmp_path / "d" / "result.csv")  # the default is not written


def test_each_actuators_limits_are_checked_on_its_own_joint_on_a_base_with_unpowered_wheels(tmp_path):
    """A car's front wheels are not motors: the limit check took the actuators' speeds and positions by position
    among every base joint, so a steering joint was judged by a rear wheel's speed and the arm's first joint by
    a steering angle (its 0..3.5 rad passed as ok, exit 0). Each actuator's peaks are its own result columns."""
    import warnings

    import numpy as np

    from mobman.analysis.limits import check_limits
    from mobman.dynamics.inverse import torques
    from mobman.files.results import layout, result_columns
    from mobman.motion import Hold, JointMotions, sample_motion
    from mobman.robot.robot import load_robot
    from mobman.trajectories.platform import HeadingFromConstraint
    from mobman.trajectories.polynomial import poly5
    from tests.support import base_urdfs as bu
    from tests.support.urdfs import write

    b = bu.Base()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = load_robot(write(tmp_path, bu.car_urdf(b)))
    assert set(robot.base.wheel_joints) - set(robot.actuators)  # the front wheels roll unpowered
    platform = HeadingFromConstraint([0.0, 0.2, 0.1, -0.03], [0.0, 0.05, 0.06, -0.02], b.wheelbase / 2, (0.0, 2.0))
    arm = [poly5(0.0, 2.0, [0.0, 0.0, 0.0], [3.5, 0.0, 0.0])] + [Hold(0.0) for _ in robot.arm_joints[1:]]
    result = torques(robot, sample_motion(platform, JointMotions(arm), np.linspace(0.0, 2.0, 81)))
    cols = result_columns(result, layout(robot))
    for check in check_limits(result):
        assert check.peak_speed == pytest.approx(np.abs(cols[f"{check.name}_dot"]).max(), abs=1e-12), check.name
        assert check.position_max == pytest.approx(cols[check.name].max(), abs=1e-12), check.name
    first = next(c for c in check_limits(result) if c.name == robot.arm_joints[0])
    assert first.position_max == pytest.approx(3.5) and first.position_max > first.upper_limit
