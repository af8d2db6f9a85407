"""The [skid_steer] scenario table: coefficients and x_ICR reach the model, wrong ones are refused in one line."""

from __future__ import annotations

import numpy as np
import pytest

from mobman import torques
from mobman.files.scenario import load_scenario
from tests.support.base_urdfs import Base, mecanum_urdf, skid_steer_urdf
from tests.support.cli_run import run

SCENARIO = """robot = "robot.urdf"
base = "{base}"
{table}
[time]
duration = 1.0
dt = 0.05
[platform]
type = "unicycle"
speed = [0.3]
turn_rate = [0.5]
"""


def write(tmp_path, table: str, base: str = "skid_steer", urdf: str | None = None):
    (tmp_path / "robot.urdf").write_text(skid_steer_urdf(Base(arm=False)) if urdf is None else urdf)
    path = tmp_path / "s.toml"
    path.write_text(SCENARIO.format(base=base, table=table))
    return path


def test_a_given_icr_is_where_the_unicycle_motion_turns(tmp_path):
    path = write(tmp_path, "[skid_steer]\nx_icr = 0.1\nrolling_resistance = 0.04\nlateral_friction = 0.7")
    scenario = load_scenario(path)
    result = torques(scenario.robot, scenario.motion())
    assert result.x_icr == pytest.approx(0.1, abs=1e-12)
    assert scenario.robot.skid.given == ("rolling_resistance", "lateral_friction", "x_icr")
    q, qd = result.motion.q, result.motion.q_dot
    v_y = -np.sin(q[:, 2]) * qd[:, 0] + np.cos(q[:, 2]) * qd[:, 1]
    np.testing.assert_allclose(v_y + 0.1 * qd[:, 2], 0.0, atol=1e-12)  # F's sideways speed: the ICR 0.1 m ahead
    assert np.max(np.abs(result.residual)) < 1e-12
    note = result.notes[0]
    assert "f_r = 0.04," in note and "mu_lat = 0.7;" in note and "(default)" not in note


def test_defaults_are_said(tmp_path):
    scenario = load_scenario(write(tmp_path, ""))
    note = torques(scenario.robot, scenario.motion()).notes[0]
    assert "f_r = 0.02 (default)" in note and "mu_lat = 0.5 (default)" in note and "the middle of the wheelbase" in note


