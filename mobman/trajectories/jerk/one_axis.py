"""One jerk-limited problem on Python floats: the batch planner's steps without arrays.

A single ``soft_motion`` call spent almost all of its time in NumPy's
per-call overhead (hundreds of array operations on arrays of one element).
Here the same candidates (:data:`mobman.trajectories.jerk.jerk_limited.FAMILIES`,
both directions), the same closed forms, the same Ferrari roots and Newton
steps, the same screening and the same shortest-first validation run on
floats with :mod:`math`, so that one problem gives the batch planner's
profile (tests compare both on thousands of random problems). Two rounds
keep the work down: the closed-form families first, then the quartic
families only where Budan-Fourier cannot rule out a shorter candidate.

The functions of :data:`KERNEL` are written in the subset of Python that
numba compiles (floats, ints and tuples; no None, dicts or sorting with a
key), and :mod:`mobman.trajectories.jerk.compiled` compiles this very source for
a process that plans many single problems. Until then, and where numba is
missing, they run as Python: a rest-to-rest call takes about 2 us, one with
boundary states about 80 us; compiled, about 2 us.
"""

from __future__ import annotations

import math
import time

from mobman.trajectories.jerk.jerk_limited import (
    FAMILIES,
    IMAG_RTOL,
    LIMIT_RTOL,
    PAIR_TOL,
    POLISH_STEPS,
    SMALL_RESOLVENT,
    TARGET_RTOL,
    WINDOW_RTOL,
)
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

NAN = math.nan
INF = math.inf
PATTERN = (1.0, 0.0, -1.0, 0.0, -1.0, 0.0, 1.0)
ZERO7 = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
HALF = sum(count for _, count in FAMILIES)
_FIRST = {}  # slot of each family's first candidate, direction +1
_k = 0
for _name, _count in FAMILIES:
    _FIRST[_name] = _k
    _k += _count
VEL, ACC0_ACC1, NONE, ONE_SEGMENT, ACC0, ACC1 = (_FIRST[name] for name, _ in FAMILIES)
Profile = tuple[tuple[float, ...], float, float]  # segment durations [s], jerk sign, duration [s]
cbrt = math.cbrt  # numba has no math.cbrt: mobman.trajectories.jerk.compiled puts NumPy's in its place


def rest_to_rest(d: float, j: float, a: float, v: float) -> tuple[float, ...]:
    """:func:`mobman.trajectories.seven_segment.rest_to_rest_segments` for one move d >= 0."""
    knee = a * a / j
    full = v * (v / a + a / j) if v >= knee else 2.0 * v * math.sqrt(v / j)
    cruise = d >= full
    if cruise:
        vp = v
    elif d >= 2.0 * a**3 / (j * j):
        vp = 0.5 * (-knee + math.sqrt(knee * knee + 4.0 * a * d))
    else:
        c = math.cbrt(d / 2.0)
        vp = math.cbrt(j) * (c * c)
    if vp >= knee:
        tj, ta = a / j, max(vp / a - a / j, 0.0)
    else:
        tj, ta = math.sqrt(vp / j), 0.0
    tv = max((d - full) / v, 0.0) if cruise else 0.0
    return tj, ta, tj, tv, tj, ta, tj


def quartic_roots(
    c0: float, c1: float, c2: float, c3: float, c4: float, lo: float, hi: float
) -> tuple[float, float, float, float]:
    """:func:`mobman.trajectories.jerk.jerk_limited.real_quartic_roots` for one quartic: its four roots in the
    order of Ferrari's formula, NaN for those that are complex or outside [lo, hi]."""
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


def _pair(dd: float, re: float) -> tuple[float, float]:
    """The two roots re +- sqrt(dd) / 2 of one quadratic factor; a pair this close to real is a double root."""
    width = 1 + abs(re)
    dd = max(dd, 0.0) + min(dd + PAIR_TOL * (width * width), 0.0)
    h = math.sqrt(dd) / 2 if dd >= 0 else NAN
    return re + h, re - h


def _biquadratic_pair(z: float, b4: float) -> tuple[float, float]:
    z = max(z, 0.0) + min(z + IMAG_RTOL**2, 0.0)
    y = math.sqrt(z) if z >= 0 else NAN
    return y - b4, -y - b4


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


