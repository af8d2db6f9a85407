"""The wheeled-base examples examples/pr2_casters.toml and skid_steer_turn.toml against closed forms written here:
a caster's angle along its hub's velocity and its wheels' rolling rates, the skid-steer summary and power balance
(examples/tiago_pro_sideways.toml: tests/cli/test_bases_cli.py)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin

from mobman import torques
from mobman.files.scenario import load_scenario
from tests.support.cli_run import run

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
RATE_TOL = 1e-9  # [rad/s]
POWER_RTOL = 1e-6  # of the largest power: central differences of the energy, h = 1e-5 s


def heading_twist(result):
    """F's velocity in the heading frame (v_x, v_y) and omega, from the motion's world-frame rates."""
    q, qd = result.motion.q, result.motion.q_dot
    c, s = np.cos(q[:, 2]), np.sin(q[:, 2])
    return c * qd[:, 0] + s * qd[:, 1], -s * qd[:, 0] + c * qd[:, 1], qd[:, 2]


def test_pr2_like_casters_point_along_their_hubs_velocity_and_their_wheels_roll_with_it():
    """A caster at p (heading frame) carries its hub at v_F + omega z x p: its angle is that velocity's direction,
    and a wheel b along its axle rolls at (|v_hub| - (omega + beta_dot) b) / r."""
    scenario = load_scenario(EXAMPLES / "pr2_casters.toml")
    result = torques(scenario.robot, scenario.motion())
    robot = result.robot
    v_x, v_y, omega = heading_twist(result)
    moving = np.hypot(v_x, v_y) > 1e-2
    names = list(robot.base.joints)
    base_state = result.wheel_angle  # wheel and steering angles, in robot.base.joints order
    for caster, (sx, sy) in {"fl": (1, 1), "fr": (1, -1), "bl": (-1, 1), "br": (-1, -1)}.items():
        p = 0.4492 / 2 * np.array([sx, sy])
        hub = np.stack([v_x - omega * p[1], v_y + omega * p[0]], -1)
        beta = np.arctan2(hub[:, 1], hub[:, 0])
        angle = base_state[:, names.index(f"{caster}_caster_rotation_joint")]
        np.testing.assert_allclose(np.angle(np.exp(1j * (angle - beta)))[moving], 0.0, atol=1e-9)
        beta_dot = result.wheel_rate[:, names.index(f"{caster}_caster_rotation_joint")]
        speed = np.hypot(hub[:, 0], hub[:, 1])
        for side, b in (("l", 0.049), ("r", -0.049)):
            rate = result.wheel_rate[:, names.index(f"{caster}_caster_{side}_wheel_joint")]
            np.testing.assert_allclose(rate[moving], ((speed - (omega + beta_dot) * b) / 0.0748)[moving], atol=RATE_TOL)


def test_the_skid_steer_example_states_its_model_and_balances_power(tmp_path, capsys):
    out = run(capsys, "torques", str(EXAMPLES / "skid_steer_turn.toml"), "--out", str(tmp_path))
    assert out.returncode == 0, out.stderr
    summary = (tmp_path / "summary.txt").read_text()
    assert "the model of Kozlowski and Pazderski (2004)" in summary
    assert "f_r = 0.03," in summary and "mu_lat = 0.4;" in summary and "skid-steer model limits:" in summary

    scenario = load_scenario(EXAMPLES / "skid_steer_turn.toml")
    robot = scenario.robot
    data = robot.model.createData()
    h = 1e-5

    def energy(times):
        r = torques(robot, scenario.motion(times))
        q, v, _ = robot.full_state(r.motion.q, r.motion.q_dot, r.motion.q_ddot, r.wheel_angle, r.wheel_rate,
                                   r.wheel_acc)  # fmt: skip
        return np.array([pin.computeKineticEnergy(robot.model, data, a, b) + pin.computePotentialEnergy(robot.model,
                         data, a) for a, b in zip(q, v)])  # fmt: skip

    t = scenario.t[5:-5:5]
    result = torques(robot, scenario.motion(t))
    power = np.sum(result.tau * np.hstack([result.wheel_rate, result.motion.q_dot[:, 3:]]), axis=1)
    d_energy = (energy(t + h) - energy(t - h)) / (2 * h)
    np.testing.assert_allclose(power, d_energy + result.skid.dissipated, atol=POWER_RTOL * np.max(np.abs(power)))
    assert np.max(result.skid.dissipated) > 1.0
    assert "!! SLIDES" not in summary and "peak usage 0.8" in summary, summary
    assert "friction (mu=0.8, the ground's grip, which judges the usage; mu_lat=0.4" in summary


def test_the_pr2_example_runs_from_the_command_line(tmp_path, capsys):
    out = run(capsys, "torques", str(EXAMPLES / "pr2_casters.toml"), "--out", str(tmp_path))
    assert out.returncode == 0, out.stderr
    assert "minimum-norm" in (tmp_path / "summary.txt").read_text()
