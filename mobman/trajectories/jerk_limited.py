"""Time-optimal jerk-limited profiles for one axis, vectorised over many problems.

The problem: from (p0, v0, a0) to (pf, vf, af) with |jerk| <= J,
|acc| <= A, |vel| <= V, in minimum time. The time-optimal profile is a
7-segment profile (Eq. (15)-(17) of the paper) with jerks

    s J, 0, -s J, 0, -s J, 0, s J        (s = +1 or -1)

whose zero-jerk segments are the acceleration plateaus at s A and -s A and
the cruise at s V; any segment may be empty. For each direction s the
problem is mirrored to s = +1 and every family of active limits is solved:

- VEL: cruise at V, each half with or without its plateau (closed form);
- ACC0_ACC1: both plateaus, no cruise (a quadratic);
- ACC0, ACC1, NONE: one or no plateau, no cruise (quartics, from
  eliminating the plateau time or the first segment with the velocity
  equation; derived with sympy, and a test re-derives them).

Quartic roots come from the eigenvalues of stacked companion matrices and
are polished by Newton steps. Every candidate is then integrated exactly
and kept only if it reaches the target and stays within the limits; the
shortest one wins.

For a prescribed duration T (time synchronisation), a profile that
accelerates to a velocity vp, cruises at it and brakes is searched by
bracketing; failing that, the jerk bound is lowered by bisection until the
time-optimal duration equals T.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq

from mobman.trajectories import profile_polynomials as poly

PATTERN = np.array([1.0, 0.0, -1.0, 0.0, -1.0, 0.0, 1.0])
"""Jerk signs of the seven segments for direction s = +1."""
LIMIT_RTOL = 1e-9  # a candidate may exceed a limit by this fraction (rounding)
TARGET_RTOL = 1e-9  # a candidate must hit the target to this fraction of the natural scale

Arr = NDArray[np.float64]


def integrate(durations: Arr, jerks: Arr, p0: Arr | float, v0: Arr | float, a0: Arr | float) -> tuple[Arr, Arr, Arr]:
    """Exact end state (p, v, a) of segments with constant jerk; broadcasts over leading axes."""
    p, v, a = (np.asarray(x, dtype=float) for x in (p0, v0, a0))
    for k in range(durations.shape[-1]):
        h, j = durations[..., k], jerks[..., k]
        p = p + v * h + a * h * h / 2 + j * h * h * h / 6
        v = v + a * h + j * h * h / 2
        a = a + j * h
    return p, v, a


def _peak_speed(durations: Arr, jerks: Arr, v0: Arr, a0: Arr) -> Arr:
    """Largest |velocity| along the profile: at the knots and where the acceleration crosses zero."""
    v, a = v0, a0
    peak = np.abs(v)
    for k in range(durations.shape[-1]):
        h, j = durations[..., k], jerks[..., k]
        with np.errstate(divide="ignore", invalid="ignore"):
            hz = np.where(j != 0, -a / j, -1.0)
        inside = (hz > 0) & (hz < h)
        vz = v + a * hz + j * hz * hz / 2
        peak = np.maximum(peak, np.where(inside, np.abs(vz), 0.0))
        v = v + a * h + j * h * h / 2
        a = a + j * h
        peak = np.maximum(peak, np.abs(v))
    return peak


def _quartic_roots(c: Arr) -> Arr:
    """Real roots of c[...,0] x^4 + ... + c[...,4] (leading coefficient non-zero), NaN where complex."""
    lead = c[..., :1]
    monic = c[..., 1:] / lead
    n = c.shape[:-1]
    comp = np.zeros((*n, 4, 4))
    comp[..., 0, :] = -monic
    comp[..., 1, 0] = comp[..., 2, 1] = comp[..., 3, 2] = 1.0
    bad = ~np.all(np.isfinite(comp), axis=(-1, -2))
    comp[bad] = 0.0
    roots = np.linalg.eigvals(comp)
    scale = 1.0 + np.abs(roots)
    real = np.where(np.abs(roots.imag) <= 1e-6 * scale, roots.real, np.nan)
    real[bad] = np.nan
    # Newton polish on the original polynomial.
    d = c[..., None, :]
    for _ in range(3):
        f = (((d[..., 0] * real + d[..., 1]) * real + d[..., 2]) * real + d[..., 3]) * real + d[..., 4]
        df = ((4 * d[..., 0] * real + 3 * d[..., 1]) * real + 2 * d[..., 2]) * real + d[..., 3]
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(df != 0, f / df, 0.0)
        real = real - np.where(np.isfinite(step), step, 0.0)
    return real


def _quadratic_roots(a: Arr, b: Arr, c: Arr) -> Arr:
    disc = b * b - 4 * a * c
    disc = np.where((disc < 0) & (disc > -1e-12 * (b * b + np.abs(4 * a * c))), 0.0, disc)
    sq = np.sqrt(np.where(disc >= 0, disc, np.nan))
    return np.stack([(-b + sq) / (2 * a), (-b - sq) / (2 * a)], axis=-1)


def _half_to_cruise(dv: Arr, a_start: Arr, j: Arr, amax: Arr) -> tuple[Arr, Arr, Arr]:
    """(+J, plateau, -J) durations changing the velocity by dv >= 0 from a_start to acceleration 0."""
    with np.errstate(invalid="ignore"):
        peak = np.sqrt(j * dv + a_start * a_start / 2)
    plateau = np.zeros_like(peak)
    over = peak > amax
    peak = np.where(over, amax, peak)
    plateau = np.where(over, (dv - (2 * amax * amax - a_start * a_start) / (2 * j)) / amax, 0.0)
    return (peak - a_start) / j, plateau, peak / j


def _candidates(pd: Arr, v0: Arr, a0: Arr, vf: Arr, af: Arr, j: Arr, amax: Arr, vmax: Arr) -> Arr:
    """Candidate durations (N, C, 7) for direction s = +1; NaN marks a candidate that does not exist."""
    out = []
    # VEL: cruise at +V.
    t1, t2, t3 = _half_to_cruise(vmax - v0, a0, j, amax)
    # The braking half, reversed in time, is the same construction from (vf, -af) (time reversal
    # flips the acceleration and keeps the jerk): its segments are t7, t6, t5 in forward order.
    t7, t6, t5 = _half_to_cruise(vmax - vf, -af, j, amax)
    zero = np.zeros_like(pd)
    base = np.stack([t1, t2, t3, zero, t5, t6, t7], -1)
    p_end, _, _ = integrate(base, j[..., None] * PATTERN, zero, v0, a0)
    cruise = (pd - p_end) / vmax
    out.append(np.stack([t1, t2, t3, cruise, t5, t6, t7], -1)[:, None, :])

    col = (pd[:, None], v0[:, None], a0[:, None], vf[:, None], af[:, None], j[:, None])  # (N, 1) each
    a_col = amax[:, None]
    zc = np.zeros((len(pd), 4))

    def first_to(a_peak: Arr) -> Arr:  # duration of the first segment, from a0 to a_peak
        return (a_peak - col[2]) / col[5] + zc[:, :1]

    # ACC0_ACC1: both plateaus, the middle segment from +A to -A.
    c = poly.acc0_acc1_quadratic(pd, v0, a0, vf, af, j, amax)
    w1 = _quadratic_roots(c[:, 0], c[:, 1], c[:, 2])
    w2 = poly.acc0_acc1_second_plateau(w1, *col[1:], a_col)
    zq = np.zeros_like(w1)
    out.append(
        np.stack([first_to(a_col) + zq, w1, 2 * a_col / col[5] + zq, zq, zq, w2, (col[4] + a_col) / col[5] + zq], -1)
    )
    # NONE: no limit reached.
    y = _quartic_roots(poly.none_quartic(pd, v0, a0, vf, af, j))
    with np.errstate(divide="ignore", invalid="ignore"):
        x = poly.none_first_segment(y, *col[1:])
    out.append(np.stack([x, zc, y, zc, zc, zc, (col[4] - col[2]) / col[5] - x + y], -1))
    # The NONE family's y = 0 limit: a single +J segment.
    out.append(np.stack([(af - a0) / j, *(np.zeros_like(pd) for _ in range(6))], -1)[:, None, :])
    # ACC0: plateau at +A.
    y = _quartic_roots(poly.acc0_quartic(pd, v0, a0, vf, af, j, amax))
    w = poly.acc0_plateau(y, *col[1:], a_col)
    out.append(np.stack([first_to(a_col) + zc, w, y, zc, zc, zc, y + (col[4] - a_col) / col[5]], -1))
    # ACC1: plateau at -A.
    x = _quartic_roots(poly.acc1_quartic(pd, v0, a0, vf, af, j, amax))
    w = poly.acc1_plateau(x, *col[1:], a_col)
    out.append(np.stack([x, zc, x + (col[2] + a_col) / col[5], zc, zc, w, (col[4] + a_col) / col[5] + zc], -1))
    return np.concatenate(out, axis=1)


def _reaches(p_end, v_end, a_end, pd, v0, a0, vf, af, j, total):
    """End state equal to the target up to rounding, measured on each quantity's own scale over the profile."""
    v_scale = np.abs(v0) + np.abs(vf) + (np.abs(a0) + np.abs(af)) * total + j * total * total
    p_scale = np.abs(pd) + v_scale * total
    a_scale = np.abs(a0) + np.abs(af) + j * total
    return (
        (np.abs(p_end - pd) <= TARGET_RTOL * p_scale + 1e-300)
        & (np.abs(v_end - vf) <= TARGET_RTOL * v_scale + 1e-300)
        & (np.abs(a_end - af) <= TARGET_RTOL * a_scale + 1e-300)
    )