def _half_to_cruise(dv: float, a_start: float, j: float, amax: float) -> tuple[float, float, float]:
    square = j * dv + a_start * a_start / 2
    peak = math.sqrt(square) if square >= 0 else NAN
    plateau = 0.0
    if peak > amax:
        peak = amax
        plateau = (dv - (2 * amax * amax - a_start * a_start) / (2 * j)) / amax
    return (peak - a_start) / j, plateau, peak / j


def _screen(t: tuple, a0: float, j: float, amax: float) -> float:
    """:func:`mobman.trajectories.jerk.jerk_limited._screen` for one candidate (its seven segment durations,
    0.0 for those its family leaves empty): its duration, or -1.0 when it is ruled out."""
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


def _clamped(t: tuple) -> tuple:
    """The screened durations: slightly negative ones (rounding) set to zero."""
    return (max(t[0], 0.0), max(t[1], 0.0), max(t[2], 0.0), max(t[3], 0.0), max(t[4], 0.0), max(t[5], 0.0),
            max(t[6], 0.0))  # fmt: skip


def _rank(ranked: list, slot: int, t: tuple, a0: float, j: float, amax: float) -> None:
    """Screen one candidate and keep it as (duration, slot, durations) if it may be valid."""
    total = _screen(t, a0, j, amax)
    if total >= 0.0:
        ranked.append((total, slot, _clamped(t)))


def _coast(p: float, v: float, a: float, h: float) -> tuple[float, float, float]:
    return p + v * h + a * h * h / 2, v + a * h, a


def _jerk(p: float, v: float, a: float, h: float, jk: float) -> tuple[float, float, float]:
    return p + v * h + a * h * h / 2 + jk * h * h * h / 6, v + a * h + jk * h * h / 2, a + jk * h


