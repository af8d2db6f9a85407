"""The result files' rate check (positions against the integrals of their rates) on exact samples of a motion
whose acceleration jumps between samples, as a time-optimal law's does: accepted, and an edit still found."""

from __future__ import annotations

import numpy as np

from mobman.files.results import rate_drift

H = 0.02
"""[s] The sample step (mobman retime writes at the scenario's, 0.02 s in the examples)."""
SWITCHES = (0.3 * H, 2.5 * H, 4.7 * H)
"""[s] The acceleration is 0, then +A, then -A, then 0 again: each switch inside a step."""
A = 100.0
"""[rad/s^2] The acceleration's magnitude."""


def bang_bang(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exact x, x_dot, x_ddot of the rest-to-rest motion of :data:`SWITCHES` (closed form, piece by piece)."""
    t0, t1, t2 = SWITCHES
    a = np.where(t < t0, 0.0, np.where(t < t1, A, np.where(t < t2, -A, 0.0)))
    up = np.clip(t - t0, 0.0, t1 - t0)
    down = np.clip(t - t1, 0.0, t2 - t1)
    v = A * up - A * down
    x = A * up**2 / 2 + A * (t1 - t0) * down - A * down**2 / 2
    return x, v, a


def test_exact_samples_of_an_acceleration_that_jumps_between_them_are_accepted():
    """The corrected trapezoid (exact for motions quartic between samples) errs by 2.5e-3 rad here, 13 times the
    1e-3 of the range it allowed alone: such a file was refused. It now allows its own error, h^2 D / 8 per step
    (mobman.files.results.RULE_ERROR)."""
    t = np.arange(21) * H
    x, v, a = bang_bang(t)
    assert abs(v[-1]) < 1e-12 and np.ptp(x) > 0.19  # rest to rest, 0.1936 rad
    drift, allowed, _ = rate_drift({"t": t, "q": x, "q_dot": v, "q_ddot": a}, "q")  # type: ignore[misc]
    assert drift <= allowed


def test_a_position_edited_beyond_the_rules_error_is_still_found():
    """The rule's allowance is as large as the file's acceleration jumps make it (here 15 % of the range: the
    motion lasts a few steps), and only there: a smooth motion keeps about 1e-3 of its range (2.5e-3 on these
    20 samples of a quintic, whose acceleration bends)."""
    t = np.arange(21) * H
    x, v, a = bang_bang(t)
    columns = {"t": t, "q": x, "q_dot": v, "q_ddot": a}
    edited = x.copy()
    edited[12:] += 0.5 * np.ptp(x)  # half the range from row 13 on (the motion is at rest there)
    found = rate_drift({**columns, "q": edited}, "q")
    assert found is not None and found[0] > found[1] and found[2] >= 12
    swapped = rate_drift({"t": t, "q": v, "q_dot": x, "q_ddot": a}, "q")  # position and rate swapped
    assert swapped is not None and swapped[0] > swapped[1]
    u = t / t[-1]  # a smooth rest-to-rest quintic over the same samples, 0.2 rad
    smooth = {"t": t, "q": 0.2 * (10 * u**3 - 15 * u**4 + 6 * u**5),
              "q_dot": 0.2 * (30 * u**2 - 60 * u**3 + 30 * u**4) / t[-1],
              "q_ddot": 0.2 * (60 * u - 180 * u**2 + 120 * u**3) / t[-1] ** 2}  # fmt: skip
    drift, allowed, _ = rate_drift(smooth, "q")  # type: ignore[misc]
    assert drift < 1e-5 and allowed < 3 * (1e-3 * 0.2 + 1e-6)
    bumped = smooth["q"].copy()
    bumped[10:] += 0.005 * 0.2  # 0.5 % of its range
    found = rate_drift({**smooth, "q": bumped}, "q")
    assert found is not None and found[0] > found[1]
