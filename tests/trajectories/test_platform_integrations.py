"""A platform motion's integration is done once per process for the same inputs (a sweep's cases share theirs):
the same samples to the bit as a fresh integration, and another input integrates afresh."""

from __future__ import annotations

import numpy as np

import mobman.trajectories.platform as platform
from mobman.trajectories.platform import HeadingFromConstraint, Unicycle


def _counting(monkeypatch) -> list[str]:
    calls: list[str] = []
    solve = platform._solve

    def counted(rate, span, y0, what):  # noqa: ANN001, ANN202 - the integrator's own signature
        calls.append(what)
        return solve(rate, span, y0, what)

    quadrature = platform._Quadrature

    def counted_quadrature(rate, span, y0, turn, what):  # noqa: ANN001, ANN202 - the quadrature's own signature
        calls.append(what)
        return quadrature(rate, span, y0, turn, what)

    monkeypatch.setattr(platform, "_solve", counted)
    monkeypatch.setattr(platform, "_Quadrature", counted_quadrature)
    monkeypatch.setattr(platform, "_SOLUTIONS", {})
    return calls


def test_the_same_motion_is_integrated_once_with_the_same_samples(monkeypatch):
    calls = _counting(monkeypatch)
    t = np.linspace(0.0, 3.5, 71)
    motions = [HeadingFromConstraint([0.0, 0.1], [0.0, 0.1], 0.2, (0.0, 3.5), 0.0) for _ in range(3)]
    motions += [Unicycle([0.0, 0.25, -0.03], [0.0, 0.15], 0.1, (0.0, 4.0)) for _ in range(3)]
    assert calls == ["heading", "unicycle"]
    first = [m.at(t) for m in (motions[0], motions[3])]
    monkeypatch.setattr(platform, "_SOLUTIONS", {})  # a fresh integration of each
    fresh = [HeadingFromConstraint([0.0, 0.1], [0.0, 0.1], 0.2, (0.0, 3.5), 0.0).at(t),
             Unicycle([0.0, 0.25, -0.03], [0.0, 0.15], 0.1, (0.0, 4.0)).at(t)]  # fmt: skip
    for ours, theirs in zip([*first, *(m.at(t) for m in (motions[2], motions[5]))], [*fresh, *fresh]):
        for a, b in zip(ours, theirs):
            np.testing.assert_array_equal(a, b)
    # Eq. (1) holds on the shared solution: phi_dot = (y_dot cos phi - x_dot sin phi) / l_G, against the
    # heading's own finite differences (the integrated phi, not the formula)
    pose, vel, _ = motions[1].at(t)
    mid = 0.5 * (pose[1:, 2] + pose[:-1, 2])
    rate = (0.1 * np.cos(mid) - 0.1 * np.sin(mid)) / 0.2
    np.testing.assert_allclose(np.diff(pose[:, 2]) / np.diff(t), rate, rtol=1e-3)


def test_other_inputs_integrate_afresh(monkeypatch):
    calls = _counting(monkeypatch)
    HeadingFromConstraint([0.0, 0.1], [0.0, 0.1], 0.2, (0.0, 3.5), 0.0)
    HeadingFromConstraint([0.0, 0.1], [0.0, 0.1], 0.2, (0.0, 3.5), 0.1)  # phi0
    HeadingFromConstraint([0.0, 0.1], [0.0, 0.1], 0.3, (0.0, 3.5), 0.0)  # l_G
    HeadingFromConstraint([0.0, 0.1], [0.0, 0.1, 0.0], 0.2, (0.0, 3.5), 0.0)  # another coefficient list
    HeadingFromConstraint([0.0, 0.1], [0.0, 0.1], 0.2, (0.0, 3.0), 0.0)  # span
    Unicycle([0.0, 0.25], [0.0, 0.15], 0.1, (0.0, 4.0), (0.0, 0.0, -0.0))  # -0.0 is not 0.0: its own
    Unicycle([0.0, 0.25], [0.0, 0.15], 0.1, (0.0, 4.0), (0.0, 0.0, 0.0))
    assert len(calls) == 7
    monkeypatch.setattr(platform, "SOLUTIONS_KEPT", 2)
    for phi0 in (0.2, 0.3, 0.4):
        HeadingFromConstraint([0.0, 0.1], [0.0, 0.1], 0.2, (0.0, 3.5), phi0)
    assert len(platform._SOLUTIONS) == 7 and len(calls) == 10  # bounded: the oldest go


def test_the_unicycle_against_closed_forms_and_an_independent_quadrature():
    """A circle (constant u, w) with F ahead of the axle in closed form; a clothoid-like motion (u and w
    polynomials) against SciPy's adaptive quad, point by point; a motion too fast to integrate refused."""
    import pytest
    from scipy.integrate import quad

    from mobman.errors import TrajectoryError

    t = np.linspace(0.0, 4.0, 401)
    u, w, l_g = 0.5, 2.0, 0.3
    pose, _, _ = Unicycle([u], [w], l_g, (0.0, 4.0), (0.1, -0.2, 0.4)).at(t)
    phi = 0.4 + w * t  # F = G + l_G e(phi), G on the circle of radius u / w
    g = np.stack([u / w * (np.sin(phi) - np.sin(0.4)), -u / w * (np.cos(phi) - np.cos(0.4))], -1)
    f = g + l_g * np.stack([np.cos(phi) - np.cos(0.4), np.sin(phi) - np.sin(0.4)], -1) + [0.1, -0.2]
    np.testing.assert_allclose(pose[:, :2], f, atol=1e-14, rtol=0)
    speed, turn = [0.2, 0.5, -0.1], [0.3, 0.8, -0.25]
    motion = Unicycle(speed, turn, 0.15, (0.0, 4.0))
    heading = np.polynomial.Polynomial(turn).integ()
    us, ws = np.polynomial.Polynomial(speed), np.polynomial.Polynomial(turn)

    def x_rate(s: float) -> float:
        return us(s) * np.cos(heading(s)) - 0.15 * ws(s) * np.sin(heading(s))

    def y_rate(s: float) -> float:
        return us(s) * np.sin(heading(s)) + 0.15 * ws(s) * np.cos(heading(s))

    for ti in (0.37, 1.0, 2.71, 4.0):
        x, y = (quad(r, 0.0, ti, epsabs=1e-15, epsrel=1e-15)[0] for r in (x_rate, y_rate))
        np.testing.assert_allclose(motion.at([ti])[0][0, :2], [x, y], atol=1e-13, rtol=0)
    with pytest.raises(TrajectoryError, match=r"unicycle integration gave up: its heading turns by .* rad"):
        Unicycle([1.0], [1e5], 0.0, (0.0, 1000.0))
