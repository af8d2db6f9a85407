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

    monkeypatch.setattr(platform, "_solve", counted)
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