@pytest.mark.parametrize(
    ("table", "base", "message"),
    [
        ("[skid_steer]\nx_icr = 0.4", "skid_steer", "skid_steer.x_icr = 0.4 m must lie within the wheelbase"),
        ("[skid_steer]\nlateral_friction = -0.1", "skid_steer", "skid_steer.lateral_friction must be a finite number"),
        ("[skid_steer]\nrolling = 0.1", "skid_steer", "unknown key skid_steer.'rolling'"),
        # 1e300 overflowed the dynamics: "fit_residual is not finite ... check the motion's magnitudes"
        ("[skid_steer]\nrolling_resistance = 1e300", "skid_steer", "skid_steer.rolling_resistance = 1e+300 [-] is "
                                                                  "outside 0..0.3, a tyre's rolling resistance"),
        ("[skid_steer]\nlateral_friction = 1e300", "skid_steer", "skid_steer.lateral_friction = 1e+300 [-] is "
                                                                "outside 0.05..2, a tyre's sliding friction"),
        # each of these was taken (below 10): a rolling resistance of 5, a floor 5 times as grippy as asphalt
        ("[skid_steer]\nrolling_resistance = 0.45\nlateral_friction = 0.9", "skid_steer",
         "skid_steer.rolling_resistance = 0.45 [-] is outside 0..0.3"),
        ("[skid_steer]\nlateral_friction = 5.0", "skid_steer", "skid_steer.lateral_friction = 5.0 [-] is outside "
                                                              "0.05..2"),
        ("[skid_steer]\nlateral_friction = 0.01", "skid_steer", "skid_steer.lateral_friction = 0.01 [-] is outside"),
        ("[skid_steer]\nrolling_resistance = 0.2\nlateral_friction = 0.1", "skid_steer",
         "skid_steer.rolling_resistance = 0.2 [-] is not below lateral_friction = 0.1"),
        ("[skid_steer]\nlateral_friction = 0.5", "mecanum", "applies to a skid_steer base, not to a mecanum one"),
        # two numbers for one floor that contradict each other (it was taken, every sliding wheel "slid")
        ("[skid_steer]\nlateral_friction = 0.9\n[ground]\nmu = 0.6", "skid_steer",
         "skid_steer.lateral_friction = 0.9 is above ground.mu = 0.6: the floor's sliding friction cannot exceed"),
        ("[skid_steer]\nlateral_friction = 0.9", "skid_steer",
         "skid_steer.lateral_friction = 0.9 is above ground.mu (its default) = 0.8"),
    ],  # fmt: skip
)
def test_wrong_skid_steer_tables_are_refused_in_one_line(tmp_path, capsys, table, base, message):
    urdf = mecanum_urdf(Base(arm=False)) if base == "mecanum" else None
    out = run(capsys, "torques", str(write(tmp_path, table, base, urdf)), "--out", str(tmp_path / "out"))
    assert out.returncode == 2
    assert message in out.stderr and len(out.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


def test_a_skid_steer_wheel_without_a_motor_is_refused(tmp_path, capsys):
    text = skid_steer_urdf(Base(arm=False))
    start = text.index('<transmission name="wheel_rear_left_joint_trans">')
    text = text[:start] + text[text.index("</transmission>", start) + len("</transmission>") :]
    out = run(capsys, "torques", str(write(tmp_path, "", urdf=text)), "--out", str(tmp_path / "out"))
    assert out.returncode == 2
    assert "skid-steer: every wheel needs a motor, and wheel_rear_left_joint has none" in out.stderr


def test_the_summary_does_not_call_a_sliding_base_no_slip(tmp_path, capsys):
    """A skid-steered base turns by sliding sideways: its residual is the ICR constraint's, said as such."""
    out = run(capsys, "torques", str(write(tmp_path, "")), "--out", str(tmp_path / "out"))
    assert out.returncode == 0, out.stderr
    assert "no slip" not in out.stdout
    assert "the ICR constraint v_y + x_ICR omega = 0 of the skid-steer model holds" in out.stdout
    assert "the wheels slide sideways by design" in (tmp_path / "out" / "index.html").read_text()


def test_the_friction_usage_is_judged_against_the_grounds_mu_and_says_so(tmp_path, capsys):
    """One floor, two numbers: [ground] mu (its grip) judges the usage, [skid_steer] lateral_friction is the
    model's sliding friction inside each wheel's force. The usage is |F| / (mu N) with F from the model:
    doubling mu halves it; the wheels sliding sideways carry mu_lat N across."""
    from mobman.analysis.contact import analyse_contact
    from mobman.analysis.contact.geometry import ContactError

    scenario = load_scenario(write(tmp_path, "[skid_steer]\nlateral_friction = 0.4\n[ground]\nmu = 0.5"))
    result = torques(scenario.robot, scenario.motion())
    one, two = analyse_contact(scenario.robot, result, 0.5), analyse_contact(scenario.robot, result, 1.0)
    np.testing.assert_allclose(two.friction_usage, one.friction_usage / 2, rtol=1e-12)
    sliding = np.abs(result.skid.sliding) > 0.05  # [m/s], where tanh(v / 1 mm/s) is 1 to 1e-40
    np.testing.assert_allclose(np.abs(one.lateral[sliding]), 0.4 * result.skid.loads[sliding], rtol=1e-12)
    force = np.hypot(one.longitudinal, one.lateral)
    np.testing.assert_allclose(one.friction_usage * 0.5 * one.normal[:, list(one.geometry.drive)], force, rtol=1e-12)
    with pytest.raises(ContactError, match="skid_steer.lateral_friction = 0.4 is above mu = 0.3"):
        analyse_contact(scenario.robot, result, 0.3)
    out = run(capsys, "torques", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out"))
    assert out.returncode == 0, out.stderr
    assert ("friction (mu=0.5, the ground's grip, which judges the usage; mu_lat=0.4, the skid-steer model's "
            "sideways sliding friction, is part of each wheel's force): peak usage") in out.stdout  # fmt: skip
    assert "lateral (sliding) friction mu_lat = 0.4;" in out.stdout
