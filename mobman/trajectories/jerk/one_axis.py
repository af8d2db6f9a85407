"""The time-optimal jerk-limited profile of one axis: the planner's one implementation.

The problem: from (p0, v0, a0) to (pf, vf, af) with |jerk| <= J,
|acc| <= A, |vel| <= V, in minimum time. The time-optimal profile is a
7-segment profile (Eq. (15)-(17) of the paper) with jerks

    s J, 0, -s J, 0, -s J, 0, s J        (s = +1 or -1)

whose zero-jerk segments are the acceleration plateaus at s A and -s A and
the cruise at s V; any segment may be empty. For each direction s the
problem is mirrored to s = +1 and every family of active limits is solved
(:data:`FAMILIES`):

- VEL: cruise at V, each half with or without its plateau (closed form);
- ACC0_ACC1: both plateaus, no cruise (a quadratic);
- ACC0, ACC1, NONE: one or no plateau, no cruise (quartics,
  :mod:`mobman.trajectories.jerk.polynomials`).

Quartic roots come from Ferrari's closed form, polished by Newton steps.
Every candidate is screened cheaply (finite, non-negative durations,
acceleration within A at the knots); then, shortest first, candidates are
integrated exactly until one reaches the target and keeps within V. Two
rounds keep the work down: the closed-form families first, then the quartic
families only where Budan-Fourier cannot rule out a shorter candidate.

Every function here is registered with ``@kernel`` and written in the subset
of Python that numba compiles (floats, ints and tuples; no None, dicts or
sorting with a key): :mod:`mobman.trajectories.jerk.compiled` compiles this very
source, and :mod:`mobman.trajectories.jerk.planner` runs it as Python until the
compiled library is there. In Python a rest-to-rest call takes about 2 us,
one with boundary states about 100 us; compiled, about 2 us.
"""

from __future__ import annotations

import math

from mobman.trajectories.jerk.kernel import kernel
from mobman.trajectories.jerk.polynomials import (
    acc0_acc1_quadratic,
    acc0_acc1_second_plateau,
    acc0_plateau,
    acc0_quartic,
    acc1_plateau,
    acc1_quartic,
    depressed_quartic,
    none_first_segment,
    none_quartic,
    resolvent,
    resolvent_at,
)

FAMILIES = (("VEL", 1), ("ACC0_ACC1", 2), ("NONE", 4), ("ONE_SEGMENT", 1), ("ACC0", 4), ("ACC1", 4))
"""Candidate families per direction and how many candidates each gives, in the order they are listed."""
IMAG_RTOL = 1e-6  # a quartic root pair this close to the real axis (relative to 1 + |root|) is a real double root
PAIR_TOL = 4 * IMAG_RTOL**2  # the same on the discriminant of the pair
SMALL_RESOLVENT = 1e-6  # a resolvent root below this (relative to |p| + sqrt|p^2/4 - r|) is recomputed from q
POLISH_STEPS = 2  # Newton steps on each quartic root (Ferrari's error is squared by each)
WINDOW_RTOL = 1e-6  # quartic roots this far (relative) outside their family's window [0, 2 A / J] are dropped
LIMIT_RTOL = 1e-9  # a candidate may exceed a limit by this fraction (rounding)
TARGET_RTOL = 1e-9  # a candidate must hit the target to this fraction of the natural scale
NAN = math.nan
INF = math.inf
PATTERN = (1.0, 0.0, -1.0, 0.0, -1.0, 0.0, 1.0)
"""Jerk signs of the seven segments for direction s = +1: s J, 0, -s J, 0, -s J, 0, s J."""
ZERO7 = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
HALF = sum(count for _, count in FAMILIES)
_FIRST = {}  # slot of each family's first candidate, direction +1
_k = 0
for _name, _count in FAMILIES:
    _FIRST[_name] = _k
    _k += _count
VEL, ACC0_ACC1, NONE, ONE_SEGMENT, ACC0, ACC1 = (_FIRST[name] for name, _ in FAMILIES)
Profile = tuple[tuple[float, ...], float, float]  # segment durations [s], jerk sign, duration [s]
cbrt = math.cbrt  # numba has no math.cbrt: compiled puts NumPy's (libm's cbrt too) in its place


