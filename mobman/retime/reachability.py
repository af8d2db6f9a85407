"""Reachability analysis over a grid (TOPP-RA): the fastest piecewise-constant s'' under linear limits.

Unknowns per grid point i: x_i = s'^2 at s_i and u_i = s'' on [s_i, s_i+1]
(so x_i+1 = x_i + 2 ds_i u_i). Each constrained quantity f (an actuator
effort, the lateral force) is affine in (u, x), f = a u + b x + c, and is
kept within [lo, hi] at both ends of every interval (TOPP-RA's
"interpolation" discretisation: at s_i with x_i, at s_i+1 with
x_i + 2 ds_i u_i); speeds bound x alone (x_i <= xmax_i).

Each stage is a linear programme in two variables. It is solved exactly by
eliminating u (Fourier-Motzkin): every constraint with a non-zero u
coefficient is a line u <= U(x) or u >= L(x), and (u, x) is feasible exactly
when every L(x) <= every U(x), which are inequalities in x alone. The static
pairs (the stage's own constraints) are eliminated for all stages at once
with NumPy; the two lines of the next stage's controllable set
[lo', hi'] <= x + 2 ds u add one inequality per constraint per stage, a
small matrix product in the backward pass. The forward pass takes the
largest u at each stage (a minimum over lines), which keeps x_i+1 inside
the next controllable set: the greedy choice is time-optimal (Pham and
Pham, TOPP-RA, 2018).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mobman.errors import MobmanError

Arr = NDArray[np.float64]
TINY = 1e-12
"""A u or x coefficient below TINY times the constraint's magnitude counts as zero."""
SLACK = 1e-9
"""Relative slack when an interval of x is tested for emptiness."""
CHUNK = 256
"""Stages per block of the static elimination (bounds memory: CHUNK x G^2 pairs)."""


class RetimeError(MobmanError, ValueError):
    """A path cannot be retimed under the limits; the message names the actuator and the place."""


class StageInfeasible(RetimeError):
    """Stage ``stage`` has no feasible (s'', s'^2); ``function`` is the constraint found empty, or -1."""

    def __init__(self, message: str, stage: int, function: int = -1) -> None:
        super().__init__(message)
        self.stage = stage
        self.function = function


class Unbounded(RetimeError):
    """Nothing bounds s' at grid point ``stage`` (the path does not move there, or no limit acts)."""

    def __init__(self, message: str, stage: int) -> None:
        super().__init__(message)
        self.stage = stage


@dataclass(frozen=True)
class Reachability:
    """The solution of the grid problem.

    Attributes:
        x: (N,) s'^2 at the grid points; u: (N - 1,) s'' on each interval.
        controllable: (N, 2) the controllable sets [lo, hi] of x (backward pass).
        static: (N - 1, 2) the x interval each stage allows alone (its upper end is the
            maximum-velocity curve of the effort limits and speeds).
    """

    x: Arr
    u: Arr
    controllable: Arr
    static: Arr


def _lines(g: Arr, h: Arr, c: Arr, lo: Arr, hi: Arr) -> tuple[Arr, Arr, Arr, Arr, Arr]:
    """Constraints lo <= g u + h x + c <= hi as lines u in [pL + q x, pU + q x], and x-only bounds."""
    mag = np.abs(g) + np.abs(h) + np.abs(c) + np.where(np.isfinite(hi), np.abs(hi), 0.0)
    on_u = np.abs(g) > TINY * mag
    gs = np.where(on_u, g, 1.0)
    q = np.where(on_u, -h / gs, 0.0)
    top, bottom = (hi - c) / gs, (lo - c) / gs
    pu = np.where(on_u, np.where(g > 0, top, bottom), np.inf)
    pl = np.where(on_u, np.where(g > 0, bottom, top), -np.inf)
    # constraints that do not involve u: lo - c <= h x <= hi - c
    on_x = ~on_u & (np.abs(h) > TINY * mag)
    hs = np.where(on_x, h, 1.0)
    xa, xb = (lo - c) / hs, (hi - c) / hs
    x_hi = np.where(on_x, np.where(h > 0, xb, xa), np.inf)
    x_lo = np.where(on_x, np.where(h > 0, xa, xb), -np.inf)
    fixed = ~on_u & ~on_x  # c alone: must lie within [lo, hi]
    broken = fixed & ((c > hi + SLACK * mag) | (c < lo - SLACK * mag))
    x_lo = np.where(broken, np.inf, x_lo)
    return pu, pl, q, x_lo, x_hi


