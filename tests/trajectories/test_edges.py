"""Trajectories at their edges: motions that end moving continue, spans too short, bounded heading integration."""

from __future__ import annotations

import numpy as np
import pytest

from tests.support.scenarios import write_scenario

SOFT = (
    'robot = "paper"\n[time]\nduration = {duration}\ndt = 0.01\n[platform]\ntype = "path"\nx = [0.0, 0.1]\n'
    'y = [0.0, 0.1]\n[joints.joint_1]\ntype = "soft_motion"\ngoal = {goal}\njmax = 1.0\namax = 1.0\nvmax = {vmax}\n'
    "vf = {vf}\n"
)


def test_a_profile_that_ends_moving_keeps_moving(tmp_path):
    from mobman.files.scenario import load_scenario

    scenario = load_scenario(write_scenario(tmp_path, SOFT.format(duration=4.0, goal=0.5, vmax=1.0, vf=0.3)))
    m = scenario.motion()
    duration = scenario.joints[0].duration
    after = m.t > duration + 1e-9
    assert after.sum() > 10
    np.testing.assert_allclose(m.q_dot[after, 3], 0.3, atol=1e-12)  # af = 0: it continues at vf
    np.testing.assert_allclose(m.q[after, 3], 0.5 + 0.3 * (m.t[after] - duration), atol=1e-12)


def test_csv_samples_that_end_moving_continue_and_are_said(tmp_path):
    from mobman.files.scenario import load_scenario

    t = np.arange(0.0, 1.0 + 1e-9, 0.01)
    lines = ["t,joint_1"] + [f"{x:.17g},{0.2 * x:.17g}" for x in t]  # 0.2 rad/s, ending moving at t = 1 s
    (tmp_path / "log.csv").write_text("\n".join(lines) + "\n")
    text = 'robot = "paper"\n[time]\nduration = 2.0\ndt = 0.01\n[joints.joint_1]\ntype = "csv"\nfile = "log.csv"\n'
    scenario = load_scenario(write_scenario(tmp_path, text))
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
