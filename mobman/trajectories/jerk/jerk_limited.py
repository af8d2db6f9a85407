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

Quartic roots come from Ferrari's closed form (no eigenvalue solver: it was
most of the batch planner's time) and are polished by Newton steps. Every
candidate is screened cheaply (finite, non-negative durations, acceleration
within A at the knots); then, shortest first, candidates are integrated
exactly until one reaches the target and keeps within V: the shortest valid
candidate wins. :mod:`mobman.trajectories.jerk.one_axis` runs the same steps on
Python floats for a single problem.

Profiles of a prescribed duration (time synchronisation) are in
:mod:`mobman.trajectories.jerk.fixed_duration`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from mobman.trajectories.jerk import polynomials as poly

PATTERN = np.array([1.0, 0.0, -1.0, 0.0, -1.0, 0.0, 1.0])
"""Jerk signs of the seven segments for direction s = +1."""
PATTERN_COLUMN = PATTERN[:, None]
FAMILIES = (("VEL", 1), ("ACC0_ACC1", 2), ("NONE", 4), ("ONE_SEGMENT", 1), ("ACC0", 4), ("ACC1", 4))
"""Candidate families per direction and how many candidates each gives, in the order they are listed."""
IMAG_RTOL = 1e-6  # a quartic root pair this close to the real axis (relative to 1 + |root|) is a real double root
PAIR_TOL = 4 * IMAG_RTOL**2  # the same on the discriminant of the pair
SMALL_RESOLVENT = 1e-6  # a resolvent root below this (relative to |p| + sqrt|p^2/4 - r|) is recomputed from q
CHUNK = 4096  # problems planned at once by the batch planner
POLISH_STEPS = 2  # Newton steps on each quartic root (Ferrari's error is squared by each)
WINDOW_RTOL = 1e-6  # quartic roots this far (relative) outside their family's window [0, 2 A / J] are dropped
LIMIT_RTOL = 1e-9  # a candidate may exceed a limit by this fraction (rounding)
TARGET_RTOL = 1e-9  # a candidate must hit the target to this fraction of the natural scale

Arr = NDArray[np.float64]


def integrate(durations, jerks, p0, v0, a0) -> tuple[Arr, Arr, Arr]:
    """Exact end state (p, v, a) of segments with constant jerk; segment k is ``durations[k]``, ``jerks[k]``.

    Works on sequences of floats and on arrays whose first axis is the segment (the rest broadcasts).
    """
    p, v, a = p0, v0, a0
    for h, j in zip(durations, jerks):
        p = p + v * h + a * h * h / 2 + j * h * h * h / 6
        v = v + a * h + j * h * h / 2
        a = a + j * h
    return p, v, a


def braking_position(t1, t2, t3, t5, t6, t7, j, v0, a0):
    """Position after the jerk pattern j (1, 0, -1, 0, -1, 0, 1) with no cruise, from (0, v0, a0).

    :func:`integrate` written out for this pattern: the zero-jerk terms and the empty cruise are left out
    (they add exact zeros). Works on floats and arrays alike.
    """
    p, v, a = 0.0, v0, a0
    for h, jk in ((t1, j), (t2, None), (t3, -j), (t5, -j), (t6, None), (t7, j)):
        if jk is None:
            p = p + v * h + a * h * h / 2
            v = v + a * h
        else:
            p = p + v * h + a * h * h / 2 + jk * h * h * h / 6
            v = v + a * h + jk * h * h / 2
            a = a + jk * h
    return p


def _peak_speed(durations: Arr, jerks: Arr, v0: Arr, a0: Arr) -> Arr:
    """Largest |velocity| along the profile: at the knots and where the acceleration crosses zero."""
    v, a = v0, a0
    peak = np.abs(v)
    for h, j in zip(durations, jerks):
        with np.errstate(divide="ignore", invalid="ignore"):
            hz = np.where(j != 0, -a / j, -1.0)
        inside = (hz > 0) & (hz < h)
        vz = v + a * hz + j * hz * hz / 2
        peak = np.maximum(peak, np.where(inside, np.abs(vz), 0.0))
        v = v + a * h + j * h * h / 2
        a = a + j * h
        peak = np.maximum(peak, np.abs(v))
    return peak