@kernel
def rest_to_rest(d: float, j: float, a: float, v: float) -> tuple[float, ...]:
    """Time-optimal segment durations [s] of a rest-to-rest move of d >= 0 (closed form).

    With peak velocity vp, the acceleration phase lasts t_j = A/J, t_a = vp/A - A/J when vp >= A^2/J
    (A reached), else t_j = sqrt(vp/J), t_a = 0; accelerating and braking cover vp (2 t_j + t_a).
    """
    knee = a * a / j
    full = v * (v / a + a / j) if v >= knee else 2.0 * v * math.sqrt(v / j)
    cruise = d >= full
    if cruise:
        vp = v
    elif d >= 2.0 * a**3 / (j * j):
        vp = 0.5 * (-knee + math.sqrt(knee * knee + 4.0 * a * d))
    else:
        c = cbrt(d / 2.0)
        vp = cbrt(j) * (c * c)
    if vp >= knee:
        tj, ta = a / j, max(vp / a - a / j, 0.0)
    else:
        tj, ta = math.sqrt(vp / j), 0.0
    tv = max((d - full) / v, 0.0) if cruise else 0.0
    return tj, ta, tj, tv, tj, ta, tj


@kernel
def rest_to_rest_many(d, j, a, v, seg) -> None:
    """:func:`rest_to_rest` for N moves (1-D arrays), into ``seg`` (N, 7)."""
    for i in range(len(d)):
        t = rest_to_rest(d[i], j[i], a[i], v[i])
        for k in range(7):
            seg[i, k] = t[k]


@kernel
def quartic_roots(
    c0: float, c1: float, c2: float, c3: float, c4: float, lo: float, hi: float
) -> tuple[float, float, float, float]:
    """The four roots of c0 x^4 + c1 x^3 + c2 x^2 + c3 x + c4 (c0 > 0) in the order of Ferrari's formula, NaN
    for those that are complex or outside [lo, hi] (widened by WINDOW_RTOL (1 + |lo| + |hi|)).

    The depressed quartic y^4 + p y^2 + q y + r (x = y - c1 / (4 c0)) factors into two quadratics through
    the largest root m >= 0 of the resolvent cubic m^3 + p m^2 + (p^2/4 - r) m - q^2/8; a root pair whose
    imaginary part is below IMAG_RTOL (1 + |real part|) is a double real root; POLISH_STEPS Newton steps on
    the original polynomial polish the roots kept.
    """
    b4, p, q, r = depressed_quartic(c0, c1, c2, c3, c4)
    P, Q, disc, c3r, d3r = resolvent(p, q, r)
    if disc > 0:
        cb = cbrt(-Q / 2 - math.copysign(math.sqrt(disc), Q))
        u = cb - P / (3 * cb) if cb != 0 else 0.0
    elif P < 0:
        u = 2 * math.sqrt(-P / 3) * math.cos(math.acos(min(max(1.5 * Q / P * math.sqrt(-3 / P), -1.0), 1.0)) / 3)
    else:
        u = 0.0
    if not math.isfinite(u):
        u = 0.0
    m = u - p / 3
    g, dg = resolvent_at(m, p, c3r, d3r)  # one Newton step on the resolvent
    if dg != 0:
        step = g / dg
        if math.isfinite(step):
            m = m - step
    if m <= SMALL_RESOLVENT * (abs(p) + math.sqrt(abs(c3r))):  # the root near 0: from q (the biquadratic limit)
        m = _small_resolvent_root(p, c3r, d3r)
    if m > 0:
        s = math.sqrt(2 * m)
        base, lin, half = 2 * p + 2 * m, 2 * q / s, s / 2
        r0, r1 = _pair(-(base + lin), half - b4)
        r2, r3 = _pair(-(base - lin), -half - b4)
    else:
        quad = p * p - 4 * r
        sq = math.sqrt(quad) if quad >= 0 else NAN
        r0, r1 = _biquadratic_pair((-p + sq) / 2, b4)
        r2, r3 = _biquadratic_pair((-p - sq) / 2, b4)
    margin = WINDOW_RTOL * (1 + abs(lo) + abs(hi))
    low, high = lo - margin, hi + margin
    return (
        _polish(r0, low, high, c0, c1, c2, c3, c4),
        _polish(r1, low, high, c0, c1, c2, c3, c4),
        _polish(r2, low, high, c0, c1, c2, c3, c4),
        _polish(r3, low, high, c0, c1, c2, c3, c4),
    )


