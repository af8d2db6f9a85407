"""The planner (one implementation for single calls and batch mode) against ruckig, closed forms, and the
out-of-span rule."""

from __future__ import annotations

import numpy as np
import pytest

from benchmarks.planner_problems import SAME_ATOL, SAME_RTOL, edge_cases, problems
from mobman import soft_motion
from mobman.trajectories.jerk import jerk_limited, one_axis
from mobman.trajectories.seven_segment import _OneAxis
from tests.support import ruckig_reference as rk

DURATION_RTOL = 1e-8  # against ruckig, as in test_soft_motion
FD_TOL = 1e-6  # central differences, h = 1e-5 s
STEP = 1e-5


def test_batch_mode_is_the_single_problem_planner_bitwise_and_ruckig(rng):
    """Batch mode hands the problems to the same kernel: the same numbers to the bit; and they are ruckig's."""
    args = problems(rng, 6000)
    n = len(args[0])
    assert n > 3000
    seg, jerks, total = jerk_limited.time_optimal(*args)
    found = [one_axis.solve(*map(float, x)) for x in zip(*args)]  # in Python, whether or not one is compiled
    for i, (ok, durations, sign, duration) in enumerate(found):
        assert ok, f"problem {i}: no profile, batch {total[i]} s"
        assert duration == total[i] and durations == tuple(seg[i]) and sign * args[6][i] == jerks[i, 0]
        if i % 10 == 0:
            assert duration == pytest.approx(rk.duration(*(float(x[i]) for x in args)), rel=DURATION_RTOL)


def test_single_calls_equal_batch_mode_with_samples(rng):
    args = problems(rng, 800)
    p0, v0, a0, pf, vf, af, j, a, v = args
    batch = soft_motion(p0, pf, jmax=j, amax=a, vmax=v, v0=v0, a0=a0, vf=vf, af=af, synchronize=False)
    cases = list(zip(*(x.tolist() for x in args))) + edge_cases()
    for i, (s, sv, sa, g, gv, ga, jj, aa, vv) in enumerate(cases):
        single = soft_motion(s, g, jmax=jj, amax=aa, vmax=vv, v0=sv, a0=sa, vf=gv, af=ga)
        assert isinstance(single, _OneAxis)  # the float path, not the array path
        if i < len(p0):
            ref_seg, ref_jerk, ref_duration = batch.segment_durations[i], batch.segment_jerks[i], batch.durations[i]
        else:
            alone = soft_motion(*(np.array([x]) for x in (s, g)), jmax=jj, amax=aa, vmax=vv, v0=sv, a0=sa, vf=gv, af=ga)
            assert not isinstance(alone, _OneAxis)
            ref_seg, ref_jerk, ref_duration = alone.segment_durations[0], alone.segment_jerks[0], alone.duration
        assert single.duration == pytest.approx(ref_duration, rel=SAME_RTOL, abs=SAME_ATOL)
        np.testing.assert_allclose(single.segment_durations[0], ref_seg, rtol=0, atol=SAME_ATOL * (1 + ref_duration))
        np.testing.assert_array_equal(single.segment_jerks[0], ref_jerk)
        if i % 20 == 0:
            t = np.linspace(-0.5, ref_duration + 0.5, 41)
            ours = single.at(t)
            theirs = (batch.at(t) if i < len(p0) else alone.at(t))[:4]
            scale = 1 + abs(s) + abs(g) + vv * (ref_duration + 1) + aa + jj
            for k in range(4):
                col = theirs[k][:, i] if i < len(p0) else theirs[k][:, 0]
                np.testing.assert_allclose(ours[k][:, 0], col, rtol=0, atol=SAME_ATOL * scale)


def test_rest_to_rest_single_calls_equal_batch_mode_and_ruckig(rng):
    n = 2000
    j, a, v = (10 ** rng.uniform(-1, 1.5, n) for _ in range(3))
    d = rng.uniform(-10, 10, n)
    d[:3] = [0.0, 1e-12, -1e-12]
    batch = soft_motion(np.zeros(n), d, jmax=j, amax=a, vmax=v, synchronize=False)
    for i in range(n):
        single = soft_motion(0.0, float(d[i]), jmax=float(j[i]), amax=float(a[i]), vmax=float(v[i]))
        assert isinstance(single, _OneAxis)
        np.testing.assert_allclose(single.segment_durations[0], batch.segment_durations[i], rtol=SAME_RTOL, atol=0)
        np.testing.assert_array_equal(single.segment_jerks[0], batch.segment_jerks[i])
        if i % 50 == 3:
            expected = rk.duration(0, 0, 0, d[i], 0, 0, j[i], a[i], v[i])
            assert single.duration == pytest.approx(expected, rel=DURATION_RTOL, abs=1e-9)