def _select(pd, v0, a0, vf, af, j, amax, vmax, cand: Arr) -> tuple[Arr, Arr]:
    """The shortest valid candidate per problem: (durations (N, 7), total (N,)); inf where none."""
    total_guess = np.nansum(np.abs(cand), axis=-1)
    t_tol = 1e-12 * (1.0 + total_guess)
    ok = np.all(np.isfinite(cand), axis=-1) & np.all(cand >= -t_tol[..., None], axis=-1)
    cand = np.where(ok[..., None], np.maximum(cand, 0.0), 0.0)
    jerks = j[:, None, None] * PATTERN
    total = cand.sum(-1)
    p_end, v_end, a_end = integrate(cand, jerks, 0.0, v0[:, None], a0[:, None])
    ok &= _reaches(
        p_end, v_end, a_end, pd[:, None], v0[:, None], a0[:, None], vf[:, None], af[:, None], j[:, None], total
    )
    # Acceleration limits at the knots (it is linear between them).
    acc = a0[:, None, None] + np.cumsum(jerks * cand, axis=-1)
    ok &= np.all(np.abs(acc) <= amax[:, None, None] * (1 + LIMIT_RTOL), axis=-1)
    ok &= _peak_speed(cand, jerks, v0[:, None], a0[:, None]) <= vmax[:, None] * (1 + LIMIT_RTOL)
    total = np.where(ok, total, np.inf)
    best = np.argmin(total, axis=1)
    rows = np.arange(len(pd))
    return cand[rows, best], total[rows, best]


