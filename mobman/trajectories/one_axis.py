"""One jerk-limited problem on Python floats: the batch planner's steps without arrays.

A single ``soft_motion`` call spent almost all of its time in NumPy's
per-call overhead (hundreds of array operations on arrays of one element).
Here the same candidates (:data:`mobman.trajectories.jerk_limited.FAMILIES`,
both directions), the same closed forms, the same Ferrari roots and Newton
steps, the same screening and the same shortest-first validation run on
floats with :mod:`math`, so that one problem gives the batch planner's
profile (tests compare both on thousands of random problems). Two rounds
keep the work down: the closed-form families first, then the quartic
families only where Budan-Fourier cannot rule out a shorter candidate.

Pure Python rather than a JIT: numba is not a dependency, its import alone
(about half a second) and the first-call compilation of these functions
(seconds, or a cache to keep valid) would be paid by every ``mobman`` run
that plans one motion, far more than the single calls of such a run cost
(a rest-to-rest call takes about 2 us, one with boundary states about
80 us). Reaching ruckig's 1-2 us with boundary states needs compiled code.
"""

from __future__ import annotations

import math

from mobman.trajectories import profile_polynomials as poly
from mobman.trajectories.jerk_limited import (
    FAMILIES,
    IMAG_RTOL,
    LIMIT_RTOL,
    PAIR_TOL,
    POLISH_STEPS,
    TARGET_RTOL,
    WINDOW_RTOL,
    braking_position,
)

NAN = math.nan
PATTERN = (1.0, 0.0, -1.0, 0.0, -1.0, 0.0, 1.0)
HALF = sum(count for _, count in FAMILIES)
_FIRST = {}  # slot of each family's first candidate, direction +1
_k = 0
for _name, _count in FAMILIES:
    _FIRST[_name] = _k
    _k += _count
Profile = tuple[tuple[float, ...], float, float]  # segment durations [s], jerk sign, duration [s]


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


def quartic_roots(c0: float, c1: float, c2: float, c3: float, c4: float, lo: float, hi: float) -> list:
    """:func:`mobman.trajectories.jerk_limited.real_quartic_roots` for one quartic: [(root number, root)]."""
    b4 = c1 / c0 / 4
    c, d, e = c2 / c0, c3 / c0, c4 / c0
    bb = b4 * b4
    p = c - 6 * bb
    q = d - 2 * c * b4 + 8 * bb * b4
    r = e - d * b4 + c * bb - 3 * bb * bb
    P = -p * p / 12 - r
    Q = -p * p * p / 108 + p * r / 3 - q * q / 8
    disc = Q * Q / 4 + P * P * P / 27
    if disc > 0:
        cb = math.cbrt(-Q / 2 - math.copysign(math.sqrt(disc), Q))
        u = cb - P / (3 * cb) if cb != 0 else 0.0
    elif P < 0:
        u = 2 * math.sqrt(-P / 3) * math.cos(math.acos(min(max(1.5 * Q / P * math.sqrt(-3 / P), -1.0), 1.0)) / 3)
    else:
        u = 0.0
    if not math.isfinite(u):
        u = 0.0
    m = u - p / 3
    c3r, d3r = p * p / 4 - r, -q * q / 8
    g = ((m + p) * m + c3r) * m + d3r  # one Newton step on the resolvent
    dg = (3 * m + 2 * p) * m + c3r
    if dg != 0:
        step = g / dg
        if math.isfinite(step):
            m = m - step
    found = []
    if m > 0:
        s = math.sqrt(2 * m)
        base, lin, half = 2 * p + 2 * m, 2 * q / s, s / 2
        for dd, re in ((-(base + lin), half - b4), (-(base - lin), -half - b4)):
            width = 1 + abs(re)
            dd = max(dd, 0.0) + min(dd + PAIR_TOL * (width * width), 0.0)
            h = math.sqrt(dd) / 2 if dd >= 0 else NAN
            found += [re + h, re - h]
    else:
        quad = p * p - 4 * r
        sq = math.sqrt(quad) if quad >= 0 else NAN
        for s1 in (1.0, -1.0):
            z = (-p + s1 * sq) / 2
            z = max(z, 0.0) + min(z + IMAG_RTOL**2, 0.0)
            y = math.sqrt(z) if z >= 0 else NAN
            found += [y - b4, -y - b4]
    margin = WINDOW_RTOL * (1 + abs(lo) + abs(hi))
    low, high = lo - margin, hi + margin
    out = []
    for which, x in enumerate(found):
        if not low <= x <= high:  # False for NaN
            continue
        for _ in range(POLISH_STEPS):
            f = (((c0 * x + c1) * x + c2) * x + c3) * x + c4
            df = ((4 * c0 * x + 3 * c1) * x + 2 * c2) * x + c3
            if df != 0:
                step = f / df
                if math.isfinite(step):
                    x = x - step
        out.append((which, x))
    return out