@kernel
def _small_resolvent_root(p: float, c3r: float, d3r: float) -> float:
    """The resolvent's root near 0, m = q^2 / (8 (p^2/4 - r)) to first order, then two Newton steps.

    Cardano's m has an absolute error of rounding on the resolvent's scale: where the root is near 0
    (q near 0, a nearly biquadratic quartic) that error dwarfs m, and 2 q / sqrt(2 m) becomes noise
    while its true value tends to +-4 sqrt(p^2/4 - r). From q, m carries q's own rounding and the
    factorisation stays right. A root at or below 0 gives the biquadratic branch.
    """
    if not c3r > 0:
        return 0.0
    m = -d3r / c3r
    for _ in range(2):
        g, dg = resolvent_at(m, p, c3r, d3r)
        if dg != 0:
            step = g / dg
            if math.isfinite(step):
                m = m - step
    return m


@kernel
def _pair(dd: float, re: float) -> tuple[float, float]:
    """The two roots re +- sqrt(dd) / 2 of one quadratic factor; a pair this close to real is a double root."""
    width = 1 + abs(re)
    dd = max(dd, 0.0) + min(dd + PAIR_TOL * (width * width), 0.0)
    h = math.sqrt(dd) / 2 if dd >= 0 else NAN
    return re + h, re - h


@kernel
def _biquadratic_pair(z: float, b4: float) -> tuple[float, float]:
    z = max(z, 0.0) + min(z + IMAG_RTOL**2, 0.0)
    y = math.sqrt(z) if z >= 0 else NAN
    return y - b4, -y - b4


@kernel
def _polish(x: float, low: float, high: float, c0: float, c1: float, c2: float, c3: float, c4: float) -> float:
    """x after Newton steps on the quartic, or NaN when x is outside [low, high] (or NaN)."""
    if not low <= x <= high:  # False for NaN
        return NAN
    for _ in range(POLISH_STEPS):
        f = (((c0 * x + c1) * x + c2) * x + c3) * x + c4
        df = ((4 * c0 * x + 3 * c1) * x + 2 * c2) * x + c3
        if df != 0:
            step = f / df
            if math.isfinite(step):
                x = x - step
    return x


@kernel
def _half_to_cruise(dv: float, a_start: float, j: float, amax: float) -> tuple[float, float, float]:
    square = j * dv + a_start * a_start / 2
    peak = math.sqrt(square) if square >= 0 else NAN
    plateau = 0.0
    if peak > amax:
        peak = amax
        plateau = (dv - (2 * amax * amax - a_start * a_start) / (2 * j)) / amax
    return (peak - a_start) / j, plateau, peak / j


@kernel
def _screen(t: tuple, a0: float, j: float, amax: float) -> float:
    """Cheap checks of one candidate (its seven segment durations, 0.0 for those its family leaves empty):
    its duration, or -1.0 when it is ruled out (a duration below -1e-12 (1 + sum |t|) or not finite, or the
    acceleration beyond A at a knot: it is linear between them)."""
    size = 0.0
    for c in t:
        size = size + abs(c)
    tol = 1e-12 * (1.0 + size)
    total = 0.0
    acc = a0
    limit = amax * (1 + LIMIT_RTOL)
    for k in range(7):
        c = t[k]
        if not c >= -tol:  # also NaN
            return -1.0
        c = max(c, 0.0)
        total = total + c
        if PATTERN[k] != 0.0:
            acc = acc + (PATTERN[k] * j) * c
            if not abs(acc) <= limit:
                return -1.0
    return total


@kernel
def _clamped(t: tuple) -> tuple:
    """The screened durations: slightly negative ones (rounding) set to zero."""
    return (max(t[0], 0.0), max(t[1], 0.0), max(t[2], 0.0), max(t[3], 0.0), max(t[4], 0.0), max(t[5], 0.0),
            max(t[6], 0.0))  # fmt: skip


@kernel
def _rank(ranked: list, slot: int, t: tuple, a0: float, j: float, amax: float) -> None:
    """Screen one candidate and keep it as (duration, slot, durations) if it may be valid."""
    total = _screen(t, a0, j, amax)
    if total >= 0.0:
        ranked.append((total, slot, _clamped(t)))


@kernel
def _coast(p: float, v: float, a: float, h: float) -> tuple[float, float, float]:
    return p + v * h + a * h * h / 2, v + a * h, a


