"""A scenario's [limits]: given through the Robot, seen alike by torques, --strict, retime, sweep and simulate.

The limits are data written in the tests (the paper robot's URDF gives joint_1 20 N m, 2 rad/s, +-pi rad);
each check is held against a figure computed independently of the limit it tests: the peaks of the
efforts recomputed from the written motion, the saturation applied by the forward simulation.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mobman.analysis.limits import check_limits
from mobman.cli import main
from mobman.dynamics.inverse import torques
from mobman.errors import RobotError, ScenarioError
from mobman.files.results import read_csv, read_result
from mobman.files.scenario import load_scenario
from mobman.retime import urdf_limits
from mobman.robot.pinocchio_model import GivenLimits
from mobman.robot.robot import load_robot, robot_from_urdf, robot_info
from mobman.sweep.run import run_sweep
from mobman.sweep.spec import sweep_from_data
from tests.support.scenarios import EXAMPLES, QUIET, write_scenario

PAPER = (EXAMPLES / "paper.toml").read_text() + QUIET
PI_URDF = 3.14159  # [rad] the paper robot's joint limits, as its URDF writes them
RTOL = 1e-6  # a retimed effort may exceed its limit by this fraction (the retiming's own check, docs/retime.md)


def test_given_limits_replace_the_urdf_ones_and_keep_the_others(tmp_path):
    text = PAPER + "[limits.joint_1]\neffort = 0.5\n[limits.wheel_left_joint]\nvelocity = 1.5\neffort = 100.0\n"
    scenario = load_scenario(write_scenario(tmp_path, text))
    lim = scenario.robot.actuator_limits("joint_1")
    assert (lim.effort, lim.velocity, lim.lower, lim.upper) == (0.5, 2.0, -PI_URDF, PI_URDF)
    assert lim.source("effort") == "[limits]" and lim.source("velocity") == "URDF"
    wheel = scenario.robot.actuator_limits("wheel_left_joint")
    assert (wheel.effort, wheel.velocity, wheel.lower) == (100.0, 1.5, -math.inf)
    assert scenario.robot.actuator_limits("joint_2").given == ()
    result = torques(scenario.robot, scenario.motion())
    checks = {c.name: c for c in check_limits(result)}
    peak = float(np.max(np.abs(result.tau[:, 2])))
    assert checks["joint_1"].exceeded and checks["joint_1"].torque_margin == pytest.approx(0.5 - peak, abs=1e-15)
    assert checks["joint_1"].effort_limit == 0.5 and checks["wheel_left_joint"].velocity_limit == 1.5


def test_torques_and_strict_use_the_given_limits(tmp_path, capsys):
    path = write_scenario(tmp_path, PAPER + "[limits.joint_1]\neffort = 0.5\n")
    assert main(["torques", str(path), "--out", str(tmp_path / "o")]) == 0
    summary = (tmp_path / "o" / "summary.txt").read_text()
    assert "limits from the scenario's [limits] (the others are the URDF's): joint_1 effort 0.5 N m" in summary
    assert "!! EXCEEDS" in next(line for line in summary.splitlines() if line.startswith("joint_1 "))
    assert main(["torques", str(path), "--out", str(tmp_path / "s"), "--strict"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("mobman: error: joint_1 exceeds its limit from [limits]: effort ") and err.count("\n") == 1
    assert " > 0.5 N m at t=" in err and not (tmp_path / "s").exists()
    relaxed = write_scenario(tmp_path, PAPER + "[limits.joint_1]\neffort = 100.0\n", "relaxed.toml")
    assert main(["torques", str(relaxed), "--out", str(tmp_path / "r"), "--strict"]) == 0


def test_retime_keeps_the_given_limit(tmp_path):
    """joint_1 at 10 N m instead of its URDF's 20: the retimed motion's joint_1 peak is the given limit."""
    path = write_scenario(tmp_path, PAPER + "[limits.joint_1]\neffort = 10.0\n")
    assert main(["retime", str(path), "--out", str(tmp_path / "r"), "--grid", "200"]) == 0
    written = read_result(tmp_path / "r" / "result.csv")
    assert written.robot.actuator_limits("joint_1").effort == 10.0  # the sidecar keeps the given limit
    scenario = load_scenario(path)
    assert urdf_limits(scenario.robot, 0.5).effort.tolist() == [15.0, 15.0, 5.0, 10.0]
    peak = float(np.max(np.abs(written.columns["tau_1"])))
    assert 10.0 * (1 - 1e-3) < peak <= 10.0 * (1 + RTOL)  # the given limit binds, and holds
    assert "joint_1 " in (tmp_path / "r" / "summary.txt").read_text()


def test_a_sweep_varies_a_given_limit(tmp_path):
    write_scenario(tmp_path, PAPER, "base.toml")
    sweep = sweep_from_data({"scenario": "base.toml", "vary": {"limits.joint_1.effort": [0.5, 100.0]}}, tmp_path, "s")
    rows = run_sweep(sweep, tmp_path / "out").table.to_pylist()
    assert [r["status"] for r in rows] == ["infeasible", "ok"]
    peak = rows[0]["peak_effort_joint_1"]
    assert rows[0]["error"].startswith(f"joint_1 effort {peak:.4g} > limit 0.5 at t=")
    assert rows[0]["effort_margin_joint_1"] == pytest.approx(0.5 - peak, abs=1e-15)
    assert rows[1]["effort_margin_joint_1"] == pytest.approx(100.0 - peak, abs=1e-12)


def _saturated(tmp_path, capsys, effort: float) -> str:  # type: ignore[no-untyped-def]
    """What ``simulate --saturate`` prints of 1 s of the paper's scenario with joint_1's effort limited in [limits]."""
    short = PAPER.replace("duration = 3.5", "duration = 1.0")
    path = write_scenario(tmp_path, short + f"[limits.joint_1]\neffort = {effort!r}\n")
    assert main(["torques", str(path), "--out", str(tmp_path / "o")]) == 0
    assert main(["simulate", str(tmp_path / "o" / "result.csv"), "--out", str(tmp_path / "sim"), "--saturate"]) == 0
    return capsys.readouterr().out


def test_simulate_saturates_at_the_given_limit(tmp_path, capsys):
    out = _saturated(tmp_path, capsys, 0.5)
    line = next(x for x in out.splitlines() if x.startswith("saturated: joint_1 clipped on"))
    assert "over its limit from [limits] 0.5 N m" in line and "URDF" not in line  # it said "its limit" alone
    applied = read_csv(tmp_path / "sim" / "simulated.csv")["tau_1"]  # the efforts the simulation applied [N m]
    planned = read_csv(tmp_path / "o" / "result.csv")["tau_1"]
    assert float(np.max(np.abs(planned))) > 0.5 and float(np.max(np.abs(applied))) <= 0.5 * (1 + 1e-12)


def test_simulate_says_where_the_limits_it_did_not_reach_come_from(tmp_path, capsys):
    """Nothing clipped under a [limits] effort limit: the line said "no effort reached its URDF limit"."""
    out = _saturated(tmp_path, capsys, 1000.0)
    assert ("saturation: no effort reached its limit (joint_1: from [limits]; the others' from the URDF); nothing "
            "was clipped") in out  # fmt: skip
    assert "URDF limit" not in out


@pytest.mark.parametrize(
    ("table", "message"),
    [
        ("[limits.joint_3]\neffort = 1.0\n", "limits.joint_3: paper_mobile_manipulator has no actuator 'joint_3'; did"),
        ("[limits.theta_1]\neffort = 1.0\n", "theta_1 is the paper's symbol (and result-file column) of joint"),
        ("[limits.joint_1]\neffort = -1.0\n", "limits.joint_1.effort must be positive, got -1.0"),
        ("[limits.joint_1]\nvelocity = 0.0\n", "limits.joint_1.velocity must be positive, got 0.0"),
        ("[limits.joint_1]\nefort = 1.0\n", "unknown key limits.joint_1.'efort'; did you mean 'effort'?"),
        ("[limits.joint_1]\nlower = 4.0\n", "limits.joint_1: its lower limit 4 rad ([limits]) is not below its upper "
                                            "limit 3.14159 rad (URDF)"),
        ("[limits.wheel_left_joint]\nupper = 1.0\n", "limits.wheel_left_joint is a driven wheel: it turns freely"),
        ("[limits.joint_1]\n", "limits.joint_1 gives no limit; give any of lower, upper, velocity, effort"),
        ("[limits]\njoint_1 = 3.0\n", "limits.joint_1 must be a table, got float 3.0"),
        ("[limits.joint_1]\neffort = inf\n", "limits.joint_1.effort must be finite, got inf"),
    ],
)
def test_bad_limits_are_one_line_naming_the_key_and_the_value(tmp_path, capsys, table, message):
    path = write_scenario(tmp_path, PAPER + table)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert message in str(info.value)
    assert main(["torques", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err and not (tmp_path / "o").exists()


NO_LIMITS = """<robot name="bare">
  <link name="base_link"><inertial><mass value="10"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/>
    </inertial><collision><origin xyz="0.3 0 0.02"/><geometry><sphere radius="0.02"/></geometry></collision>
    <collision><origin xyz="-0.3 0 0.02"/><geometry><sphere radius="0.02"/></geometry></collision></link>
  <link name="wl"><inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.1" length="0.02"/></geometry></collision></link>
  <link name="wr"><inertial><mass value="0"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin rpy="1.5708 0 0"/><geometry><cylinder radius="0.1" length="0.02"/></geometry></collision></link>
  <link name="l1"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/>
    </inertial></link>
  <link name="l2"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/>
    </inertial></link>
  <joint name="wheel_l" type="continuous"><parent link="base_link"/><child link="wl"/><origin xyz="0 0.2 0.1"/>
    <axis xyz="0 1 0"/></joint>
  <joint name="wheel_r" type="continuous"><parent link="base_link"/><child link="wr"/><origin xyz="0 -0.2 0.1"/>
    <axis xyz="0 1 0"/></joint>
  <joint name="j_zero" type="revolute"><parent link="base_link"/><child link="l1"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 0 1"/><limit effort="0" velocity="0"/></joint>
  <joint name="j_lift" type="prismatic"><parent link="l1"/><child link="l2"/><axis xyz="0 0 1"/>
    <limit lower="0.0" upper="0.4" effort="100" velocity="0.1"/></joint>
