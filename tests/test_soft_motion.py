"""Rest-to-rest soft motion: the paper's case, closed-form double-S formulas, ruckig."""

from __future__ import annotations

import numpy as np
import pytest
import ruckig

from mobman import TrajectoryError, soft_motion

BOUND_RTOL = 1e-9
TARGET_TOL = 1e-8
DURATION_RTOL = 1e-8


def ruckig_duration(d: float, j: float, a: float, v: float) -> float:
    inp = ruckig.InputParameter(1)
    inp.current_position, inp.target_position = [0.0], [d]
    inp.max_jerk, inp.max_acceleration, inp.max_velocity = [j], [a], [v]
    traj = ruckig.Trajectory(1)
    result = ruckig.Ruckig(1).calculate(inp, traj)
    assert result == ruckig.Result.Working
    return traj.duration


def test_paper_case_is_four_jerk_segments():
    traj = soft_motion([0.0, 0.0], [0.5, 0.5], jmax=0.5, amax=0.75, vmax=1.0)
    # Neither A nor V is reached: 4 segments of t1 = (D / (2 J))^(1/3).
    t1 = (0.5 / (2 * 0.5)) ** (1 / 3)
    assert traj.duration == pytest.approx(4 * t1, rel=1e-14)
    assert traj.duration == pytest.approx(3.1748, abs=1e-4)
    np.testing.assert_allclose(traj.segment_durations[0], [t1, 0, t1, 0, t1, 0, t1], atol=1e-14)
    np.testing.assert_allclose(traj.segment_jerks[0], [0.5, 0, -0.5, 0, -0.5, 0, 0.5])


@pytest.mark.parametrize(
    "d, j, a, v, expected",
    [
        # Both bounds reached: T = D/V + V/A + A/J.
        (10.0, 1.0, 1.0, 1.0, 10.0 + 1.0 + 1.0),
        (5.0, 4.0, 2.0, 1.5, 5.0 / 1.5 + 1.5 / 2.0 + 2.0 / 4.0),
        # A reached, V not: T = A/J + sqrt((A/J)^2 + 4 D/A).
        (2.0, 10.0, 1.0, 100.0, 0.1 + np.sqrt(0.01 + 8.0)),
        # Neither: T = 4 (D / (2 J))^(1/3).
        (0.01, 1.0, 10.0, 10.0, 4 * (0.005) ** (1 / 3)),
        # V reached, A not: T = D/V + 2 sqrt(V/J).
        (10.0, 1.0, 10.0, 0.5, 20.0 + 2 * np.sqrt(0.5)),
    ],
)
def test_closed_form_durations(d, j, a, v, expected):
    assert soft_motion(0.0, d, jmax=j, amax=a, vmax=v).duration == pytest.approx(expected, rel=1e-12)


def test_durations_match_ruckig(rng):
    for _ in range(2000):
        d = 10 ** rng.uniform(-4, 2) * rng.choice([-1, 1])
        j, a, v = 10 ** rng.uniform(-1, 2, 3)
        ours = soft_motion(0.0, d, jmax=j, amax=a, vmax=v).duration
        assert ours == pytest.approx(ruckig_duration(d, j, a, v), rel=DURATION_RTOL)


def test_profiles_stay_in_bounds_and_hit_the_target(rng):
    for _ in range(300):
        start = rng.uniform(-2, 2, 3)
        goal = rng.uniform(-2, 2, 3)
        j, a, v = 10 ** rng.uniform(-1, 1.5, (3, 3))
        traj = soft_motion(start, goal, jmax=j, amax=a, vmax=v)
        t = np.linspace(0, traj.duration, 400)
        p, vel, acc, jerk = traj.at(t)
        assert np.all(np.abs(vel) <= v * (1 + BOUND_RTOL))
        assert np.all(np.abs(acc) <= a * (1 + BOUND_RTOL))
        assert np.all(np.abs(jerk) <= j * (1 + BOUND_RTOL))
        end = traj.at(traj.duration)
        np.testing.assert_allclose(end[0], goal, atol=TARGET_TOL)
        np.testing.assert_allclose(end[1], 0.0, atol=TARGET_TOL)
        np.testing.assert_allclose(end[2], 0.0, atol=TARGET_TOL)
        # Straight line in joint space: every axis at the same fraction of its move.
        frac = (p - start) / (goal - start)
        np.testing.assert_allclose(frac, frac[:, :1].repeat(3, axis=1), atol=1e-9)


def test_exact_cubic_evaluation_against_integration():
    traj = soft_motion(0.0, 3.0, jmax=2.0, amax=1.0, vmax=1.2)
    t = np.linspace(0, traj.duration, 20001)
    p, v, a, j = traj.at(t)
    # Integrate the sampled jerk (trapezoid) and compare.
    dt = t[1] - t[0]
    a_int = np.concatenate([[0], np.cumsum((a[1:, 0] + a[:-1, 0]) / 2 * dt)])
    np.testing.assert_allclose(a_int, v[:, 0], atol=1e-6)


def test_zero_and_tiny_moves():
    traj = soft_motion([1.0, 2.0], [1.0, 2.0], jmax=1, amax=1, vmax=1)
    assert traj.duration == 0.0
    np.testing.assert_allclose(traj.at(0.3)[0], [1.0, 2.0])
    tiny = soft_motion(0.0, 1e-12, jmax=1, amax=1, vmax=1)
    assert tiny.at(tiny.duration)[0][0] == pytest.approx(1e-12, abs=1e-20)


def test_after_the_end_the_goal_is_held():
    traj = soft_motion(0.0, 1.0, jmax=1, amax=1, vmax=1)
    p, v, a, j = traj.at(np.array([-1.0, traj.duration + 5.0]))
    np.testing.assert_allclose(p[:, 0], [0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(j[:, 0], [0.0, 0.0])


def test_bad_limits_are_named():
    with pytest.raises(TrajectoryError, match=r"jmax must be positive, got \[0.0\]"):
        soft_motion(0, 1, jmax=0, amax=1, vmax=1)
    with pytest.raises(TrajectoryError, match="amax must be finite"):
        soft_motion(0, 1, jmax=1, amax=np.inf, vmax=1)
    with pytest.raises(TrajectoryError, match="vmax has 3 axes, expected 2"):
        soft_motion([0, 0], [1, 1], jmax=1, amax=1, vmax=[1, 1, 1])
    with pytest.raises(TrajectoryError, match="start must be finite"):
        soft_motion(np.nan, 1, jmax=1, amax=1, vmax=1)