def _small_resolvent_root(p: Arr, c3r: Arr, d3r: Arr) -> Arr:
    """:func:`mobman.trajectories.jerk.one_axis._small_resolvent_root` on arrays: -d3r / c3r and two Newton steps
    on the resolvent, 0 where c3r <= 0."""
    with np.errstate(divide="ignore", invalid="ignore"):
        m = -d3r / c3r
        for _ in range(2):
            g, dg = poly.resolvent_at(m, p, c3r, d3r)
            step = g / dg
            m = m - np.where(np.isfinite(step) & (dg != 0), step, 0.0)
    return np.where(c3r > 0, m, 0.0)


def real_quartic_roots(
    c0: Any, c1: Any, c2: Any, c3: Any, c4: Any, lo: Any, hi: Any
) -> tuple[Arr, NDArray[np.intp], NDArray[np.intp]]:
    """Real roots in [lo, hi] of c0 x^4 + c1 x^3 + c2 x^2 + c3 x + c4 (c0 > 0), N problems (1-D arrays).

    Returns (roots, which, problem), 1-D: root number ``which`` (0-3, the order of Ferrari's formula) of
    problem ``problem``.

    Ferrari's method: the depressed quartic y^4 + p y^2 + q y + r (x = y - c1 / (4 c0)) factors into two
    quadratics through the largest root m >= 0 of the resolvent cubic m^3 + p m^2 + (p^2/4 - r) m - q^2/8.
    A root pair whose imaginary part is below ``IMAG_RTOL`` (1 + |real part|) counts as a double real root.
    Roots outside [lo, hi] widened by ``WINDOW_RTOL`` (1 + |lo| + |hi|) are dropped before ``POLISH_STEPS``
    Newton steps polish the rest on the original polynomial. :mod:`mobman.trajectories.jerk.one_axis` runs the same
    steps on Python floats.
    """
    b4, p, q, r = poly.depressed_quartic(c0, c1, c2, c3, c4)
    # Largest real root of the resolvent cubic, depressed: u^3 + P u + Q with m = u - p/3.
    P, Q, disc, c3r, d3r = poly.resolvent(p, q, r)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        cb = np.cbrt(-Q / 2 - np.copysign(np.sqrt(np.maximum(disc, 0.0)), Q))
        u = cb - P / (3 * cb)  # one real root (Cardano)
        i = np.flatnonzero(~(disc > 0))  # three real roots: the largest, in trigonometric form
        Pi, Qi = P.take(i), Q.take(i)
        u[i] = 2 * np.sqrt(-Pi / 3) * np.cos(np.arccos(np.clip(1.5 * Qi / Pi * np.sqrt(-3 / Pi), -1.0, 1.0)) / 3)
        u = np.where(np.isfinite(u), u, 0.0)  # P = Q = 0: a triple root at 0
        m = u - p / 3
        g, dg = poly.resolvent_at(m, p, c3r, d3r)  # one Newton step on the resolvent
        step = g / dg
        m = m - np.where(np.isfinite(step), step, 0.0)
        small = np.flatnonzero(m <= SMALL_RESOLVENT * (np.abs(p) + np.sqrt(np.abs(c3r))))
        if small.size:  # the root near 0 (a nearly biquadratic quartic): from q, see one_axis._small_resolvent_root
            m[small] = _small_resolvent_root(p.take(small), c3r.take(small), d3r.take(small))
        s = np.sqrt(2 * m)  # NaN where m < 0 (rounding of m = 0)
        candidates = []
        base, lin, half = 2 * p + 2 * m, 2 * q / s, s / 2
        for s1 in (1.0, -1.0):  # y = (s1 s +- sqrt(-(2 p + 2 m + s1 2 q / s))) / 2
            dd = -(base + lin) if s1 > 0 else -(base - lin)
            re = (half if s1 > 0 else -half) - b4
            # A pair with a tiny imaginary part is a double real root: dd in [-tol, 0) counts as 0.
            width = 1 + np.abs(re)
            dd = np.maximum(dd, 0.0) + np.minimum(dd + PAIR_TOL * (width * width), 0.0)
            h = np.sqrt(dd) / 2
            candidates += [re + h, re - h]
    flat = np.flatnonzero(~(m > 0))
    if flat.size:  # m = 0 (q = 0): a quadratic in y^2, y^2 = z
        pm, rm, bm = p[flat], r[flat], b4[flat]
        with np.errstate(invalid="ignore"):
            sq = np.sqrt(pm * pm - 4 * rm)
            for n_root, s1 in ((0, 1.0), (2, -1.0)):
                z = (-pm + s1 * sq) / 2
                y = np.sqrt(np.maximum(z, 0.0) + np.minimum(z + IMAG_RTOL**2, 0.0))
                candidates[n_root][flat], candidates[n_root + 1][flat] = y - bm, -y - bm
    margin = WINDOW_RTOL * (1 + np.abs(lo) + np.abs(hi))
    low, high = lo - margin, hi + margin
    kept, numbers, problems = [], [], []
    for n_root, root in enumerate(candidates):
        i = np.flatnonzero((root >= low) & (root <= high))  # False for NaN
        kept.append(root.take(i))
        numbers.append(np.full(i.size, n_root))
        problems.append(i)
    x, which, problem = np.concatenate(kept), np.concatenate(numbers), np.concatenate(problems)
    k = [np.broadcast_to(k, b4.shape).take(problem) for k in (c0, c1, c2, c3, c4)]
    for _ in range(POLISH_STEPS):
        f = (((k[0] * x + k[1]) * x + k[2]) * x + k[3]) * x + k[4]
        df = ((4 * k[0] * x + 3 * k[1]) * x + 2 * k[2]) * x + k[3]
        with np.errstate(divide="ignore", invalid="ignore"):
            step = f / df
        x = x - np.where(np.isfinite(step), step, 0.0)
    return x, which, problem