def time_optimal(
    p0: Arr, v0: Arr, a0: Arr, pf: Arr, vf: Arr, af: Arr, jmax: Arr, amax: Arr, vmax: Arr
) -> tuple[Arr, Arr, Arr]:
    """Time-optimal profiles of N independent problems (1-D arrays, limits positive).

    Returns segment durations (N, 7) [s], segment jerks (N, 7) and durations
    (N,); a duration is inf where no profile was found.
    """
    pd = pf - p0
    best_t = np.full((len(pd), 7), np.nan)
    best_total = np.full(len(pd), np.inf)
    best_sign = np.ones(len(pd))
    for sign in (1.0, -1.0):
        args = (sign * pd, sign * v0, sign * a0, sign * vf, sign * af, jmax, amax, vmax)
        durations, total = _select(*args, _candidates(*args))
        better = total < best_total
        best_t[better], best_total[better], best_sign[better] = durations[better], total[better], sign
    jerks = (best_sign * jmax)[:, None] * PATTERN
    return best_t, jerks, best_total


def _velocity_half(v: float, a: float, target: float, j: float, amax: float) -> tuple[list[float], list[float]]:
    """Shortest (jerk, 0, -jerk) segments from (v, a) to (target, 0): durations and jerks."""
    v_stop = v + a * abs(a) / (2 * j)  # velocity if the acceleration is brought straight to zero
    s = 1.0 if target >= v_stop else -1.0
    dv, a_s = s * (target - v), s * a
    t1, t2, t3 = (float(x) for x in _half_to_cruise(np.array(dv), np.array(a_s), np.array(j), np.array(amax)))
    return [t1, t2, t3], [s * j, 0.0, -s * j]