def test_float_planner_matches_ruckig(rng):
    args = problems(rng, 300)
    for x in zip(*args):
        traj = soft_motion(x[0], x[3], jmax=x[6], amax=x[7], vmax=x[8], v0=x[1], a0=x[2], vf=x[4], af=x[5])
        assert traj.duration == pytest.approx(rk.duration(*x), rel=DURATION_RTOL)


def test_past_the_end_the_motion_continues_as_ruckig_does(rng):
    """After the duration both continue with the final acceleration and zero jerk (ruckig's at_time)."""
    for _ in range(20):
        problem = (0.0, 0.2, 0.1, rng.uniform(-3, 3), rng.uniform(-0.6, 0.6), rng.uniform(-0.5, 0.5), 1.5, 1.0, 0.8)
        p0, v0, a0, pf, vf, af, j, a, v = problem
        ours = soft_motion(p0, pf, jmax=j, amax=a, vmax=v, v0=v0, a0=a0, vf=vf, af=af)
        ref = rk.plan(*problem)
        for dt in (0.0, 0.3, 2.0, 10.0):
            p, vel, acc = (x[0] for x in ref.at_time(ref.duration + dt))
            got = [x[0] for x in ours.at(ours.duration + dt)]
            scale = 1 + abs(pf) + abs(vf) * dt + abs(af) * dt * dt
            assert got[0] == pytest.approx(p, abs=1e-8 * scale)
            assert got[1] == pytest.approx(vel, abs=1e-8 * scale)
            assert got[2] == pytest.approx(acc, abs=1e-8)
            assert got[3] == 0.0


def test_outside_the_span_the_boundary_acceleration_continues():
    """Closed form of constant acceleration from each end: after the end and, backwards, before the start."""
    start, goal, v0, a0, vf, af = 0.5, 2.0, 0.3, -0.2, 0.4, 0.25
    traj = soft_motion(start, goal, jmax=2.0, amax=1.0, vmax=1.0, v0=v0, a0=a0, vf=vf, af=af)
    for origin, (p, vel, acc) in ((traj.duration, (goal, vf, af)), (0.0, (start, v0, a0))):
        dt = np.array([0.1, 1.0, 4.0]) * (1 if origin > 0 else -1)
        got = traj.at(origin + dt)
        np.testing.assert_allclose(got[0][:, 0], p + vel * dt + acc * dt**2 / 2, atol=1e-9)
        np.testing.assert_allclose(got[1][:, 0], vel + acc * dt, atol=1e-9)
        np.testing.assert_allclose(got[2][:, 0], acc, atol=1e-9)
        np.testing.assert_array_equal(got[3][:, 0], 0.0)


def test_a_profile_that_ends_at_rest_holds():
    traj = soft_motion([0.0, 1.0], [1.0, -2.0], jmax=1.0, amax=1.0, vmax=1.0, v0=[0.3, 0.0])
    p, v, a, j = traj.at(traj.duration + np.array([0.0, 1.0, 100.0]))
    np.testing.assert_allclose(p, [[1.0, -2.0]] * 3, atol=1e-9)
    np.testing.assert_allclose(v, 0.0, atol=1e-9)
    np.testing.assert_allclose(a, 0.0, atol=1e-9)


@pytest.mark.parametrize("synchronize", [True, False])
def test_samples_across_the_ends_are_consistent_by_finite_differences(synchronize):
    """Velocity is the derivative of position and acceleration of velocity, across the start and each end."""
    traj = soft_motion(
        [0.0, 0.5], [1.0, 2.5], jmax=2.0, amax=1.0, vmax=1.0, v0=[0.2, -0.3], a0=[0.4, 0.0], vf=[0.3, 0.6],
        af=[-0.5, 0.2], synchronize=synchronize,
    )  # fmt: skip
    for axis, end in enumerate(traj.durations):
        for edge in (0.0, end):
            t = edge + np.array([-0.2, -3 * STEP, 3 * STEP, 0.2])
            for k in range(2):
                fd = (traj.at(t + STEP)[k][:, axis] - traj.at(t - STEP)[k][:, axis]) / (2 * STEP)
                np.testing.assert_allclose(traj.at(t)[k + 1][:, axis], fd, atol=FD_TOL)