def _static(pu: Arr, pl: Arr, q: Arr) -> tuple[Arr, Arr]:
    """Per stage, the x interval where every L_j(x) <= U_k(x) (empty: lo = inf)."""
    n = len(q)
    lo, hi = np.full(n, -np.inf), np.full(n, np.inf)
    for start in range(0, n, CHUNK):
        sl = slice(start, start + CHUNK)
        cc = q[sl, :, None] - q[sl, None, :]  # (j: lower line, k: upper line)
        dd = pu[sl, None, :] - pl[sl, :, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = dd / cc
        hi[sl] = np.min(np.where(cc > 0, ratio, np.inf), axis=(1, 2))
        lo[sl] = np.max(np.where(cc < 0, ratio, -np.inf), axis=(1, 2))
        scale = np.abs(pu[sl, None, :]) + np.abs(pl[sl, :, None])
        gap = (cc == 0) & (dd < -SLACK * np.where(np.isfinite(scale), scale, 0.0))
        lo[sl] = np.where(gap.any(axis=(1, 2)), np.inf, lo[sl])
    return lo, hi


def static_upper(ds: Arr, a: Arr, b: Arr, c: Arr, lo: Arr, hi: Arr) -> Arr:
    """(N - 1,) the largest s'^2 each stage allows under these constraints alone (inf: none; as in
    :func:`solve_reachability`, whose arguments these are)."""
    ds2 = (2.0 * ds)[:, None]
    g = np.hstack([a[:-1], a[1:] + ds2 * b[1:]])
    pu, pl, q, _, x_hi = _lines(g, np.hstack([b[:-1], b[1:]]), np.hstack([c[:-1], c[1:]]), np.hstack([lo, lo]),
                                np.hstack([hi, hi]))  # fmt: skip
    _, s_hi = _static(pu, pl, q)
    return np.minimum(s_hi, np.min(x_hi, axis=1))


def solve_reachability(
    ds: Arr, a: Arr, b: Arr, c: Arr, lo: Arr, hi: Arr, xmax: Arr, x_start: float, x_end: float
) -> Reachability:
    """The fastest grid time law.

    Args:
        ds: (N - 1,) interval lengths [s of path].
        a, b, c: (N, F) the constrained quantities f = a s'' + b s'^2 + c at the grid points.
        lo, hi: (N - 1, F) their bounds on each interval (both ends), -inf/inf for none.
        xmax: (N,) upper bound of s'^2 from speed limits (inf for none).
        x_start, x_end: s'^2 at the ends.

    Raises:
        StageInfeasible: the first stage (from the end) whose set is empty.
        Unbounded: the first stage (from the end) where nothing bounds s'.
    """
    n = len(xmax)
    ds2 = (2.0 * ds)[:, None]
    # stage i: f at s_i with (u, x), and at s_i+1 with (u, x + 2 ds u)
    g = np.hstack([a[:-1], a[1:] + ds2 * b[1:]])
    h = np.hstack([b[:-1], b[1:]])
    cst = np.hstack([c[:-1], c[1:]])
    lo2, hi2 = np.hstack([lo, lo]), np.hstack([hi, hi])
    pu, pl, q, x_lo, x_hi = _lines(g, h, cst, lo2, hi2)
    s_lo, s_hi = _static(pu, pl, q)
    s_lo = np.maximum.reduce([s_lo, np.max(x_lo, axis=1), np.zeros(n - 1)])
    s_hi = np.minimum.reduce([s_hi, np.min(x_hi, axis=1), xmax[:-1]])
    # next-stage lines: x + 2 ds u in [lo', hi'], i.e. Ymax_k(x) = A_k + e_k x >= lo', Ymin_j(x) = B_j + e_j x <= hi'
    big_a, big_b, e = ds2 * pu, ds2 * pl, 1.0 + ds2 * q
    e = np.where(e == 0.0, 1e-300, e)
    # per stage, each constraint bounds x once from above and once from below (which, by the sign of e):
    # Ymax_k(x) >= lo' gives [-A/e, 1/e, 0] . [1, lo', hi'], Ymin_j(x) <= hi' gives [-B/e, 0, 1/e] . [1, lo', hi']
    inv, zero = 1.0 / e, np.zeros_like(e)
    with np.errstate(over="ignore", invalid="ignore"):  # e near 0: the bound is +-inf, as nan_to_num below makes it
        from_lo = np.stack([-big_a * inv, inv, zero], -1)
        from_hi = np.stack([-big_b * inv, zero, inv], -1)
    neg = (e < 0)[..., None]
    coef = np.concatenate([np.where(neg, from_lo, from_hi), np.where(neg, from_hi, from_lo)], axis=1)
    coef = np.nan_to_num(coef, nan=0.0, posinf=np.inf, neginf=-np.inf)
    gcount = g.shape[1]
    if not (0.0 <= x_end <= xmax[-1] * (1 + SLACK)):
        raise StageInfeasible(f"the end speed s'^2={x_end:g} exceeds the speed limit {xmax[-1]:g} there", n - 1)
    lows, highs = s_lo.tolist(), s_hi.tolist()
    k_lo, k_hi = [0.0] * n, [0.0] * n
    k_lo[-1] = k_hi[-1] = float(x_end)
    vec = np.ones(3)
    for i in range(n - 2, -1, -1):
        vec[1], vec[2] = k_lo[i + 1], k_hi[i + 1]
        r = coef[i] @ vec
        klo = max(lows[i], float(r[gcount:].max()))
        khi = min(highs[i], float(r[:gcount].min()))
        if not math.isfinite(khi):
            raise Unbounded(f"nothing bounds the speed at grid point {i}", i)
        if klo > khi + SLACK * max(1.0, abs(khi)):
            raise StageInfeasible(f"no feasible speed at grid point {i}", i)
        k_lo[i], k_hi[i] = klo, max(khi, klo)
    k_sets = np.array([k_lo, k_hi]).T
    if not (k_sets[0, 0] - SLACK * max(1.0, k_sets[0, 1]) <= x_start <= k_sets[0, 1] * (1 + SLACK) + SLACK):
        raise StageInfeasible(
            f"the start speed s'^2={x_start:g} is outside the controllable set [{k_sets[0, 0]:g}, {k_sets[0, 1]:g}]",
            0,
        )
    xs = [float(x_start)]
    for i in range(n - 1):
        nxt = min(float(np.min(big_a[i] + e[i] * xs[i])), k_hi[i + 1])
        xs.append(max(nxt, k_lo[i + 1]))
    x = np.array(xs)
    u = np.diff(x) / (2.0 * ds)
    return Reachability(x, u, k_sets, np.stack([s_lo, s_hi], -1))