</robot>
"""


def test_one_no_limit_rule_for_every_reader():
    """URDF effort and velocity 0 (or none), and lower = upper = 0 (urdfdom's reading of no bounds): none."""
    robot = robot_from_urdf(NO_LIMITS, "bare.urdf")
    zero, lift, wheel = (robot.actuator_limits(n) for n in ("j_zero", "j_lift", "wheel_l"))
    assert (zero.effort, zero.velocity, zero.lower, zero.upper) == (math.inf, math.inf, -math.inf, math.inf)
    assert (lift.effort, lift.velocity, lift.lower, lift.upper) == (100.0, 0.1, 0.0, 0.4)
    assert (wheel.effort, wheel.velocity, wheel.lower, wheel.upper) == (math.inf, math.inf, -math.inf, math.inf)
    assert robot.actuator_units("j_lift").effort == "N" and robot.axis_kind("wheel_l") == "continuous"
    line = next(x for x in robot_info(robot).splitlines() if x.startswith("j_zero "))
    assert line.split()[3:7] == ["-", "-", "-", "-"]  # what the summary's table says: no limit
    assert urdf_limits(robot).effort.tolist() == [math.inf, math.inf, math.inf, 100.0]
    given = robot.with_limits({"wheel_l": GivenLimits(effort=5.0), "wheel_r": GivenLimits(effort=5.0)})
    assert urdf_limits(given).effort.tolist() == [5.0, 5.0, math.inf, 100.0]
    assert robot.actuator_limits("wheel_l").effort == math.inf  # the robot itself is unchanged
    with pytest.raises(RobotError, match="bare has no actuator 'whel_l'; did you mean 'wheel_l'"):
        robot.with_limits({"whel_l": GivenLimits(effort=1.0)})


def test_the_sidecar_keeps_the_given_limits(tmp_path):
    path = write_scenario(tmp_path, PAPER + "[limits.joint_2]\nupper = 0.25\n")
    assert main(["torques", str(path), "--out", str(tmp_path / "o")]) == 0
    again = read_result(tmp_path / "o" / "result.csv").robot
    assert again.actuator_limits("joint_2").upper == 0.25 and again.actuator_limits("joint_1").upper == PI_URDF
    plain = tmp_path / "plain"
    assert main(["torques", str(write_scenario(tmp_path, PAPER, "plain.toml")), "--out", str(plain)]) == 0
    assert '"limits"' not in (plain / "result.json").read_text() and load_robot().given_limits == ()
