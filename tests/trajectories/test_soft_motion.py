"""Soft motion against ruckig and closed-form double-S formulas: durations, bounds, targets, errors."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mobman import TrajectoryError, soft_motion
from tests.support import ruckig_reference as rk

BOUND_RTOL = 1e-9
TARGET_TOL = 1e-8
DURATION_RTOL = 1e-8
# Moves shorter than a microsecond (hypothesis finds them: a target acceleration of 1e-10) are decided by
# ruckig's own end-state tolerances; there the durations agree to a nanosecond instead.
DURATION_ATOL = 1e-9
SAMPLES = 600


def assert_as_fast_as_ruckig(traj, problem) -> None:
    """Equal to ruckig's time-optimal duration; or shorter, where ruckig's own profile is imprecise.

    Hypothesis finds tiny moves (e.g. from rest to an acceleration of 0.004 at jmax=42, all within half a
    millisecond) where ruckig ends about 1e-12 away from the target and is 9 % slower; ours must then
    be shorter and hit the target at least as precisely as ruckig does.
    """
    ref = rk.plan(*problem)
    if traj.duration == pytest.approx(ref.duration, rel=DURATION_RTOL, abs=DURATION_ATOL):
        return
    target = np.array(problem[3:6])
    theirs = np.max(np.abs(np.array([x[0] for x in ref.at_time(ref.duration)]) - target))
    ours = np.max(np.abs(np.array([x[0] for x in traj.at(traj.duration)[:3]]) - target))
    assert traj.duration < ref.duration and ours <= theirs, (
        f"{traj.duration} s vs ruckig {ref.duration} s; end-state error {ours} vs ruckig {theirs}"
    )


def check_profile(traj, goal, vf, af, j, a, v):
    """Sampled profile within the bounds (relative) over each axis's span, every axis at its target state at its end.

    Outside its span an axis continues with its boundary acceleration (tested on its own below), so
    the bounds are checked from 0 to each axis's own duration.
    """
    t = np.linspace(0.0, traj.duration, SAMPLES)
    t = np.sort(np.concatenate([t, np.cumsum(traj.segment_durations, axis=1).ravel()]))
    _, vel, acc, jerk = traj.at(t)
    inside = t[:, None] <= traj.durations[None, :]
    assert np.all(np.abs(vel) <= np.asarray(v) * (1 + BOUND_RTOL), where=inside)
    assert np.all(np.abs(acc) <= np.asarray(a) * (1 + BOUND_RTOL), where=inside)
    assert np.all(np.abs(jerk) <= np.asarray(j) * (1 + BOUND_RTOL), where=inside)
    for i, end in enumerate(traj.durations):
        p, vv, aa, _ = traj.at(end)
        scale = 1.0 + np.abs(goal[i])
        assert p[i] == pytest.approx(goal[i], abs=TARGET_TOL * scale)
        assert vv[i] == pytest.approx(np.broadcast_to(vf, goal.shape)[i], abs=TARGET_TOL * scale)
        assert aa[i] == pytest.approx(np.broadcast_to(af, goal.shape)[i], abs=TARGET_TOL * scale)


def test_paper_case_is_four_jerk_segments():
    traj = soft_motion([0.0, 0.0], [0.5, 0.5], jmax=0.5, amax=0.75, vmax=1.0)
    t1 = (0.5 / (2 * 0.5)) ** (1 / 3)  # neither A nor V reached: 4 segments of (D / (2 J))^(1/3)
    assert traj.duration == pytest.approx(4 * t1, rel=1e-14)
    assert traj.duration == pytest.approx(3.1748, abs=1e-4)
    np.testing.assert_allclose(traj.segment_durations[0], [t1, 0, t1, 0, t1, 0, t1], atol=1e-14)
    np.testing.assert_allclose(traj.segment_jerks[0], [0.5, 0, -0.5, 0, -0.5, 0, 0.5])


@pytest.mark.parametrize(
    "d, j, a, v, expected",
    [
        (10.0, 1.0, 1.0, 1.0, 10.0 + 1.0 + 1.0),  # both bounds reached: T = D/V + V/A + A/J
        (5.0, 4.0, 2.0, 1.5, 5.0 / 1.5 + 1.5 / 2.0 + 2.0 / 4.0),
        (2.0, 10.0, 1.0, 100.0, 0.1 + np.sqrt(0.01 + 8.0)),  # A reached, V not: A/J + sqrt((A/J)^2 + 4D/A)
        (0.01, 1.0, 10.0, 10.0, 4 * 0.005 ** (1 / 3)),  # neither: 4 (D / (2J))^(1/3)
        (10.0, 1.0, 10.0, 0.5, 20.0 + 2 * np.sqrt(0.5)),  # V reached, A not: D/V + 2 sqrt(V/J)
        (-10.0, 1.0, 1.0, 1.0, 12.0),  # negative move
    ],
)
def test_closed_form_double_s_durations(d, j, a, v, expected):
    traj = soft_motion(0.0, d, jmax=j, amax=a, vmax=v)
    assert traj.duration == pytest.approx(expected, rel=1e-12)
    check_profile(traj, np.array([d]), 0.0, 0.0, j, a, v)


def _double_s(d, j, a, v):
    """Closed-form rest-to-rest duration, written out here from the textbook case analysis."""
    d = abs(d)
    if v * j >= a * a:  # A can be reached before V
        if d >= v * (v / a + a / j):
            return d / v + v / a + a / j
        if d >= 2 * a**3 / j**2:
            return a / j + np.sqrt((a / j) ** 2 + 4 * d / a)
        return 4 * (d / (2 * j)) ** (1 / 3)
    if d >= 2 * v * np.sqrt(v / j):
        return d / v + 2 * np.sqrt(v / j)
    return 4 * (d / (2 * j)) ** (1 / 3)


positive = st.floats(min_value=0.05, max_value=50.0)
moves = st.floats(min_value=-100.0, max_value=100.0).filter(lambda x: abs(x) > 1e-6)


@settings(max_examples=400, deadline=None)
@given(moves, positive, positive, positive)
def test_rest_to_rest_matches_double_s_and_ruckig(d, j, a, v):
    traj = soft_motion(0.0, d, jmax=j, amax=a, vmax=v)
    assert traj.duration == pytest.approx(_double_s(d, j, a, v), rel=1e-10)
    assert traj.duration == pytest.approx(rk.duration(0, 0, 0, d, 0, 0, j, a, v), rel=DURATION_RTOL, abs=DURATION_ATOL)


@st.composite
def problems(draw):
    """Random limits and boundary states, at a resolution of 1e-9 (so no 1e-300 states)."""
    j, a, v = draw(positive), draw(positive), draw(positive)
    frac = st.floats(min_value=-1.0, max_value=1.0).map(lambda x: round(x, 9))
    v0, a0, vf, af = draw(frac) * v, draw(frac) * a, draw(frac) * v, draw(frac) * a
    place = st.floats(-10, 10).map(lambda x: round(x, 9))
    return draw(place), v0, a0, draw(place), vf, af, j, a, v


@settings(max_examples=500, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(problems())
def test_time_optimal_with_boundary_states_matches_ruckig(problem):
    p0, v0, a0, pf, vf, af, j, a, v = problem
    if not rk.reachable(v0, a0, vf, af, j, v * (1 - 1e-9)):  # the thin band at the boundary may go either way
        if not rk.reachable(v0, a0, vf, af, j, v * (1 + 1e-9)):
            with pytest.raises(TrajectoryError, match="vmax"):
                soft_motion(p0, pf, jmax=j, amax=a, vmax=v, v0=v0, a0=a0, vf=vf, af=af)
        return
    traj = soft_motion(p0, pf, jmax=j, amax=a, vmax=v, v0=v0, a0=a0, vf=vf, af=af)
    if (p0, v0, a0) == (pf, vf, af):
        # Already there: 0 s. (ruckig plans a loop back to the same moving state instead.)
        assert traj.duration == 0.0
        return
    check_profile(traj, np.array([pf]), vf, af, j, a, v)
    assert_as_fast_as_ruckig(traj, problem)


def test_thousands_of_random_cases_match_ruckig(rng):
    n = 4000
    j, a, v = (10 ** rng.uniform(-1, 1.5, n) for _ in range(3))
    v0, vf = rng.uniform(-1, 1, (2, n)) * v
    a0, af = rng.uniform(-1, 1, (2, n)) * a
    p0, pf = rng.uniform(-5, 5, (2, n))
    ok = np.array([rk.reachable(*x) for x in zip(v0, a0, vf, af, j, v)])
    args = [x[ok] for x in (p0, v0, a0, pf, vf, af, j, a, v)]
    batch = soft_motion(
        args[0],
        args[3],
        jmax=args[6],
        amax=args[7],
        vmax=args[8],
        v0=args[1],
        a0=args[2],
        vf=args[4],
        af=args[5],
        synchronize=False,
    )
    reference = np.array([rk.duration(*x) for x in zip(*args)])
    assert ok.sum() > 1500
    np.testing.assert_allclose(batch.durations, reference, rtol=DURATION_RTOL)


@pytest.mark.parametrize(
    "case",
    [
        dict(start=0.0, goal=1e-9, v0=0, a0=0, vf=0, af=0),  # tiny move
        dict(start=2.0, goal=2.0, v0=0, a0=0, vf=0, af=0),  # no move
        dict(start=0.0, goal=0.1, v0=0.9, a0=0.5, vf=0, af=0),  # fast towards a near target: overshoot, come back
        dict(start=0.0, goal=-0.5, v0=0.8, a0=0.0, vf=-0.3, af=0.2),  # moving away from the target
        dict(start=0.0, goal=3.0, v0=-0.5, a0=-0.9, vf=0.9, af=0.0),  # asymmetric states, both limits
        dict(start=1.0, goal=1.0, v0=0.5, a0=0.0, vf=-0.5, af=0.0),  # same place, reversed velocity
        dict(start=0.0, goal=5.0, v0=1.0, a0=0.0, vf=1.0, af=0.0),  # cruise at the limit
    ],
)
def test_special_cases_match_ruckig(case):
    j, a, v = 2.0, 1.0, 1.0
    traj = soft_motion(
        case["start"], case["goal"], jmax=j, amax=a, vmax=v, v0=case["v0"], a0=case["a0"], vf=case["vf"], af=case["af"]
    )
    expected = rk.duration(case["start"], case["v0"], case["a0"], case["goal"], case["vf"], case["af"], j, a, v)
    assert traj.duration == pytest.approx(expected, rel=DURATION_RTOL, abs=1e-12)
    check_profile(traj, np.array([case["goal"]]), case["vf"], case["af"], j, a, v)


def test_sampled_positions_match_ruckig_along_the_way(rng):
    for _ in range(20):
        problem = (0.0, 0.3, -0.2, rng.uniform(-3, 3), -0.1, 0.1, 1.5, 0.8, 0.7)
        ours = soft_motion(problem[0], problem[3], jmax=1.5, amax=0.8, vmax=0.7, v0=0.3, a0=-0.2, vf=-0.1, af=0.1)
        ref = rk.plan(*problem)
        for t in np.linspace(0, ref.duration, 25):
            p, vel, acc = ref.at_time(t)
            got = ours.at(t)
            assert got[0][0] == pytest.approx(p[0], abs=1e-8)
            assert got[1][0] == pytest.approx(vel[0], abs=1e-8)
            assert got[2][0] == pytest.approx(acc[0], abs=1e-8)


def test_synchronised_axes_arrive_together_at_the_slowest_time(rng):
    for _ in range(40):
        n = 3
        j, a, v = (10 ** rng.uniform(-0.5, 1, n) for _ in range(3))
        start, goal = rng.uniform(-2, 2, (2, n))
        v0 = rng.uniform(-0.3, 0.3, n) * v
        vf = rng.uniform(-0.3, 0.3, n) * v
        traj = soft_motion(start, goal, jmax=j, amax=a, vmax=v, v0=v0, vf=vf)
        slowest = max(rk.duration(start[i], v0[i], 0, goal[i], vf[i], 0, j[i], a[i], v[i]) for i in range(n))
        assert traj.duration == pytest.approx(slowest, rel=DURATION_RTOL)
        np.testing.assert_allclose(traj.durations, traj.duration, rtol=1e-12)
        check_profile(traj, goal, vf, 0.0, j, a, v)


def test_rest_to_rest_with_equal_limits_is_a_straight_line(rng):
    start, goal = rng.uniform(-2, 2, (2, 4))
    traj = soft_motion(start, goal, jmax=2.0, amax=1.0, vmax=0.8)
    assert traj.duration == pytest.approx(
        max(rk.duration(s, 0, 0, g, 0, 0, 2.0, 1.0, 0.8) for s, g in zip(start, goal)), rel=DURATION_RTOL
    )
    np.testing.assert_allclose(traj.segment_durations, traj.segment_durations[:1].repeat(4, axis=0))
    p, *_ = traj.at(np.linspace(0, traj.duration, 50))
    frac = (p - start) / (goal - start)
    np.testing.assert_allclose(frac, frac[:, :1].repeat(4, axis=1), atol=1e-12)


def test_rest_to_rest_with_different_limits_still_arrives_at_the_slowest_time():
    # Axis 0 binds the jerk, axis 1 the velocity: a straight line would be slower than either.
    start, goal = np.zeros(2), np.array([1.0, 1.0])
    j, a, v = np.array([0.5, 50.0]), np.array([5.0, 5.0]), np.array([5.0, 0.4])
    traj = soft_motion(start, goal, jmax=j, amax=a, vmax=v)
    slowest = max(rk.duration(0, 0, 0, 1, 0, 0, j[i], a[i], v[i]) for i in range(2))
    assert traj.duration == pytest.approx(slowest, rel=DURATION_RTOL)
    check_profile(traj, goal, 0.0, 0.0, j, a, v)


def test_independent_axes_keep_their_own_durations(rng):
    start, goal = rng.uniform(-2, 2, (2, 5))
    traj = soft_motion(start, goal, jmax=1.0, amax=1.0, vmax=1.0, synchronize=False)
    expected = [rk.duration(s, 0, 0, g, 0, 0, 1.0, 1.0, 1.0) for s, g in zip(start, goal)]
    np.testing.assert_allclose(traj.durations, expected, rtol=DURATION_RTOL)
    assert traj.duration == pytest.approx(max(expected), rel=DURATION_RTOL)
    check_profile(traj, goal, 0.0, 0.0, 1.0, 1.0, 1.0)


@pytest.mark.parametrize("v0, vf", [(0.0, 0.0), (0.4, -0.2)])
def test_a_longer_duration_is_met_exactly(v0, vf):
    traj = soft_motion([0.0, 1.0], [2.0, -1.0], jmax=1.0, amax=1.0, vmax=1.0, v0=v0, vf=vf, duration=9.0)
    np.testing.assert_allclose(traj.durations, 9.0, rtol=1e-12)
    check_profile(traj, np.array([2.0, -1.0]), vf, 0.0, 1.0, 1.0, 1.0)


def test_exact_cubic_evaluation_against_integration():
    traj = soft_motion(0.0, 3.0, jmax=2.0, amax=1.0, vmax=1.2, v0=0.3, a0=0.5)
    t = np.linspace(0, traj.duration, 20001)
    p, v, a, _ = traj.at(t)
    dt = t[1] - t[0]
    np.testing.assert_allclose(
        np.concatenate([[0], np.cumsum((a[1:, 0] + a[:-1, 0]) / 2 * dt)]) + 0.3, v[:, 0], atol=1e-6
    )
    np.testing.assert_allclose(np.concatenate([[0], np.cumsum((v[1:, 0] + v[:-1, 0]) / 2 * dt)]), p[:, 0], atol=1e-6)


def test_segments_are_inspectable():
    traj = soft_motion(0.0, 10.0, jmax=1.0, amax=1.0, vmax=1.0)
    np.testing.assert_allclose(traj.segment_durations[0], [1, 0, 1, 8, 1, 0, 1], atol=1e-12)
    assert set(np.abs(traj.segment_jerks[0]).tolist()) <= {0.0, 1.0}


def test_outside_the_profile_the_end_states_are_held():
    traj = soft_motion(0.0, 1.0, jmax=1, amax=1, vmax=1)
    p, v, a, j = traj.at(np.array([-1.0, traj.duration + 5.0]))
    np.testing.assert_allclose(p[:, 0], [0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(j[:, 0], [0.0, 0.0])
    assert traj.at(0.5)[0].shape == (1,)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(jmax=0, amax=1, vmax=1), r"jmax must be positive, got \[0.0\]"),
        (dict(jmax=1, amax=-2, vmax=1), r"amax must be positive, got \[-2.0\]"),
        (dict(jmax=1, amax=np.inf, vmax=1), "amax must be finite"),
        (dict(jmax=1, amax=1, vmax=np.nan), "vmax must be finite"),
        (dict(jmax=1, amax=1, vmax=1, v0=2.0), "v0=2 is outside the limit vmax=1"),
        (dict(jmax=1, amax=1, vmax=1, af=-1.5), "af=-1.5 is outside the limit amax=1"),
        (dict(jmax=1, amax=1, vmax=1, v0=0.9, a0=0.9), "start state v0=0.9, a0=0.9 exceeds vmax=1"),
        (dict(jmax=1, amax=1, vmax=1, vf=0.9, af=-0.9), "target state vf=0.9, af=-0.9 cannot be reached"),
        (dict(jmax=1, amax=1, vmax=1, duration=0.5), "duration 0.5 s is shorter than the minimum 3.17"),
        (dict(jmax=1, amax=1, vmax=1, duration=-1.0), "duration must be a non-negative finite time"),
    ],
)
def test_bad_input_is_named(kwargs, message):
    with pytest.raises(TrajectoryError, match=message):
        soft_motion(0.0, 1.0, **kwargs)


def test_mismatched_shapes_are_named():
    with pytest.raises(TrajectoryError, match="vmax has 3 axes, expected 2"):
        soft_motion([0, 0], [1, 1], jmax=1, amax=1, vmax=[1, 1, 1])
    with pytest.raises(TrajectoryError, match="start has 2 axes but goal has 3"):
        soft_motion([0, 0], [1, 1, 1], jmax=1, amax=1, vmax=1)
    with pytest.raises(TrajectoryError, match=r"v0\[1\]=5 is outside"):
        soft_motion([0, 0], [1, 1], jmax=1, amax=1, vmax=1, v0=[0.0, 5.0])
    with pytest.raises(TrajectoryError, match="start must be finite"):
        soft_motion(np.nan, 1, jmax=1, amax=1, vmax=1)


def test_batch_evaluation_in_blocks_matches_each_axis_alone(rng):
    """More axes than one evaluation block holds: every block must land in its own columns."""
    n = 20_000  # > EVAL_CHUNK axes, so the axes are evaluated in several blocks
    goal = rng.uniform(-2, 2, n)
    batch = soft_motion(np.zeros(n), goal, jmax=1.0, amax=1.0, vmax=1.0, synchronize=False)
    t = np.linspace(0.0, float(batch.duration), 7)
    got = batch.at(t)
    for i in (0, 16_383, 16_384, n - 1):
        alone = soft_motion(0.0, goal[i], jmax=1.0, amax=1.0, vmax=1.0).at(t)
        for k in range(4):
            np.testing.assert_allclose(got[k][:, i], alone[k][:, 0], atol=1e-12)


def _end_state(durations, jerks):
    """Exact end (p, v, a) of constant-jerk segments from rest, each segment integrated in closed form."""
    p = v = a = 0.0
    for h, jk in zip(durations, jerks):
        p, v, a = p + v * h + a * h**2 / 2 + jk * h**3 / 6, v + a * h + jk * h**2 / 2, a + jk * h
    return p, v, a


def test_rest_to_rest_in_a_prescribed_duration_closed_form(rng):
    """The closed-form lowest-cruise profile reaches the goal at rest at exactly T within the limits, and is the
    profile the cruise search finds wherever that search finds one."""
    from mobman.trajectories.jerk.cruise import cruise_profile
    from mobman.trajectories.jerk.fixed_duration import rest_to_rest_in
    from mobman.trajectories.jerk.one_axis import rest_to_rest

    searched = 0
    for _ in range(2000):
        j, a, v = 10 ** rng.uniform(-1, 1.5, 3)
        d = rng.uniform(-5, 5)
        fastest = sum(rest_to_rest(abs(d), j, a, v))
        duration = fastest * (1 + 10 ** rng.uniform(-7, 0.7))
        found = rest_to_rest_in(d, j, a, v, duration)
        assert found is not None, (d, j, a, v, duration)
        t, jerks = (np.array(x) for x in found)
        assert np.all(t >= 0) and t.sum() == pytest.approx(duration, rel=1e-14)
        p, vel, acc = _end_state(t, jerks)
        scale = 1 + abs(d)
        assert (p, vel, acc) == pytest.approx((d, 0.0, 0.0), abs=TARGET_TOL * scale)
        peak_v = abs(jerks[0]) * t[0] ** 2 + abs(jerks[0]) * t[0] * t[1]  # at the end of the first ramp-down
        assert abs(jerks[0]) * t[0] <= a * (1 + BOUND_RTOL) and peak_v <= v * (1 + BOUND_RTOL)
        ref = cruise_profile(0.0, 0.0, 0.0, d, 0.0, 0.0, j, a, v, duration)  # in Python, compiled or not
        if ref[0]:
            searched += 1
            np.testing.assert_allclose(t, ref[1], rtol=0, atol=1e-12 * (1 + duration))
            np.testing.assert_array_equal(jerks, ref[2])
    assert searched > 1000


def test_synchronised_rest_to_rest_axes_arrive_together(rng):
    for _ in range(30):
        n = 6
        j, a, v = (10 ** rng.uniform(-0.5, 1, n) for _ in range(3))
        start, goal = rng.uniform(-2, 2, (2, n))
        goal[0] = start[0]  # one axis does not move
        traj = soft_motion(start, goal, jmax=j, amax=a, vmax=v)
        slowest = max(rk.duration(start[i], 0, 0, goal[i], 0, 0, j[i], a[i], v[i]) for i in range(n))
        assert traj.duration == pytest.approx(slowest, rel=DURATION_RTOL)
        np.testing.assert_allclose(traj.durations, traj.duration, rtol=1e-12)
        check_profile(traj, goal, 0.0, 0.0, j, a, v)


@pytest.mark.parametrize("d", [1e-100, -1e-60, 1e-30, 1e-12])
def test_a_tiny_move_in_a_prescribed_duration_reaches_its_goal(d):
    """The ramp s solves J s^2 (T - 2 s) = d: for tiny d the first guess is the root, which must be kept."""
    traj = soft_motion(0.0, d, jmax=1.0, amax=1.0, vmax=1.0, duration=2.0)
    p, v, a, _ = (x[0] for x in traj.at(2.0))
    assert traj.duration == pytest.approx(2.0, rel=1e-15)
    assert p == pytest.approx(d, rel=1e-12) and v == pytest.approx(0.0, abs=1e-12 * abs(d))
    assert a == pytest.approx(0.0, abs=1e-12 * abs(d) ** (1 / 3))