def _quadratic_roots(a: Arr, b: Arr, c: Arr) -> Arr:
    """Real roots of a x^2 + b x + c (a > 0): (2, ...), NaN where complex."""
    disc = b * b - 4 * a * c
    disc = np.where((disc < 0) & (disc > -1e-12 * (b * b + np.abs(4 * a * c))), 0.0, disc)
    with np.errstate(invalid="ignore"):
        sq = np.sqrt(disc)  # NaN where complex
    return np.stack([(-b + sq) / (2 * a), (-b - sq) / (2 * a)])


def _half_to_cruise(dv: Arr, a_start: Arr, j: Arr, amax: Arr) -> tuple[Arr, Arr, Arr]:
    """(+J, plateau, -J) durations changing the velocity by dv >= 0 from a_start to acceleration 0."""
    with np.errstate(invalid="ignore"):
        peak = np.sqrt(j * dv + a_start * a_start / 2)
    over = peak > amax
    peak = np.where(over, amax, peak)
    plateau = np.where(over, (dv - (2 * amax * amax - a_start * a_start) / (2 * j)) / amax, 0.0)
    return (peak - a_start) / j, plateau, peak / j


def _dense(count: int, columns: list) -> tuple:
    """A family of ``count`` candidates for every problem: columns (count, N) or (N,) flattened."""
    n = next(np.shape(c)[-1] for c in columns if c is not None)
    if count == 1:
        return np.zeros(n, dtype=np.intp), None, columns  # problem i is candidate i
    slots, problems = np.repeat(np.arange(count), n), np.tile(np.arange(n), count)
    flat = [None if c is None else np.broadcast_to(c, (count, n)).ravel() for c in columns]
    return slots, problems, flat