def test_stops_from_a_moving_state_are_all_found_and_time_optimal(rng):
    """Target at rest, moving start: the ACC0 quartic is then exactly biquadratic (q = 0) and rounding made
    Cardano's resolvent root m noise, so 2 q / sqrt(2 m) was noise too; 0.5 % of these stops were not found."""
    n = 4000
    j, a = 10 ** rng.uniform(-1, 2, n), 10 ** rng.uniform(-1, 1, n)
    v = 10 ** rng.uniform(-1, 1, n)
    v0 = rng.uniform(-1, 1, n) * v
    a0 = np.where(rng.random(n) < 0.5, 0.0, rng.uniform(-1, 1, n) * a)
    zero = np.zeros(n)
    keep = [rk.reachable(*x) for x in zip(v0, a0, zero, zero, j, v)]
    args = [x[keep] for x in (zero, v0, a0, rng.uniform(-5, 5, n), zero, zero, j, a, v)]
    _, _, batch = jerk_limited.time_optimal(*args)
    for i, problem in enumerate(zip(*(x.tolist() for x in args))):
        found, _, _, duration = one_axis.solve(*problem)
        expected = rk.duration(*problem)
        assert found and duration == pytest.approx(expected, rel=DURATION_RTOL), problem
        assert batch[i] == pytest.approx(expected, rel=DURATION_RTOL), problem


def test_quartic_roots_of_nearly_biquadratic_quartics(rng):
    """(y^2 - z1)(y^2 - z2) with y = x + b, z1 > 0 > z2, expanded in x: rounding leaves a tiny odd depressed
    term; the real roots are +-sqrt(z1) - b. (Before the resolvent's root near 0 was taken from q, about 30 %
    of these lost a root or were off.)"""
    n = 2000
    z1, z2, b = rng.uniform(0.1, 30, n), -rng.uniform(0.1, 30, n), rng.uniform(-3, 3, n)
    p, r = -(z1 + z2), z1 * z2
    coeffs = (np.ones(n), 4 * b, 6 * b * b + p, 4 * b**3 + 2 * p * b, b**4 + p * b * b + r)
    real = np.sort(np.stack([np.sqrt(z1) - b, -np.sqrt(z1) - b], axis=1), axis=1)
    for i in range(n):
        roots = sorted(x for x in one_axis.quartic_roots(*(float(c[i]) for c in coeffs), -100.0, 100.0)
                       if not np.isnan(x))  # fmt: skip
        np.testing.assert_allclose(roots, real[i], rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("length, time", [(1e-90, 1.0), (1e60, 1.0), (1.0, 1e-30), (1e3, 1e40), (1e-40, 1e-25)])
def test_planning_does_not_depend_on_the_units(rng, length, time):
    """The same problem in other units (positions x L, times x T): the same profile, scaled. The quartics'
    coefficients go as J^4, which under- or overflowed (1e-99 everywhere was a ZeroDivisionError)."""
    args = [x[:200] for x in problems(rng, 400)]
    scaled = [x * length / time**k for x, k in zip(args, (0, 1, 2, 0, 1, 2, 3, 2, 1))]
    seg, _, total = jerk_limited.time_optimal(*args)
    seg_s, _, total_s = jerk_limited.time_optimal(*scaled)
    np.testing.assert_allclose(total_s, total * time, rtol=SAME_RTOL)
    assert np.max(np.abs(seg_s - seg * time) / (1 + total[:, None])) <= SAME_ATOL * time
    for problem, other in zip(zip(*(x.tolist() for x in args)), zip(*(x.tolist() for x in scaled))):
        ok, t, sign, duration = one_axis.solve(*problem)
        ok_s, t_s, sign_s, duration_s = one_axis.solve(*other)
        assert ok and ok_s and sign == sign_s
        assert duration_s == pytest.approx(duration * time, rel=SAME_RTOL)
        np.testing.assert_allclose(t_s, np.array(t) * time, rtol=0, atol=SAME_ATOL * (1 + duration) * time)
    # three synchronised axes with boundary states: the cruise search
    few = [x[:3] for x in scaled]
    traj = soft_motion(few[0], few[3], jmax=few[6], amax=few[7], vmax=few[8], v0=few[1], a0=few[2], vf=few[4],
                       af=few[5])  # fmt: skip
    assert traj.duration == pytest.approx(max(total[:3]) * time, rel=SAME_RTOL)
    p, v, a, _ = traj.at(traj.duration)
    np.testing.assert_allclose(p, few[3], rtol=1e-9, atol=1e-9 * length)  # at(one time): one value per axis
    np.testing.assert_allclose(v, few[4], rtol=0, atol=1e-9 * length / time * (1 + np.max(np.abs(args[1]))))
