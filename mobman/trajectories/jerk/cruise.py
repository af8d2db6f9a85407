"""A profile of one axis that cruises and takes a prescribed duration, on Python floats (compiled by numba).

Time synchronisation slows an axis to the slowest axis's duration T: it
accelerates from (v0, a0) to a cruise velocity vp with jerks (s J, 0, -s J),
cruises, and brakes to (vf, af) the same way reversed in time; each half is
the shortest one (:func:`mobman.trajectories.jerk.one_axis._half_to_cruise`) and
the cruise takes what is left of T. The position reached is a continuous
function of vp: it is sampled on a grid over [-V, V], and the first bracketed
root whose profile keeps within the limits and reaches the target wins
(Illinois steps, a regula falsi that halves the stale end's value, to 1e-15).

Written in the subset of Python numba compiles, like
:mod:`mobman.trajectories.jerk.one_axis` (:mod:`mobman.trajectories.jerk.compiled`
compiles both); :func:`mobman.trajectories.jerk.fixed_duration.fixed_duration`
calls it and lowers the jerk when it finds nothing.
"""

from __future__ import annotations

import math

from mobman.trajectories.jerk.kernel import kernel
from mobman.trajectories.jerk.one_axis import LIMIT_RTOL, NAN, ZERO7, _half_to_cruise, _jerk, _reaches, units

GRID = 257  # velocities vp tried over [-V, V] before bracketing
ROOT_XTOL = 1e-15  # [unit/s] the bracket's width at which the root is taken, relative to 1 + |vp|
ROOT_STEPS = 200  # Illinois steps at most (each at least halves the bracket's worse side)


@kernel
def _half(v: float, a: float, target: float, j: float, amax: float) -> tuple[float, float, float, float]:
    """Shortest (s J, 0, -s J) segments from (v, a) to (target, 0): s and the three durations [s]."""
    v_stop = v + a * abs(a) / (2 * j)  # velocity if the acceleration is brought straight to zero
    s = 1.0 if target >= v_stop else -1.0
    t1, t2, t3 = _half_to_cruise(s * (target - v), s * a, j, amax)
    return s, t1, t2, t3


@kernel
def _profile(vp, v0, a0, vf, af, j, amax, duration) -> tuple[tuple, tuple]:
    """Segment durations and jerks of the profile cruising at ``vp`` (its cruise may be negative)."""
    sa, t1, t2, t3 = _half(v0, a0, vp, j, amax)
    sb, u1, u2, u3 = _half(vf, -af, vp, j, amax)  # the second half reversed in time: the jerks keep their sign
    cruise = duration - (t1 + t2 + t3) - (u3 + u2 + u1)
    return (t1, t2, t3, cruise, u3, u2, u1), (sa * j, 0.0, -sa * j, 0.0, -sb * j, 0.0, sb * j)


@kernel
def _end(t: tuple, jk: tuple, p0: float, v0: float, a0: float) -> tuple[float, float, float]:
    p, v, a = p0, v0, a0
    for k in range(7):
        p, v, a = _jerk(p, v, a, t[k], jk[k])
    return p, v, a


@kernel
def _error(vp, p0, v0, a0, pf, vf, af, j, amax, duration) -> float:
    """Position error at the end of the profile cruising at ``vp`` [unit]; NaN where it has no cruise."""
    t, jk = _profile(vp, v0, a0, vf, af, j, amax, duration)
    for k in range(7):
        if not math.isfinite(t[k]):
            return NAN
    if not t[3] >= 0:
        return NAN
    return _end(t, jk, p0, v0, a0)[0] - pf


@kernel
def _root(lo, hi, f_lo, f_hi, p0, v0, a0, pf, vf, af, j, amax, duration) -> float:
    """The root of :func:`_error` in [lo, hi] (f_lo f_hi < 0) by Illinois steps, bisecting where it is NaN."""
    a, b, fa, fb = lo, hi, f_lo, f_hi
    for _ in range(ROOT_STEPS):
        c = b - fb * (b - a) / (fb - fa)
        if not (min(a, b) < c < max(a, b)):
            c = 0.5 * (a + b)
        fc = _error(c, p0, v0, a0, pf, vf, af, j, amax, duration)
        if not math.isfinite(fc):
            c = 0.5 * (a + b)
            fc = _error(c, p0, v0, a0, pf, vf, af, j, amax, duration)
            if not math.isfinite(fc):
                return NAN
        if fc == 0.0:
            return c
        if fc * fb < 0:
            a, fa = b, fb
        else:
            fa = fa / 2  # Illinois: the end kept twice has its value halved
        b, fb = c, fc
        if abs(b - a) <= ROOT_XTOL * (1 + abs(b)):
            return b
    return b