def _families(pd: Arr, v0: Arr, a0: Arr, vf: Arr, af: Arr, j: Arr, amax: Arr, vmax: Arr) -> list[tuple]:
    """Candidates for direction s = +1, family by family, in the order of :data:`FAMILIES`.

    Each family is (slot, problem, 7 segment durations), 1-D arrays over its candidates: candidate ``slot``
    (0 to the family's count - 1) of problem ``problem`` (None: candidate i of problem i); None stands for
    an empty segment. NaN marks a candidate that does not exist.
    """
    out = []
    # VEL: cruise at +V. The braking half, reversed in time, is the same construction from (vf, -af)
    # (time reversal flips the acceleration and keeps the jerk): its segments are t7, t6, t5 in forward order.
    t1, t2, t3 = _half_to_cruise(vmax - v0, a0, j, amax)
    t7, t6, t5 = _half_to_cruise(vmax - vf, -af, j, amax)
    p_end = braking_position(t1, t2, t3, t5, t6, t7, j, v0, a0)
    out.append(_dense(1, [t1, t2, t3, (pd - p_end) / vmax, t5, t6, t7]))
    with np.errstate(invalid="ignore", divide="ignore"):
        # ACC0_ACC1: both plateaus, the middle segment from +A to -A.
        w1 = _quadratic_roots(*poly.acc0_acc1_quadratic(pd, v0, a0, vf, af, j, amax))
        # Its peak speed, where the acceleration crosses zero in the third segment, must not exceed V: drop
        # the candidates that clearly do (a margin of LIMIT_RTOL above the validation's own limit).
        t1 = (amax - a0) / j
        peak = v0 + a0 * t1 + j * t1 * t1 / 2 + amax * w1 + amax * amax / (2 * j)
        w1 = np.where(peak > vmax * (1 + 2 * LIMIT_RTOL), np.nan, w1)
        w2 = poly.acc0_acc1_second_plateau(w1, v0, a0, vf, af, j, amax)
        out.append(_dense(2, [(amax - a0) / j, w1, 2 * amax / j, None, None, w2, (af + amax) / j]))
        # The three quartic families solved as one stack of 3 N problems (one pass of array operations).
        quartics = (poly.none_quartic(pd, v0, a0, vf, af, j), poly.acc0_quartic(pd, v0, a0, vf, af, j, amax),
                    poly.acc1_quartic(pd, v0, a0, vf, af, j, amax))  # fmt: skip
        n = len(pd)
        window = 2 * amax / j
        stacked = [np.concatenate(np.broadcast_arrays(*(q[k] for q in quartics))) for k in range(5)]
        c0, c1, c2, c3, c4 = stacked
        roots, numbers, problems = real_quartic_roots(c0, c1, c2, c3, c4, 0.0, np.concatenate([window] * 3))
        found = []
        for f in range(3):  # each family's roots, in the order the family alone would give them
            keep = np.flatnonzero((problems >= f * n) & (problems < (f + 1) * n))
            i = problems.take(keep) - f * n
            found.append((roots.take(keep), numbers.take(keep), i, v0[i], a0[i], vf[i], af[i], j[i], amax[i]))
        # NONE: no limit reached; its y = 0 limit is a single +J segment.
        y, slot, i, v0i, a0i, vfi, afi, ji, ai = found[0]
        x = poly.none_first_segment(y, v0i, a0i, vfi, afi, ji)
        out.append((slot, i, [x, None, y, None, None, None, (afi - a0i) / ji - x + y]))
        out.append(_dense(1, [(af - a0) / j, None, None, None, None, None, None]))
        # ACC0: plateau at +A.
        y, slot, i, v0i, a0i, vfi, afi, ji, ai = found[1]
        w = poly.acc0_plateau(y, v0i, a0i, vfi, afi, ji, ai)
        out.append((slot, i, [(ai - a0i) / ji, w, y, None, None, None, y + (afi - ai) / ji]))
        # ACC1: plateau at -A.
        x, slot, i, v0i, a0i, vfi, afi, ji, ai = found[2]
        w = poly.acc1_plateau(x, v0i, a0i, vfi, afi, ji, ai)
        out.append((slot, i, [x, None, x + (a0i + ai) / ji, None, None, w, (afi + ai) / ji]))
    return out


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


