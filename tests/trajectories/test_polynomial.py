"""Eq. (18)/(19) and the lower orders: boundary conditions, the out-of-span rule, errors."""

from __future__ import annotations

import numpy as np
import pytest

from mobman import TrajectoryError, poly3, poly5, poly7

TOL = 1e-9
FD_TOL = 1e-6  # central differences with h = 1e-5 s on motions of O(1)


@pytest.mark.parametrize("t0, tf", [(0.0, 3.5), (-2.0, 0.3), (1000.0, 1003.5), (0.0, 1e-3), (5.0, 500.0)])
def test_poly7_meets_its_eight_boundary_conditions(t0, tf, rng):
    start = tuple(rng.uniform(-1, 1, 3) for _ in range(4))
    goal = tuple(rng.uniform(-1, 1, 3) for _ in range(4))
    traj = poly7(t0, tf, start, goal)
    # Rounding is relative to the size of the polynomial's terms: the k-th derivative's natural
    # scale is max |c| / T^k in normalised time (the fixed 8x8 system is well conditioned).
    size = np.max(np.abs(traj.coefficients))
    for k, (got, want) in enumerate(zip(traj.at(t0), start)):
        np.testing.assert_allclose(got, want, atol=TOL * max(1.0, size) / (tf - t0) ** k, rtol=0)
    for k, (got, want) in enumerate(zip(traj.at(tf), goal)):
        np.testing.assert_allclose(got, want, atol=TOL * max(1.0, size) / (tf - t0) ** k, rtol=0)
    assert traj.duration == pytest.approx(tf - t0)


def test_poly7_paper_case_is_the_raw_vandermonde_solution():
    """Eq. (19) as printed, solved in raw time (fine for t0 = 0, tf = 3.5), gives the same polynomial."""
    t0, tf = 0.0, 3.5
    rows = []
    for t in (t0, tf):
        for d in range(4):
            rows.append([0.0 if k < d else np.prod(range(k - d + 1, k + 1)) * t ** (k - d) for k in range(8)])
    c = np.linalg.solve(np.array(rows), [0, 0, 0, 0.5, 0.5, 0, 0, 0.5])
    traj = poly7(t0, tf, (0.0, 0.0, 0.0, 0.5), (0.5, 0.0, 0.0, 0.5))
    t = np.linspace(t0, tf, 50)
    np.testing.assert_allclose(traj.at(t)[0][:, 0], np.polynomial.polynomial.polyval(t, c), atol=1e-12)
    np.testing.assert_allclose(
        traj.at(t)[3][:, 0], np.polynomial.polynomial.polyval(t, np.polynomial.polynomial.polyder(c, 3)), atol=1e-10
    )


def test_derivatives_are_consistent_with_finite_differences(rng):
    traj = poly7(0.5, 2.5, (0.1, 0.2, -0.3, 0.4), (1.0, -0.2, 0.1, 0.0))
    t = np.linspace(0.6, 2.4, 20)
    h = 1e-5
    for k in range(3):
        fd = (traj.at(t + h)[k] - traj.at(t - h)[k]) / (2 * h)
        np.testing.assert_allclose(traj.at(t)[k + 1], fd, atol=1e-6)


def test_lower_orders_meet_their_conditions():
    p5 = poly5(1.0, 2.0, (0.0, 1.0, 2.0), (1.0, -1.0, 0.5))
    for got, want in zip(p5.at(1.0)[:3], (0.0, 1.0, 2.0)):
        assert got[0] == pytest.approx(want, abs=TOL)
    for got, want in zip(p5.at(2.0)[:3], (1.0, -1.0, 0.5)):
        assert got[0] == pytest.approx(want, abs=TOL)
    p3 = poly3(0.0, 2.0, (0.0, 0.0), (1.0, 0.0))
    # The classic cubic: 3 s^2 - 2 s^3.
    assert p3.at(1.0)[0][0] == pytest.approx(0.5)
    assert p3.at(1.0)[1][0] == pytest.approx(0.75)
    assert p5.order == 5 and p3.order == 3


def test_outside_the_interval_holds_the_end_states():
    traj = poly7(1.0, 2.0, (0.0, 0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0))
    p, v, a, j = traj.at(np.array([-5.0, 0.999, 2.001, 10.0]))
    np.testing.assert_allclose(p[:, 0], [0.0, 0.0, 1.0, 1.0], atol=1e-15)
    np.testing.assert_allclose(v[:, 0], 0.0, atol=1e-12)


def test_outside_the_interval_the_boundary_acceleration_continues():
    """After tf: p = pf + vf dt + af dt^2/2, v = vf + af dt, a = af, no jerk; before t0 the same backwards."""
    start, goal = (0.2, -0.4, 0.3, 0.1), (1.0, 0.3, -0.5, 0.2)
    traj = poly7(1.0, 2.5, start, goal)
    for edge, (p0, v0, a0, _) in ((2.5, goal), (1.0, start)):
        dt = np.array([0.0, 0.01, 0.7, 3.0]) * (1 if edge == 2.5 else -1)
        p, v, a, j = traj.at(edge + dt)
        np.testing.assert_allclose(p[:, 0], p0 + v0 * dt + a0 * dt**2 / 2, atol=TOL)
        np.testing.assert_allclose(v[:, 0], v0 + a0 * dt, atol=TOL)
        np.testing.assert_allclose(a[:, 0], a0, atol=TOL)
        np.testing.assert_allclose(j[1:, 0], 0.0, atol=0)


def test_samples_across_the_ends_are_consistent_by_finite_differences():
    """Velocity is the derivative of position, and acceleration of velocity, on both sides of t0 and tf."""
    traj = poly5(0.0, 2.0, (0.0, 0.5, -0.2), (1.5, 0.4, 0.3))
    h = 1e-5
    for edge in (0.0, 2.0):
        t = edge + np.array([-0.3, -0.05, -2 * h, 2 * h, 0.05, 0.3])
        for k in range(2):
            fd = (traj.at(t + h)[k] - traj.at(t - h)[k]) / (2 * h)
            np.testing.assert_allclose(traj.at(t)[k + 1], fd, atol=FD_TOL)


def test_shapes():
    traj = poly7(0.0, 1.0, ([0.0, 1.0], 0, 0, 0), (1.0, 0, 0, 0))
    assert traj.at(0.5)[0].shape == (2,)
    assert traj.at(np.linspace(0, 1, 7))[0].shape == (7, 2)


def test_bad_input_is_named():
    with pytest.raises(TrajectoryError, match="tf must be after t0, got t0=1.0 s, tf=1.0 s"):
        poly7(1.0, 1.0, (0, 0, 0, 0), (1, 0, 0, 0))
    with pytest.raises(TrajectoryError, match="tf must be a finite number, got nan"):
        poly7(0.0, float("nan"), (0, 0, 0, 0), (1, 0, 0, 0))
    with pytest.raises(TrajectoryError, match="start must give 4 values"):
        poly7(0.0, 1.0, (0, 0, 0), (1, 0, 0, 0))
    with pytest.raises(TrajectoryError, match="goal holds NaN"):
        poly7(0.0, 1.0, (0, 0, 0, 0), (np.nan, 0, 0, 0))
    with pytest.raises(TrajectoryError, match="start has 2 axes but goal has 3"):
        poly7(0.0, 1.0, ([0, 0], 0, 0, 0), ([1, 1, 1], 0, 0, 0))
    with pytest.raises(TrajectoryError, match="finite"):
        poly7(0.0, 1.0, (0, 0, 0, 0), (1, 0, 0, 0)).at(np.nan)