def _cruise_profile(p0, v0, a0, pf, vf, af, j, amax, vmax, duration):
    """Accelerate to vp, cruise, brake to (vf, af), taking exactly ``duration``; None if none is found."""

    def build(vp: float):
        t_a, j_a = _velocity_half(v0, a0, vp, j, amax)
        # Second half, reversed in time: from (vf, -af) to (vp, 0) with the same construction.
        t_b, j_b = _velocity_half(vf, -af, vp, j, amax)
        t_b, j_b = t_b[::-1], j_b[::-1]  # time reversal keeps the jerk's sign
        cruise = duration - sum(t_a) - sum(t_b)
        return np.array(t_a + [cruise] + t_b), np.array(j_a + [0.0] + j_b)

    def error(vp: float) -> float:
        t, jk = build(vp)
        p, _, _ = integrate(t, jk, p0, v0, a0)
        return float(p - pf)

    grid = np.linspace(-vmax, vmax, 257)
    feasible = []
    for vp in grid:
        t, _ = build(vp)
        feasible.append(bool(np.all(np.isfinite(t)) and t[3] >= 0))
    values = [error(vp) if f else np.nan for vp, f in zip(grid, feasible)]
    for k in range(len(grid) - 1):
        fa, fb = values[k], values[k + 1]
        if not (np.isfinite(fa) and np.isfinite(fb)):
            continue
        if fa == 0.0 or fa * fb < 0:
            vp = grid[k] if fa == 0.0 else brentq(error, grid[k], grid[k + 1], xtol=1e-15, rtol=1e-15)
            t, jk = build(vp)
            if np.all(t >= -1e-12) and _valid(np.maximum(t, 0.0), jk, p0, v0, a0, pf, vf, af, amax, vmax):
                return np.maximum(t, 0.0), jk
    return None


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
    """A profile taking exactly ``duration`` (>= the time-optimal ``optimal``), or None.

    First a profile that cruises at some velocity vp (found by bracketing);
    failing that, the time-optimal profile for a jerk bound lowered (by
    bisection) until its duration is ``duration``.
    """

    def solve(jerk: float) -> tuple[Arr, Arr, Arr]:
        return time_optimal(*(np.array([x], dtype=float) for x in (p0, v0, a0, pf, vf, af, jerk, amax, vmax)))

    if duration - optimal <= 1e-12 * max(duration, 1.0):
        t, jk, _ = solve(jmax)
        return t[0], jk[0]
    found = _cruise_profile(p0, v0, a0, pf, vf, af, jmax, amax, vmax, duration)
    if found is not None:
        return found

    def excess(scale: float) -> float:
        return float(solve(jmax * scale)[2][0]) - duration  # inf where no profile exists

    lo = 1.0
    for _ in range(60):  # a jerk scale slow enough, with a profile
        lo /= 2.0
        e = excess(lo)
        if np.isfinite(e) and e >= 0:
            break
    else:
        return None
    scale = brentq(lambda s: min(excess(s), 1e300), lo, 1.0, xtol=1e-15, rtol=1e-15)
    t, jk, total = solve(jmax * scale)
    if not abs(total[0] - duration) <= 1e-9 * max(duration, 1.0):
        return None
    return t[0], jk[0]