def _screen(columns: list, a0: Arr, j: Arr, amax: Arr) -> tuple[Any, list[Any], Any]:
    """Cheap checks of one family's candidates (1-D arrays): (passed, segments clamped at zero, totals).

    A candidate passes when its durations are finite and not below -1e-12 (1 + sum |t|) (rounding; they are
    then clamped at zero) and the acceleration stays within A at its knots (it is linear between them).
    """
    present = [(k, c) for k, c in enumerate(columns) if c is not None]
    size = 0.0
    for _, c in present:
        size = size + np.abs(c)
    tol = 1e-12 * (1.0 + size)
    ok = np.ones(len(present[0][1]), dtype=bool)
    for _, c in present:
        ok &= c >= -tol  # False for NaN
    total = 0.0
    acc = a0
    limit = amax * (1 + LIMIT_RTOL)
    clamped: list[Any] = [None] * 7
    for k, c in present:
        c = np.maximum(c, 0.0)
        clamped[k] = c
        total = total + c
        if PATTERN[k] != 0.0:
            acc = acc + (PATTERN[k] * j) * c
            ok &= np.abs(acc) <= limit
    return ok, clamped, total


def _passes(t: Arr, j: Arr, pd: Arr, v0: Arr, a0: Arr, vf: Arr, af: Arr, vmax: Arr, total: Arr) -> NDArray[np.bool_]:
    """Does the profile t (7, ...) with jerks j PATTERN reach (pd, vf, af) from (0, v0, a0) within V?

    The exact integration of :func:`integrate` and the peak speed of :func:`_peak_speed`, written out for
    the jerk pattern: the acceleration only crosses zero in the segments where the jerk is not zero.
    """
    p, v, a = 0.0, v0, a0
    peak = np.abs(v)
    for k in range(7):
        h = t[k]
        if PATTERN[k] == 0.0:
            p = p + v * h + a * h * h / 2
            v = v + a * h
        else:
            jk = PATTERN[k] * j
            hz = -a / jk
            vz = v + a * hz + jk * hz * hz / 2
            peak = np.maximum(peak, np.abs(vz) * ((hz > 0) & (hz < h)))  # vz is finite: no NaN * 0
            p = p + v * h + a * h * h / 2 + jk * h * h * h / 6
            v = v + a * h + jk * h * h / 2
            a = a + jk * h
        peak = np.maximum(peak, np.abs(v))
    return _reaches(p, v, a, pd, v0, a0, vf, af, j, total) & (peak <= vmax * (1 + LIMIT_RTOL))


def _one_segment_passes(t: Arr, j: Arr, pd: Arr, v0: Arr, a0: Arr, vf: Arr, af: Arr, vmax: Arr) -> NDArray[np.bool_]:
    """:func:`_passes` for the ONE_SEGMENT candidates (t, 0, ..., 0): the same numbers, one segment long."""
    p = v0 * t + a0 * t * t / 2 + j * t * t * t / 6
    v = v0 + a0 * t + j * t * t / 2
    a = a0 + j * t
    hz = -a0 / j
    vz = v0 + a0 * hz + j * hz * hz / 2
    peak = np.maximum(np.maximum(np.abs(v0), np.abs(vz) * ((hz > 0) & (hz < t))), np.abs(v))
    return _reaches(p, v, a, pd, v0, a0, vf, af, j, t) & (peak <= vmax * (1 + LIMIT_RTOL))


def time_optimal(
    p0: Arr, v0: Arr, a0: Arr, pf: Arr, vf: Arr, af: Arr, jmax: Arr, amax: Arr, vmax: Arr
) -> tuple[Arr, Arr, Arr]:
    """Time-optimal profiles of N independent problems (1-D arrays, limits positive).

    Every candidate of both directions is screened cheaply (:func:`_screen`); then, shortest first, a
    candidate is integrated exactly and kept if it reaches the target and keeps within the velocity bound.
    Ties go to the earlier candidate (direction +1 first, then the order of :data:`FAMILIES`).

    Returns segment durations (N, 7) [s], segment jerks (N, 7) and durations
    (N,); a duration is inf (and the segments NaN) where no profile was found.
    """
    n = len(p0)
    if n > CHUNK:  # blocks of problems whose temporaries stay in cache
        parts = [time_optimal(*(x[k : k + CHUNK] for x in (p0, v0, a0, pf, vf, af, jmax, amax, vmax)))
                 for k in range(0, n, CHUNK)]  # fmt: skip
        return tuple(np.concatenate(x) for x in zip(*parts))  # type: ignore[return-value]
    # In the units of mobman.trajectories.jerk.one_axis.units: bounds in [0.5, 1), scaled exactly (powers of two).
    et = np.frexp(amax)[1] - np.frexp(jmax)[1]
    el = np.frexp(amax)[1] + 2 * et
    seg, upward, best = _time_optimal_unit(
        np.ldexp(p0, -el), np.ldexp(v0, et - el), np.ldexp(a0, 2 * et - el), np.ldexp(pf, -el),
        np.ldexp(vf, et - el), np.ldexp(af, 2 * et - el), np.ldexp(jmax, 3 * et - el),
        np.ldexp(amax, 2 * et - el), np.ldexp(vmax, et - el),
    )  # fmt: skip
    jerks = (np.where(upward, jmax, -jmax))[:, None] * PATTERN
    return np.ldexp(seg, et[:, None]), jerks, np.ldexp(best, et)