@kernel
def _jerk(p: float, v: float, a: float, h: float, jk: float) -> tuple[float, float, float]:
    return p + v * h + a * h * h / 2 + jk * h * h * h / 6, v + a * h + jk * h * h / 2, a + jk * h


@kernel
def _braking(t1, t2, t3, t5, t6, t7, j, v0, a0) -> float:
    """Position after the jerk pattern (J, 0, -J, 0, -J, 0, J) with no cruise, from (0, v0, a0)."""
    p, v, a = _jerk(0.0, v0, a0, t1, j)
    p, v, a = _coast(p, v, a, t2)
    p, v, a = _jerk(p, v, a, t3, -j)
    p, v, a = _jerk(p, v, a, t5, -j)
    p, v, a = _coast(p, v, a, t6)
    p, v, a = _jerk(p, v, a, t7, j)
    return p


@kernel
def _cheap(ranked, first, pd, v0, a0, vf, af, j, amax, vmax) -> None:
    """Closed-form candidates of direction s = +1 (VEL, ACC0_ACC1, ONE_SEGMENT), ranked from slot ``first``."""
    t1, t2, t3 = _half_to_cruise(vmax - v0, a0, j, amax)
    t7, t6, t5 = _half_to_cruise(vmax - vf, -af, j, amax)
    p_end = _braking(t1, t2, t3, t5, t6, t7, j, v0, a0)
    _rank(ranked, first + VEL, (t1, t2, t3, (pd - p_end) / vmax, t5, t6, t7), a0, j, amax)
    qa, qb, qc = acc0_acc1_quadratic(pd, v0, a0, vf, af, j, amax)
    disc = qb * qb - 4 * qa * qc
    if disc < 0 and disc > -1e-12 * (qb * qb + abs(4 * qa * qc)):
        disc = 0.0
    if disc >= 0:
        sq = math.sqrt(disc)
        t1 = (amax - a0) / j
        v1 = v0 + a0 * t1 + j * t1 * t1 / 2
        for n in range(2):
            w1 = (-qb + sq) / (2 * qa) if n == 0 else (-qb - sq) / (2 * qa)
            if v1 + amax * w1 + amax * amax / (2 * j) > vmax * (1 + 2 * LIMIT_RTOL):
                continue  # its peak speed clearly exceeds V (a margin of LIMIT_RTOL above the validation's)
            w2 = acc0_acc1_second_plateau(w1, v0, a0, vf, af, j, amax)
            t = ((amax - a0) / j, w1, 2 * amax / j, 0.0, 0.0, w2, (af + amax) / j)
            _rank(ranked, first + ACC0_ACC1 + n, t, a0, j, amax)
    single = ((af - a0) / j, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    total = _screen(single, a0, j, amax)  # the shortest candidate and rarely valid: checked in full here
    if total >= 0.0 and _passes(_clamped(single), j, pd, v0, a0, vf, af, vmax, total):
        ranked.append((total, first + ONE_SEGMENT, _clamped(single)))


@kernel
def _sign_changes(c0: float, c1: float, c2: float, c3: float, c4: float, x: float) -> int:
    """Sign changes of the quartic's derivatives (f, f', f'', f''', f'''') at x, zeros skipped."""
    seq = (
        (((c0 * x + c1) * x + c2) * x + c3) * x + c4,
        ((4 * c0 * x + 3 * c1) * x + 2 * c2) * x + c3,
        (12 * c0 * x + 6 * c1) * x + 2 * c2,
        24 * c0 * x + 6 * c1,
        c0,
    )
    count, last = 0, 0.0
    for value in seq:
        if value != 0:
            if last * value < 0:
                count += 1
            last = value
    return count


@kernel
def _may_have_root(coeffs: tuple, lo: float, hi: float) -> bool:
    """False when Budan-Fourier rules out a root of the quartic in (lo, hi].

    A complex pair close to the real axis inside the interval counts as roots as well (the sign changes
    at the ends are continuous in the coefficients), so no near-double root that :func:`quartic_roots`
    takes as real is ruled out.
    """
    c0, c1, c2, c3, c4 = coeffs
    return hi > lo and _sign_changes(c0, c1, c2, c3, c4, lo) != _sign_changes(c0, c1, c2, c3, c4, hi)


@kernel
def _roots(coeffs: tuple, window: float) -> tuple[float, float, float, float]:
    c0, c1, c2, c3, c4 = coeffs
    return quartic_roots(c0, c1, c2, c3, c4, 0.0, window)


@kernel
def _quartic_families(ranked, first, pd, v0, a0, vf, af, j, amax, bound) -> None:
    """Quartic candidates of direction s = +1 (NONE, ACC0, ACC1) that may be shorter than ``bound`` [s].

    A family is solved only where Budan-Fourier cannot rule out a root whose candidate would be shorter:
    NONE lasts 2 y + (af - a0)/J, ACC0 at least that (its plateau w >= 0), ACC1 at least
    2 x + (a0 + af + 2 A)/J.
    """
    window = 2 * amax / j
    margin = 2 * WINDOW_RTOL * (1 + window)
    slack = WINDOW_RTOL * (1 + abs(bound)) if math.isfinite(bound) else 0.0
    lo = -margin
    reach = min(window, (bound - (af - a0) / j) / 2 + slack) + margin  # NONE and ACC0
    coeffs = none_quartic(pd, v0, a0, vf, af, j)
    if _may_have_root(coeffs, lo, reach):
        roots = _roots(coeffs, window)
        for n in range(4):
            y = roots[n]
            if math.isnan(y) or y == 0:
                continue  # (y == 0: the first segment divides by y, no candidate)
            x = none_first_segment(y, v0, a0, vf, af, j)
            _rank(ranked, first + NONE + n, (x, 0.0, y, 0.0, 0.0, 0.0, (af - a0) / j - x + y), a0, j, amax)
    coeffs = acc0_quartic(pd, v0, a0, vf, af, j, amax)
    if _may_have_root(coeffs, lo, reach):
        roots = _roots(coeffs, window)
        for n in range(4):
            y = roots[n]
            if not math.isnan(y):
                w = acc0_plateau(y, v0, a0, vf, af, j, amax)
                t = ((amax - a0) / j, w, y, 0.0, 0.0, 0.0, y + (af - amax) / j)
                _rank(ranked, first + ACC0 + n, t, a0, j, amax)
    coeffs = acc1_quartic(pd, v0, a0, vf, af, j, amax)
    reach = min(window, (bound - (a0 + af + 2 * amax) / j) / 2 + slack) + margin
    if _may_have_root(coeffs, lo, reach):
        roots = _roots(coeffs, window)
        for n in range(4):
            x = roots[n]
            if not math.isnan(x):
                w = acc1_plateau(x, v0, a0, vf, af, j, amax)
                t = (x, 0.0, x + (a0 + amax) / j, 0.0, 0.0, w, (af + amax) / j)
                _rank(ranked, first + ACC1 + n, t, a0, j, amax)


@kernel
def _passes(t, j, pd, v0, a0, vf, af, vmax, total) -> bool:
    """Does the profile t reach (pd, vf, af) from (0, v0, a0) and keep within V (at the knots and where the
    acceleration crosses zero)?"""
    p, v, a = 0.0, v0, a0
    peak = abs(v)
    for k in range(7):
        h = t[k]
        if PATTERN[k] == 0.0:
            p, v, a = _coast(p, v, a, h)
        else:
            jk = PATTERN[k] * j
            hz = -a / jk
            if 0 < hz < h:
                peak = max(peak, abs(v + a * hz + jk * hz * hz / 2))
            p, v, a = _jerk(p, v, a, h, jk)
        peak = max(peak, abs(v))
    return _reaches(p, v, a, pd, v0, a0, vf, af, j, total) and peak <= vmax * (1 + LIMIT_RTOL)


@kernel
def _reaches(p, v, a, pd, v0, a0, vf, af, j, total) -> bool:
    """The end state (p, v, a), from position 0, is (pd, vf, af) up to rounding on each quantity's own scale
    over the profile."""
    v_scale = abs(v0) + abs(vf) + (abs(a0) + abs(af)) * total + j * total * total
    p_scale = abs(pd) + v_scale * total
    a_scale = abs(a0) + abs(af) + j * total
    return (
        abs(p - pd) <= TARGET_RTOL * p_scale + 1e-300
        and abs(v - vf) <= TARGET_RTOL * v_scale + 1e-300
        and abs(a - af) <= TARGET_RTOL * a_scale + 1e-300
    )


@kernel
def units(j: float, amax: float) -> tuple[int, int]:
    """Exponents (et, el) of the time unit 2^et ~ A/J [s] and the length unit 2^el ~ A (A/J)^2 in which
    the problem has jerk and acceleration bounds in [0.5, 1).

    The solvers work in these units: their quartic coefficients go as J^4, which under- or overflows for
    bounds far from 1 (1e-99 gave a division by zero), and powers of two scale exactly.
    """
    ea, ej = math.frexp(amax)[1], math.frexp(j)[1]
    et = ea - ej
    return et, ea + 2 * et


@kernel
def solve(p0, v0, a0, pf, vf, af, j, amax, vmax) -> tuple[bool, tuple, float, float]:
    """The time-optimal profile of one problem: (found, segment durations [s], jerk sign, duration [s]),
    solved in the units of :func:`units` by :func:`_solve_unit`."""
    et, el = units(j, amax)
    found, t, sign, total = _solve_unit(
        math.ldexp(p0, -el), math.ldexp(v0, et - el), math.ldexp(a0, 2 * et - el), math.ldexp(pf, -el),
        math.ldexp(vf, et - el), math.ldexp(af, 2 * et - el), math.ldexp(j, 3 * et - el),
        math.ldexp(amax, 2 * et - el), math.ldexp(vmax, et - el),
    )  # fmt: skip
    back = (math.ldexp(t[0], et), math.ldexp(t[1], et), math.ldexp(t[2], et), math.ldexp(t[3], et),
            math.ldexp(t[4], et), math.ldexp(t[5], et), math.ldexp(t[6], et))  # fmt: skip
    return found, back, sign, math.ldexp(total, et)


@kernel
def _solve_unit(p0, v0, a0, pf, vf, af, j, amax, vmax) -> tuple[bool, tuple, float, float]:
    """The time-optimal profile of one problem: (found, segment durations [s], jerk sign, duration [s]).

    Every candidate of both directions (direction +1 first, then the order of :data:`FAMILIES`), in
    two rounds: the closed-form families first, whose shortest valid candidate bounds the duration, then
    the quartic families, solved only where they may hold a shorter candidate. Candidates are tried
    shortest first (ties: the lower slot, as a stable sort gives) until one reaches the target.
    """
    pd = pf - p0
    best_total, best_slot, best_t = INF, -1, ZERO7
    for stage in range(2):
        ranked = [(0.0, 0, ZERO7) for _ in range(0)]
        for first in (0, HALF):
            s = 1.0 if first == 0 else -1.0
            if stage == 0:
                _cheap(ranked, first, s * pd, s * v0, s * a0, s * vf, s * af, j, amax, vmax)
            else:
                _quartic_families(ranked, first, s * pd, s * v0, s * a0, s * vf, s * af, j, amax, best_total)
        tried = [False] * len(ranked)
        while True:
            k = -1
            for i in range(len(ranked)):
                if not tried[i] and (k < 0 or ranked[i][0] < ranked[k][0]
                                     or (ranked[i][0] == ranked[k][0] and ranked[i][1] < ranked[k][1])):  # fmt: skip
                    k = i
            if k < 0:
                break
            total, slot, t = ranked[k]
            if best_slot >= 0 and (total > best_total or (total == best_total and slot >= best_slot)):
                break
            tried[k] = True
            s = 1.0 if slot < HALF else -1.0
            if _passes(t, j, s * pd, s * v0, s * a0, s * vf, s * af, vmax, total):
                best_total, best_slot, best_t = total, slot, t
                break
    return best_slot >= 0, best_t, (1.0 if 0 <= best_slot < HALF else -1.0), best_total


@kernel
def solve_many(p0, v0, a0, pf, vf, af, j, amax, vmax, seg, sign, total) -> None:
    """:func:`solve` for N problems (1-D arrays), into ``seg`` (N, 7), ``sign`` (N,) and ``total`` (N,):
    NaN segments, sign +1 and an infinite duration where no profile was found."""
    for i in range(len(p0)):
        found, t, s, d = solve(p0[i], v0[i], a0[i], pf[i], vf[i], af[i], j[i], amax[i], vmax[i])
        for k in range(7):
            seg[i, k] = t[k] if found else NAN
        sign[i] = s if found else 1.0
        total[i] = d if found else INF