def _braking(t1, t2, t3, t5, t6, t7, j, v0, a0) -> float:
    """:func:`mobman.trajectories.jerk.jerk_limited.braking_position` on floats, the same steps in the same order."""
    p, v, a = _jerk(0.0, v0, a0, t1, j)
    p, v, a = _coast(p, v, a, t2)
    p, v, a = _jerk(p, v, a, t3, -j)
    p, v, a = _jerk(p, v, a, t5, -j)
    p, v, a = _coast(p, v, a, t6)
    p, v, a = _jerk(p, v, a, t7, j)
    return p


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
                continue  # its peak speed clearly exceeds V (as in the batch planner)
            w2 = acc0_acc1_second_plateau(w1, v0, a0, vf, af, j, amax)
            t = ((amax - a0) / j, w1, 2 * amax / j, 0.0, 0.0, w2, (af + amax) / j)
            _rank(ranked, first + ACC0_ACC1 + n, t, a0, j, amax)
    single = ((af - a0) / j, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    total = _screen(single, a0, j, amax)  # the shortest candidate and rarely valid: checked in full here
    if total >= 0.0 and _passes(_clamped(single), j, pd, v0, a0, vf, af, vmax, total):
        ranked.append((total, first + ONE_SEGMENT, _clamped(single)))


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


def _may_have_root(coeffs: tuple, lo: float, hi: float) -> bool:
    """False when Budan-Fourier rules out a root of the quartic in (lo, hi].

    A complex pair close to the real axis inside the interval counts as roots as well (the sign changes
    at the ends are continuous in the coefficients), so no near-double root that the batch planner
    takes as real is ruled out.
    """
    c0, c1, c2, c3, c4 = coeffs
    return hi > lo and _sign_changes(c0, c1, c2, c3, c4, lo) != _sign_changes(c0, c1, c2, c3, c4, hi)


def _roots(coeffs: tuple, window: float) -> tuple[float, float, float, float]:
    c0, c1, c2, c3, c4 = coeffs
    return quartic_roots(c0, c1, c2, c3, c4, 0.0, window)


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
                continue  # (y == 0: the first segment divides by y, no candidate; NaN in the batch planner)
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


def _passes(t, j, pd, v0, a0, vf, af, vmax, total) -> bool:
    """:func:`mobman.trajectories.jerk.jerk_limited._passes` for one candidate."""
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


def _reaches(p, v, a, pd, v0, a0, vf, af, j, total) -> bool:
    """:func:`mobman.trajectories.jerk.jerk_limited._reaches` on floats: the end state (p, v, a), from position
    0, is (pd, vf, af) up to rounding on each quantity's own scale over the profile."""
    v_scale = abs(v0) + abs(vf) + (abs(a0) + abs(af)) * total + j * total * total
    p_scale = abs(pd) + v_scale * total
    a_scale = abs(a0) + abs(af) + j * total
    return (
        abs(p - pd) <= TARGET_RTOL * p_scale + 1e-300
        and abs(v - vf) <= TARGET_RTOL * v_scale + 1e-300
        and abs(a - af) <= TARGET_RTOL * a_scale + 1e-300
    )


def units(j: float, amax: float) -> tuple[int, int]:
    """Exponents (et, el) of the time unit 2^et ~ A/J [s] and the length unit 2^el ~ A (A/J)^2 in which
    the problem has jerk and acceleration bounds in [0.5, 1).

    The solvers work in these units: their quartic coefficients go as J^4, which under- or overflows for
    bounds far from 1 (1e-99 gave a division by zero), and powers of two scale exactly.
    """
    ea, ej = math.frexp(amax)[1], math.frexp(j)[1]
    et = ea - ej
    return et, ea + 2 * et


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


def _solve_unit(p0, v0, a0, pf, vf, af, j, amax, vmax) -> tuple[bool, tuple, float, float]:
    """The time-optimal profile of one problem: (found, segment durations [s], jerk sign, duration [s]).

    Same candidates, order and tie-break as :func:`mobman.trajectories.jerk.jerk_limited.time_optimal`, in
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


def solve_many(p0, v0, a0, pf, vf, af, j, amax, vmax, seg, sign, total) -> None:
    """:func:`solve` for N problems (1-D arrays), into ``seg`` (N, 7), ``sign`` (N,) and ``total`` (N,):
    NaN segments, sign +1 and an infinite duration where no profile was found (as the batch planner)."""
    for i in range(len(p0)):
        found, t, s, d = solve(p0[i], v0[i], a0[i], pf[i], vf[i], af[i], j[i], amax[i], vmax[i])
        for k in range(7):
            seg[i, k] = t[k] if found else NAN
        sign[i] = s if found else 1.0
        total[i] = d if found else INF


def time_optimal(
    p0: float, v0: float, a0: float, pf: float, vf: float, af: float, jmax: float, amax: float, vmax: float
) -> Profile | None:
    """The time-optimal profile of one problem: (segment durations [s], jerk sign, duration [s]), or None.

    Planned by the compiled :func:`solve` once the process has loaded it, else by :func:`solve` in Python,
    whose time counts towards loading the compiled one (:func:`mobman.trajectories.jerk.compiled.spent`).
    """
    if _solve is not solve:
        found, t, sign, total = _solve(p0, v0, a0, pf, vf, af, jmax, amax, vmax)
    else:
        start = time.perf_counter()
        found, t, sign, total = solve(p0, v0, a0, pf, vf, af, jmax, amax, vmax)
        from mobman.trajectories.jerk import compiled

        compiled.spent(time.perf_counter() - start)
    return (t, sign, total) if found else None


KERNEL = (
    quartic_roots, _small_resolvent_root, _pair, _biquadratic_pair, _polish, _half_to_cruise, _screen, _clamped,
    _rank, _coast, _jerk, _braking, _cheap, _sign_changes, _may_have_root, _roots, _quartic_families, _passes,
    _reaches, units, solve, _solve_unit, solve_many,
    none_quartic, none_first_segment, acc0_quartic, acc0_plateau, acc1_quartic, acc1_plateau,
    acc0_acc1_quadratic, acc0_acc1_second_plateau, depressed_quartic, resolvent, resolvent_at,
)  # fmt: skip
"""The functions :mod:`mobman.trajectories.jerk.compiled` compiles, callees included."""
_solve = solve  # the compiled solve once a process has loaded it (mobman.trajectories.jerk.compiled)