def _half_to_cruise(dv: float, a_start: float, j: float, amax: float) -> tuple[float, float, float]:
    square = j * dv + a_start * a_start / 2
    peak = math.sqrt(square) if square >= 0 else NAN
    plateau = 0.0
    if peak > amax:
        peak = amax
        plateau = (dv - (2 * amax * amax - a_start * a_start) / (2 * j)) / amax
    return (peak - a_start) / j, plateau, peak / j


def _screen(columns: tuple, a0: float, j: float, amax: float) -> tuple | None:
    """:func:`mobman.trajectories.jerk_limited._screen` for one candidate: (total, durations) or None."""
    size = 0.0
    for c in columns:
        if c is not None:
            size = size + abs(c)
    tol = 1e-12 * (1.0 + size)
    total = 0.0
    acc = a0
    limit = amax * (1 + LIMIT_RTOL)
    out = [0.0] * 7
    for k, c in enumerate(columns):
        if c is None:
            continue
        if not c >= -tol:  # also NaN
            return None
        c = max(c, 0.0)
        out[k] = c
        total = total + c
        if PATTERN[k] != 0.0:
            acc = acc + (PATTERN[k] * j) * c
            if not abs(acc) <= limit:
                return None
    return total, out


def _cheap(pd: float, v0: float, a0: float, vf: float, af: float, j: float, amax: float, vmax: float) -> list:
    """Closed-form candidates of direction s = +1 (VEL, ACC0_ACC1, ONE_SEGMENT): [(slot, segment durations)]."""
    t1, t2, t3 = _half_to_cruise(vmax - v0, a0, j, amax)
    t7, t6, t5 = _half_to_cruise(vmax - vf, -af, j, amax)
    p_end = braking_position(t1, t2, t3, t5, t6, t7, j, v0, a0)
    out: list[tuple[int, tuple]] = [(_FIRST["VEL"], (t1, t2, t3, (pd - p_end) / vmax, t5, t6, t7))]
    qa, qb, qc = poly.acc0_acc1_quadratic(pd, v0, a0, vf, af, j, amax)
    disc = qb * qb - 4 * qa * qc
    if disc < 0 and disc > -1e-12 * (qb * qb + abs(4 * qa * qc)):
        disc = 0.0
    if disc >= 0:
        sq = math.sqrt(disc)
        t1 = (amax - a0) / j
        v1 = v0 + a0 * t1 + j * t1 * t1 / 2
        for n, w1 in enumerate(((-qb + sq) / (2 * qa), (-qb - sq) / (2 * qa))):
            if v1 + amax * w1 + amax * amax / (2 * j) > vmax * (1 + 2 * LIMIT_RTOL):
                continue  # its peak speed clearly exceeds V (as in the batch planner)
            w2 = poly.acc0_acc1_second_plateau(w1, v0, a0, vf, af, j, amax)
            plateaus = ((amax - a0) / j, w1, 2 * amax / j, None, None, w2, (af + amax) / j)
            out.append((_FIRST["ACC0_ACC1"] + n, plateaus))
    single = ((af - a0) / j, None, None, None, None, None, None)
    screened = _screen(single, a0, j, amax)  # the shortest candidate and rarely valid: checked in full here
    if screened is not None and _passes(screened[1], j, pd, v0, a0, vf, af, vmax, screened[0]):
        out.append((_FIRST["ONE_SEGMENT"], single))
    return out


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


def _may_have_root(coeffs: tuple[float, float, float, float, float], lo: float, hi: float) -> bool:
    """False when Budan-Fourier rules out a root of the quartic in (lo, hi].

    A complex pair close to the real axis inside the interval counts as roots as well (the sign changes
    at the ends are continuous in the coefficients), so no near-double root that the batch planner
    takes as real is ruled out.
    """
    return hi > lo and _sign_changes(*coeffs, lo) != _sign_changes(*coeffs, hi)