def _time_optimal_unit(
    p0: Arr, v0: Arr, a0: Arr, pf: Arr, vf: Arr, af: Arr, jmax: Arr, amax: Arr, vmax: Arr
) -> tuple[Arr, NDArray[np.bool_], Arr]:
    """:func:`time_optimal` of N <= CHUNK problems: segment durations (N, 7), direction +1 or not, durations."""
    n = len(p0)
    half = sum(count for _, count in FAMILIES)
    # Both directions as one mirrored problem set of 2N: problem i + N is problem i mirrored (s = -1).
    mirrored = [np.concatenate([x, -x]) for x in (pf - p0, v0, a0, vf, af)]
    limits = [np.concatenate([x, x]) for x in (jmax, amax, vmax)]
    slots, problems, totals, segments = [], [], [], []
    first = 0
    for (slot, i, columns), (name, count) in zip(_families(*mirrored, *limits), FAMILIES):
        if i is None:  # one candidate per problem
            ok, clamped, total = _screen(columns, mirrored[2], limits[0], limits[1])
            if name == "ONE_SEGMENT":  # the shortest candidate, and rarely valid: checked in full at once
                pd_m, v0_m, a0_m, vf_m, af_m = mirrored
                ok &= _one_segment_passes(clamped[0], limits[0], pd_m, v0_m, a0_m, vf_m, af_m, limits[2])
            keep = np.flatnonzero(ok)
            i = keep
        else:
            ok, clamped, total = _screen(columns, mirrored[2].take(i), limits[0].take(i), limits[1].take(i))
            keep = np.flatnonzero(ok)
            i = i.take(keep)
        slots.append(first + slot.take(keep) + half * (i >= n))
        problems.append(i)
        totals.append(total.take(keep))
        segments.append([np.zeros(keep.size) if c is None else c.take(keep) for c in clamped])
        first += count
    slot, problem, total = np.concatenate(slots), np.concatenate(problems), np.concatenate(totals)
    problem[problem >= n] -= n
    seg = np.concatenate([np.stack(c) for c in segments], axis=1)  # (7, candidates)
    rest = np.full((n, 2 * half), np.inf)  # candidates not yet tried, by problem and slot
    rest[problem, slot] = total
    where = np.zeros((n, 2 * half), dtype=np.intp)
    where[problem, slot] = np.arange(len(slot))
    durations = np.full((7, n), np.nan)
    best = np.full(n, np.inf)
    upward = np.ones(n, dtype=bool)
    pending = np.arange(n)
    for _ in range(2 * half):
        rows = rest if len(pending) == n else rest[pending]
        k = np.argmin(rows, axis=1)  # the first of the shortest, as a stable sort would give
        tot = rows[np.arange(len(pending)), k]
        alive = np.isfinite(tot)
        if not np.all(alive):
            keep = np.flatnonzero(alive)
            pending, k, tot = pending.take(keep), k.take(keep), tot.take(keep)
        if not pending.size:
            break
        t = seg[:, where[pending, k]]
        i = pending + n * (k >= half)
        m = [x.take(i) for x in mirrored]
        valid = _passes(t, jmax.take(pending), m[0], m[1], m[2], m[3], m[4], vmax.take(pending), tot)
        done = pending[valid]
        durations[:, done], best[done], upward[done] = t[:, valid], tot[valid], k[valid] < half
        rest[pending[~valid], k[~valid]] = np.inf
        pending = pending[~valid]
    return durations.T.copy(), upward, best