@kernel
def _valid(t, jk, p0, v0, a0, pf, vf, af, j, amax, vmax) -> bool:
    """Does the profile reach (pf, vf, af), with |acceleration| <= A at its knots and |velocity| <= V?"""
    p, v, a = 0.0, v0, a0  # from 0, to pf - p0
    peak = abs(v)
    total = 0.0
    for k in range(7):
        h, jerk = t[k], jk[k]
        total = total + h
        if jerk != 0.0:
            hz = -a / jerk
            if 0 < hz < h:
                peak = max(peak, abs(v + a * hz + jerk * hz * hz / 2))
        p, v, a = _jerk(p, v, a, h, jerk)
        peak = max(peak, abs(v))
        if not abs(a) <= amax * (1 + LIMIT_RTOL):
            return False
    return _reaches(p, v, a, pf - p0, v0, a0, vf, af, j, total) and peak <= vmax * (1 + LIMIT_RTOL)


@kernel
def cruise_profile(p0, v0, a0, pf, vf, af, j, amax, vmax, duration) -> tuple[bool, tuple, tuple]:
    """Accelerate to vp, cruise, brake to (vf, af), taking exactly ``duration`` [s]:
    (found, segment durations [s], segment jerks), the lowest such vp on the grid's brackets; searched in
    the units of :func:`mobman.trajectories.jerk.one_axis.units` (powers of two, exact)."""
    et, el = units(j, amax)
    found, t, jk = _cruise_unit(
        math.ldexp(p0, -el), math.ldexp(v0, et - el), math.ldexp(a0, 2 * et - el), math.ldexp(pf, -el),
        math.ldexp(vf, et - el), math.ldexp(af, 2 * et - el), math.ldexp(j, 3 * et - el),
        math.ldexp(amax, 2 * et - el), math.ldexp(vmax, et - el), math.ldexp(duration, -et),
    )  # fmt: skip
    k = el - 3 * et
    return found, (math.ldexp(t[0], et), math.ldexp(t[1], et), math.ldexp(t[2], et), math.ldexp(t[3], et),
                   math.ldexp(t[4], et), math.ldexp(t[5], et), math.ldexp(t[6], et)), (
        math.ldexp(jk[0], k), jk[1], math.ldexp(jk[2], k), jk[3], math.ldexp(jk[4], k), jk[5], math.ldexp(jk[6], k)
    )  # fmt: skip


@kernel
def _cruise_unit(p0, v0, a0, pf, vf, af, j, amax, vmax, duration) -> tuple[bool, tuple, tuple]:
    """:func:`cruise_profile` in units where the bounds are near 1."""
    step = 2 * vmax / (GRID - 1)
    v_prev = -vmax
    e_prev = _error(v_prev, p0, v0, a0, pf, vf, af, j, amax, duration)
    for k in range(1, GRID):
        vp = vmax if k == GRID - 1 else -vmax + k * step
        e = _error(vp, p0, v0, a0, pf, vf, af, j, amax, duration)
        if math.isfinite(e_prev) and math.isfinite(e) and (e_prev == 0.0 or e_prev * e < 0):
            if e_prev == 0.0:
                root = v_prev
            else:
                root = _root(v_prev, vp, e_prev, e, p0, v0, a0, pf, vf, af, j, amax, duration)
            if math.isfinite(root):
                t, jk = _profile(root, v0, a0, vf, af, j, amax, duration)
                if min(t) >= -1e-12:
                    t = (max(t[0], 0.0), max(t[1], 0.0), max(t[2], 0.0), max(t[3], 0.0), max(t[4], 0.0),
                         max(t[5], 0.0), max(t[6], 0.0))  # fmt: skip
                    if _valid(t, jk, p0, v0, a0, pf, vf, af, j, amax, vmax):
                        return True, t, jk
        v_prev, e_prev = vp, e
    return False, ZERO7, ZERO7