def _quartic_families(pd, v0, a0, vf, af, j, amax, bound) -> list:
    """Quartic candidates of direction s = +1 (NONE, ACC0, ACC1) that may be shorter than ``bound`` [s].

    A family is solved only where Budan-Fourier cannot rule out a root whose candidate would be shorter:
    NONE lasts 2 y + (af - a0)/J, ACC0 at least that (its plateau w >= 0), ACC1 at least
    2 x + (a0 + af + 2 A)/J.
    """
    out = []
    window = 2 * amax / j
    margin = 2 * WINDOW_RTOL * (1 + window)
    slack = WINDOW_RTOL * (1 + abs(bound)) if math.isfinite(bound) else 0.0
    lo = -margin
    reach = min(window, (bound - (af - a0) / j) / 2 + slack) + margin  # NONE and ACC0
    coeffs = poly.none_quartic(pd, v0, a0, vf, af, j)
    if _may_have_root(coeffs, lo, reach):
        for n, y in quartic_roots(*coeffs, 0.0, window):
            if y == 0:
                continue  # the first segment divides by y: no candidate (NaN in the batch planner)
            x = poly.none_first_segment(y, v0, a0, vf, af, j)
            out.append((_FIRST["NONE"] + n, (x, None, y, None, None, None, (af - a0) / j - x + y)))
    coeffs = poly.acc0_quartic(pd, v0, a0, vf, af, j, amax)
    if _may_have_root(coeffs, lo, reach):
        for n, y in quartic_roots(*coeffs, 0.0, window):
            w = poly.acc0_plateau(y, v0, a0, vf, af, j, amax)
            out.append((_FIRST["ACC0"] + n, ((amax - a0) / j, w, y, None, None, None, y + (af - amax) / j)))
    coeffs = poly.acc1_quartic(pd, v0, a0, vf, af, j, amax)
    reach = min(window, (bound - (a0 + af + 2 * amax) / j) / 2 + slack) + margin
    if _may_have_root(coeffs, lo, reach):
        for n, x in quartic_roots(*coeffs, 0.0, window):
            w = poly.acc1_plateau(x, v0, a0, vf, af, j, amax)
            out.append((_FIRST["ACC1"] + n, (x, None, x + (a0 + amax) / j, None, None, w, (af + amax) / j)))
    return out


def _passes(t, j, pd, v0, a0, vf, af, vmax, total) -> bool:
    """:func:`mobman.trajectories.jerk_limited._passes` for one candidate."""
    p, v, a = 0.0, v0, a0
    peak = abs(v)
    for k in range(7):
        h = t[k]
        if PATTERN[k] == 0.0:
            p = p + v * h + a * h * h / 2
            v = v + a * h
        else:
            jk = PATTERN[k] * j
            hz = -a / jk
            if 0 < hz < h:
                peak = max(peak, abs(v + a * hz + jk * hz * hz / 2))
            p = p + v * h + a * h * h / 2 + jk * h * h * h / 6
            v = v + a * h + jk * h * h / 2
            a = a + jk * h
        peak = max(peak, abs(v))
    v_scale = abs(v0) + abs(vf) + (abs(a0) + abs(af)) * total + j * total * total
    p_scale = abs(pd) + v_scale * total
    a_scale = abs(a0) + abs(af) + j * total
    return (
        abs(p - pd) <= TARGET_RTOL * p_scale + 1e-300
        and abs(v - vf) <= TARGET_RTOL * v_scale + 1e-300
        and abs(a - af) <= TARGET_RTOL * a_scale + 1e-300
        and peak <= vmax * (1 + LIMIT_RTOL)
    )


def time_optimal(
    p0: float, v0: float, a0: float, pf: float, vf: float, af: float, jmax: float, amax: float, vmax: float
) -> Profile | None:
    """The time-optimal profile of one problem: (segment durations [s], jerk sign, duration [s]), or None.

    Same candidates, order and tie-break as :func:`mobman.trajectories.jerk_limited.time_optimal`, in
    two rounds: the closed-form families first, whose shortest valid candidate bounds the duration, then
    the quartic families, solved only where they may hold a shorter candidate.
    """
    pd = pf - p0
    mirrored = ((0, (pd, v0, a0, vf, af)), (HALF, (-pd, -v0, -a0, -vf, -af)))
    best = None  # (total, slot, durations)
    for stage in (0, 1):
        ranked = []
        for first, args in mirrored:
            if stage == 0:
                found = _cheap(*args, jmax, amax, vmax)
            else:
                found = _quartic_families(*args, jmax, amax, best[0] if best else math.inf)
            for slot, columns in found:
                screened = _screen(columns, args[2], jmax, amax)
                if screened is not None:
                    ranked.append((screened[0], first + slot, screened[1], args))
        ranked.sort(key=lambda c: (c[0], c[1]))
        for total, slot, t, args in ranked:
            if best is not None and (total, slot) >= best[:2]:
                break
            if _passes(t, jmax, *args, vmax, total):
                best = (total, slot, t)
                break
    if best is None:
        return None
    return tuple(best[2]), (1.0 if best[1] < HALF else -1.0), best[0]
