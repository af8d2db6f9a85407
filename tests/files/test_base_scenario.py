"""A scenario's base keys reach the model: roller_angles per wheel change the mecanum formula."""

from __future__ import annotations

import numpy as np
import pytest

from mobman.dynamics.bases import base_kinematics
from mobman.files.scenario import load_scenario
from tests.support.base_urdfs import Base, mecanum_urdf

CORNERS = ("front_left", "front_right", "rear_left", "rear_right")


def test_roller_angles_of_a_scenario_give_the_rates_of_that_arrangement(tmp_path):
    """Rollers at +45 degrees on every wheel: r w_i = v_x - v_y - (x_i + y_i) omega (Lynch and Park, Eq. (13.10)).

    The scenario's table used to reach the loader as (name, angle) pairs, refused as unknown wheel names."""
    b = Base(arm=False)
    (tmp_path / "robot.urdf").write_text(mecanum_urdf(b))
    angles = ", ".join(f"wheel_{c}_joint = 45.0" for c in CORNERS)
    (tmp_path / "s.toml").write_text(
        f'robot = "robot.urdf"\nbase = "mecanum"\nroller_angles = {{ {angles} }}\n'
        '[time]\nduration = 1.0\ndt = 0.05\n[platform]\ntype = "holonomic"\nx = [0.0, 0.1]\ny = [0.0, 0.2]\n'
        "phi = [0.0, 0.3]\n"
    )
    scenario = load_scenario(tmp_path / "s.toml")
    motion = scenario.motion()
    kin = base_kinematics(scenario.robot, motion)
    phi = motion.q[:, 2]
    vx = np.cos(phi) * motion.q_dot[:, 0] + np.sin(phi) * motion.q_dot[:, 1]
    vy = -np.sin(phi) * motion.q_dot[:, 0] + np.cos(phi) * motion.q_dot[:, 1]
    w = motion.q_dot[:, 2]
    for corner, (x, y, _) in b.wheel_centres().items():
        rate = kin.rate[:, kin.joints.index(f"wheel_{corner}_joint")]
        np.testing.assert_allclose(rate * b.radius, vx - vy - (x + y) * w, rtol=0, atol=1e-12)


def test_platform_axes_a_scenario_leaves_out_are_said_to_hold_zero(tmp_path):
    """A holonomic platform giving x and phi only held y at 0 without a word: now listed with the joints that hold
    still (the motion itself: y and its rate 0 throughout)."""
    from mobman.dynamics.inverse import torques
    from mobman.report.summary import scenario_summary

    (tmp_path / "robot.urdf").write_text(mecanum_urdf(Base(arm=False)))
    (tmp_path / "s.toml").write_text(
        'robot = "robot.urdf"\nbase = "mecanum"\n[time]\nduration = 1.0\ndt = 0.05\n'
        '[platform]\ntype = "holonomic"\nx = [0.0, 0.1]\nphi = [0.0, 0.3]\n'
    )
    scenario = load_scenario(tmp_path / "s.toml")
    assert scenario.held == (("platform y [m]", 0.0),)
    motion = scenario.motion()
    assert not np.any(motion.q[:, 1]) and not np.any(motion.q_dot[:, 1])
    text = scenario_summary(scenario, torques(scenario.robot, motion), ()).text
    assert "hold still at: platform y [m] 0" in text, text


@pytest.mark.parametrize("platform, ends", [
    ('x = { type = "soft_motion", start = 0.0, goal = 3.0, jmax = 1.0, amax = 0.3, vmax = 0.25 }', None),
    ("points = [[0.0, 0.0, 0.0, 0.0], [3.0, 0.5, 0.2, 0.3]]", 3.0),
])  # fmt: skip
def test_a_platform_plan_longer_than_the_scenario_is_said_to_be_cut_off(tmp_path, platform, ends):
    """A holonomic x profile needing 13 s (or points to 3 s) in a 2 s scenario ended mid-motion with exit 0 and no
    word, where a joint's profile is said cut off (and refused by --strict)."""
    from mobman.trajectories.seven_segment import soft_motion

    (tmp_path / "robot.urdf").write_text(mecanum_urdf(Base(arm=False)))
    roller = ", ".join(f"wheel_{c}_joint = 45.0" for c in CORNERS)
    (tmp_path / "s.toml").write_text(
        f'robot = "robot.urdf"\nbase = "mecanum"\nroller_angles = {{ {roller} }}\n[time]\nduration = 2.0\n'
        f'dt = 0.05\n[platform]\ntype = "holonomic"\n{platform}\n'
    )
    scenario = load_scenario(tmp_path / "s.toml")
    if ends is None:  # the profile's own duration, computed here by the planner
        ends = soft_motion(0.0, 3.0, jmax=1.0, amax=0.3, vmax=0.25).duration
    assert [c.ends for c in scenario.cut_off] == [pytest.approx(ends)]
    assert any(w.startswith("platform: its motion lasts until") and "cut off" in w for w in scenario.warnings)
    assert scenario.motion().q_dot[-1, 0] != 0.0  # still moving when the scenario ends
