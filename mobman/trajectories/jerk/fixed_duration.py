"""A jerk-limited profile of one axis taking a prescribed duration (time synchronisation).

For a duration T longer than the time-optimal one: from rest to rest, the
profile with the lowest cruise velocity in closed form; otherwise a profile
that accelerates to a velocity vp, cruises at it and brakes, searched by
bracketing vp (:mod:`mobman.trajectories.jerk.cruise`, by the planner in use:
:mod:`mobman.trajectories.jerk.planner`); failing that, the jerk bound is lowered
by bisection until the time-optimal duration equals T. Everything runs on
floats.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from mobman.trajectories.jerk import planner
from mobman.trajectories.jerk.jerk_limited import PATTERN
from mobman.trajectories.jerk.one_axis import LIMIT_RTOL

Arr = NDArray[np.float64]


def rest_to_rest_in(d: float, j: float, a: float, v: float, duration: float) -> tuple[list, list] | None:
    """Rest to rest over ``d`` [unit] taking exactly ``duration`` [s]: (segment durations, jerks), or None.

    The profile the cruise search finds, in closed form: accelerate to the lowest cruise velocity vp that
    arrives in time, cruise, brake. Its accelerating half lasts ta = vp/A + A/J with a plateau
    (vp >= A^2/J), else ta = 2 s with s = sqrt(vp/J), and |d| = vp (duration - ta):

    - with the plateau, vp^2/A - vp (duration - A/J) + |d| = 0, the smaller root;
    - without, 2 J s^3 - J duration s^2 + |d| = 0, the root in [0, duration/4] (the distance
      J s^2 (duration - 2 s) grows there, so there is one; Newton from the cusp-free side).

    None when no such profile keeps within the limits (the caller then searches).
    """
    dist, sign = abs(d), (1.0 if d >= 0 else -1.0)
    jerks = [sign * j, 0.0, -sign * j, 0.0, -sign * j, 0.0, sign * j]
    if dist == 0.0:
        return [0.0, 0.0, 0.0, duration, 0.0, 0.0, 0.0], jerks
    knee = a * a / j  # the lowest cruise velocity with a plateau
    b = duration - a / j
    disc = b * b - 4.0 * dist / a
    vp = 2.0 * dist / (b + math.sqrt(disc)) if b > 0 and disc >= 0 else math.nan
    if vp >= knee:
        ramp, plateau = a / j, vp / a - a / j
    else:
        s = _no_plateau_ramp(dist, j, duration)
        vp = j * s * s
        ramp, plateau = s, 0.0
        if not (s <= a / j * (1 + LIMIT_RTOL) and math.isfinite(s)):
            return None
    cruise = duration - 2.0 * (2.0 * ramp + plateau)
    if not (vp <= v * (1 + LIMIT_RTOL) and cruise >= -1e-12 * duration):
        return None
    return [ramp, plateau, ramp, max(cruise, 0.0), ramp, plateau, ramp], jerks


def _no_plateau_ramp(dist: float, j: float, duration: float) -> float:
    """The root s in [0, duration/4] of 2 J s^3 - J duration s^2 + dist (NaN if dist > J duration^3/32)."""
    hi = duration / 4.0
    if dist > j * hi * hi * (duration - 2.0 * hi) * (1 + 1e-12):
        return math.nan
    lo = 0.0
    s = min(math.sqrt(dist / (j * duration)), hi)  # the root when s << duration
    for _ in range(200):  # safeguarded Newton: g grows on [lo, hi]
        g = j * s * s * (duration - 2.0 * s) - dist
        if g == 0:
            return s
        if g > 0:
            hi = s
        else:
            lo = s
        dg = 2.0 * j * s * (duration - 3.0 * s)
        nxt = s - g / dg if dg > 0 else math.nan
        if not lo <= nxt <= hi:  # (False for NaN)
            nxt = 0.5 * (lo + hi)
        if abs(nxt - s) <= 1e-15 * s:  # also a step that no longer moves s
            return nxt
        s = nxt
    return s


def fixed_duration(
    p0: float,
    v0: float,
    a0: float,
    pf: float,
    vf: float,
    af: float,
    jmax: float,
    amax: float,
    vmax: float,
    duration: float,
    optimal: float,
) -> tuple[Arr, Arr] | None:
    """A profile taking exactly ``duration`` [s] (>= the time-optimal ``optimal``): (segment durations
    [s], segment jerks), or None.

    First a profile that cruises at some velocity vp (found by bracketing);
    failing that, the time-optimal profile for a jerk bound lowered (by
    bisection) until its duration is ``duration``.
    """
    p0, v0, a0, pf, vf, af, jmax, amax, vmax = (float(x) for x in (p0, v0, a0, pf, vf, af, jmax, amax, vmax))

    def solve(jerk: float) -> tuple[Arr, Arr, float]:
        found = planner.time_optimal(p0, v0, a0, pf, vf, af, jerk, amax, vmax)
        if found is None:
            return np.full(7, np.nan), jerk * PATTERN, math.inf
        return np.array(found[0]), (found[1] * jerk) * PATTERN, found[2]

    if duration - optimal <= 1e-12 * duration:
        t, jk, _ = solve(jmax)
        return t, jk
    if v0 == 0.0 and a0 == 0.0 and vf == 0.0 and af == 0.0:
        rest = rest_to_rest_in(pf - p0, jmax, amax, vmax, duration)
        if rest is not None:
            return np.array(rest[0]), np.array(rest[1])
    found = planner.active().cruise_profile(p0, v0, a0, pf, vf, af, jmax, amax, vmax, duration)
    if found[0]:
        return np.array(found[1]), np.array(found[2])

    def excess(scale: float) -> float:
        return solve(jmax * scale)[2] - duration  # inf where no profile exists

    lo = 1.0
    for _ in range(60):  # a jerk scale slow enough, with a profile
        lo /= 2.0
        e = excess(lo)
        if math.isfinite(e) and e >= 0:
            break
    else:
        return None
    scale = _brentq()(lambda s: min(excess(s), 1e300), lo, 1.0, xtol=1e-15, rtol=1e-15)
    t, jk, total = solve(jmax * scale)
    if not abs(total - duration) <= 1e-9 * duration:
        return None
    return t, jk


def _brentq():  # type: ignore[no-untyped-def]
    """scipy's brentq, imported when a duration is prescribed (``mobman plan`` starts without SciPy)."""
    from scipy.optimize import brentq

    return brentq
