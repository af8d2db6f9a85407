"""A jerk-limited profile of one axis taking a prescribed duration (time synchronisation).

For a duration T longer than the time-optimal one, a profile that
accelerates to a velocity vp, cruises at it and brakes is searched by
bracketing vp on a grid over [-V, V]; failing that, the jerk bound is
lowered by bisection until the time-optimal duration equals T. Everything
runs on Python floats (:mod:`mobman.trajectories.one_axis` for the
time-optimal solves), so that synchronising a few axes costs milliseconds.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from mobman.trajectories import one_axis
from mobman.trajectories.jerk_limited import LIMIT_RTOL, PATTERN, _half_to_cruise, _peak_speed, _reaches, integrate

Arr = NDArray[np.float64]
GRID = 257  # velocities vp tried over [-V, V] before bracketing


def _velocity_half(v: float, a: float, target: float, j: float, amax: float) -> tuple[list[float], list[float]]:
    """Shortest (jerk, 0, -jerk) segments from (v, a) to (target, 0): durations and jerks."""
    v_stop = v + a * abs(a) / (2 * j)  # velocity if the acceleration is brought straight to zero
    s = 1.0 if target >= v_stop else -1.0
    t1, t2, t3 = one_axis._half_to_cruise(s * (target - v), s * a, j, amax)
    return [t1, t2, t3], [s * j, 0.0, -s * j]


def _valid(t: Arr, jk: Arr, p0, v0, a0, pf, vf, af, amax, vmax) -> bool:
    """Does the profile reach (pf, vf, af) and keep within the acceleration and velocity bounds?"""
    p, v, a = integrate(t, jk, 0.0, v0, a0)
    total = float(t.sum())
    acc = a0 + np.cumsum(jk * t)
    reaches = _reaches(p, v, a, pf - p0, v0, a0, vf, af, float(np.max(np.abs(jk))), total)
    return bool(
        reaches
        and np.all(np.abs(acc) <= amax * (1 + LIMIT_RTOL))
        and _peak_speed(t, jk, np.asarray(v0), np.asarray(a0)) <= vmax * (1 + LIMIT_RTOL)
    )


def _grid_errors(vp: Arr, p0, v0, a0, pf, vf, af, j, amax, duration) -> Arr:
    """Position error at the end of the cruise profile of each velocity in ``vp``; NaN where infeasible.

    ``build`` and ``error`` of :func:`_cruise_profile`, vectorised over the grid (same operations).
    """
    halves = []
    for v, a in ((v0, a0), (vf, -af)):
        s = np.where(vp >= v + a * abs(a) / (2 * j), 1.0, -1.0)
        with np.errstate(invalid="ignore"):
            halves.append((s, _half_to_cruise(s * (vp - v), s * a, j, amax)))
    (s_a, (t1, t2, t3)), (s_b, (u1, u2, u3)) = halves
    cruise = duration - (t1 + t2 + t3) - (u3 + u2 + u1)
    t = [t1, t2, t3, cruise, u3, u2, u1]
    jk = [s_a * j, 0.0, -s_a * j, 0.0, -s_b * j, 0.0, s_b * j]
    p, _, _ = integrate(t, jk, p0, v0, a0)
    feasible = np.all(np.isfinite(np.stack(t)), axis=0) & (cruise >= 0)
    return np.where(feasible, p - pf, np.nan)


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
    if not (vp <= v * (1 + LIMIT_RTOL) and cruise >= -1e-12 * max(duration, 1.0)):
        return None
    return [ramp, plateau, ramp, max(cruise, 0.0), ramp, plateau, ramp], jerks


def _no_plateau_ramp(dist: float, j: float, duration: float) -> float:
    """The root s in [0, duration/4] of 2 J s^3 - J duration s^2 + dist (NaN if dist > J duration^3/32)."""
    hi = duration / 4.0
    if dist > j * hi * hi * (duration - 2.0 * hi) * (1 + 1e-12):
        return math.nan
    lo = 0.0
    s = min(math.sqrt(dist / (j * duration)), hi)  # the root when s << duration
    for _ in range(100):  # safeguarded Newton: g grows on [lo, hi]
        g = j * s * s * (duration - 2.0 * s) - dist
        if g > 0:
            hi = s
        else:
            lo = s
        dg = 2.0 * j * s * (duration - 3.0 * s)
        step = s - g / dg if dg > 0 else math.nan
        nxt = step if lo < step < hi else 0.5 * (lo + hi)
        if abs(nxt - s) <= 1e-15 * s:
            return nxt
        s = nxt
    return s


def _cruise_profile(p0, v0, a0, pf, vf, af, j, amax, vmax, duration) -> tuple[Arr, Arr] | None:
    """Accelerate to vp, cruise, brake to (vf, af), taking exactly ``duration``; None if none is found."""

    def build(vp: float) -> tuple[list[float], list[float]]:
        t_a, j_a = _velocity_half(v0, a0, vp, j, amax)
        # Second half, reversed in time: from (vf, -af) to (vp, 0) with the same construction.
        t_b, j_b = _velocity_half(vf, -af, vp, j, amax)
        t_b, j_b = t_b[::-1], j_b[::-1]  # time reversal keeps the jerk's sign
        cruise = duration - sum(t_a) - sum(t_b)
        return t_a + [cruise] + t_b, j_a + [0.0] + j_b

    def error(vp: float) -> float:
        t, jk = build(vp)
        p, _, _ = integrate(t, jk, p0, v0, a0)
        return p - pf

    grid = np.linspace(-vmax, vmax, GRID)
    values = _grid_errors(grid, p0, v0, a0, pf, vf, af, j, amax, duration).tolist()
    grid = grid.tolist()
    for k in range(len(grid) - 1):
        fa, fb = values[k], values[k + 1]
        if not (math.isfinite(fa) and math.isfinite(fb)):
            continue
        if fa == 0.0 or fa * fb < 0:
            vp = grid[k] if fa == 0.0 else _brentq()(error, grid[k], grid[k + 1], xtol=1e-15, rtol=1e-15)
            t, jk = (np.array(x) for x in build(vp))
            if np.all(t >= -1e-12) and _valid(np.maximum(t, 0.0), jk, p0, v0, a0, pf, vf, af, amax, vmax):
                return np.maximum(t, 0.0), jk
    return None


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
        found = one_axis.time_optimal(p0, v0, a0, pf, vf, af, jerk, amax, vmax)
        if found is None:
            return np.full(7, np.nan), jerk * PATTERN, math.inf
        return np.array(found[0]), (found[1] * jerk) * PATTERN, found[2]

    if duration - optimal <= 1e-12 * max(duration, 1.0):
        t, jk, _ = solve(jmax)
        return t, jk
    if v0 == 0.0 and a0 == 0.0 and vf == 0.0 and af == 0.0:
        rest = rest_to_rest_in(pf - p0, jmax, amax, vmax, duration)
        if rest is not None:
            return np.array(rest[0]), np.array(rest[1])
    found = _cruise_profile(p0, v0, a0, pf, vf, af, jmax, amax, vmax, duration)
    if found is not None:
        return found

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
    if not abs(total - duration) <= 1e-9 * max(duration, 1.0):
        return None
    return t, jk


def _brentq():  # type: ignore[no-untyped-def]
    """scipy's brentq, imported when a duration is prescribed (``mobman plan`` starts without SciPy)."""
    from scipy.optimize import brentq

    return brentq
