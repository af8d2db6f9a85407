"""Jerk-bounded retiming beyond uniform scaling: sequential linear programming on a smooth time law.

The time law is x(s) = s'^2, a cubic B-spline in s (C^2), so that

    s'' = x_s / 2,   s''' = x_ss sqrt(x) / 2,

and every actuator's jerk along the path (q_s, q_ss, q_sss its path
derivatives; the wheels' from their rates) is

    q''' = q_sss s'^3 + 3 q_ss s' s'' + q_s s''' = sqrt(x) (q_sss x + 3/2 q_ss x_s + 1/2 q_s x_ss),

bounded, unlike a TOPP-RA law whose s'' jumps. The efforts, speeds and
ground rows are linear in (x_s, x) and so in the spline's coefficients; the
jerk is not (the sqrt(x) factor), and neither is the duration
T = int ds / sqrt(x). Each iteration solves the linear programme of their
first-order expansions about the current law (HiGHS, via
``scipy.optimize.linprog``) inside a trust region, and accepts the step only
if the true constraints hold at the evaluation points and T decreases; else
the region shrinks. The start is the uniform scaling within the same limits
(x = k^2), feasible by construction, so every accepted law is feasible and no
slower than it. The boundary speeds stay s' = k (those of the uniform scaling).

The jerk limits are the scenario's: each actuator's peak |jerk| in the
scenario's own motion (a soft-motion joint's jmax; for the wheels and the
other joints, the jerk the motion the user gave already has). Wheel path
derivatives q_sss come from central differences of the exact q_ss (step
:data:`FD_STEP` of the path length).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import BSpline, CubicHermiteSpline
from scipy.optimize import linprog

from mobman.motion import Motion
from mobman.retime.ground import GroundOptions, GroundPath
from mobman.retime.limits import RetimeLimits
from mobman.retime.optimal import ground_for, output_times, retimed_motion
from mobman.retime.path import GeometricPath, PathCoefficients, path_coefficients
from mobman.retime.reachability import RetimeError
from mobman.robot.kinematics import wheel_accelerations, wheel_rates
from mobman.robot.robot import Robot

Arr = NDArray[np.float64]
SPANS = 40
"""Knot spans of the B-spline x(s)."""
PER_SPAN = 4
"""Evaluation points per knot span of the linear programmes."""
CHECK = 10
"""The final check samples the path this many times more densely than the evaluation points."""
ITERATIONS = 60
"""Most linear programmes per round."""
ROUNDS = 4
"""Rounds of constraint generation (check samples the law breaks join the programme's)."""
LP_BACKOFF = 1e-6
"""Fraction of every limit the linear programmes keep free (HiGHS keeps its rows to about 1e-7)."""
FD_STEP = 1e-5
"""Central-difference step for the wheels' q_sss, as a fraction of the path length."""
JERK_RTOL = 1e-6
"""Relative excess of a jerk over its limit that counts as a violation on the check samples."""


@dataclass(frozen=True)
class JerkTerms:
    """Path derivatives of every actuator (wheels, then arm joints) at s: q_s, q_ss, q_sss, each (n, m)."""

    qs: Arr
    qss: Arr
    qsss: Arr


def jerk_terms(robot: Robot, path: GeometricPath, s: Arr) -> JerkTerms:
    """q_s, q_ss, q_sss of the wheels (rolling angles) and the arm joints at path points ``s`` [s].

    A differential drive's only (its wheel rates of Eq. (2)); another base is a :class:`RetimeError`.
    """
    if not robot.is_differential:
        raise RetimeError(f"the jerk-bounded retiming supports the differential drive only, not a {robot.base_kind} "
                          "base (its wheels' jerks along the path are the differential drive's)")  # fmt: skip
    r, b = robot.wheels[0].radius, robot.track

    def wheels(points: Arr) -> tuple[Motion, Arr, Arr]:
        values, inverse = np.unique(np.clip(points, 0.0, path.length), return_inverse=True)  # samples must increase
        m = path.sample(values)
        phi = m.q[:, 2]
        rate = wheel_rates(phi, m.q_dot[:, :3], r=r, b=b)
        acc = wheel_accelerations(phi, m.q_dot[:, :3], m.q_ddot[:, :3], r=r, b=b)
        return m, rate[inverse], acc[inverse]

    m = path.sample(s)
    _, rate, acc = wheels(s)
    h = FD_STEP * path.length
    lo, hi = np.maximum(s - h, 0.0), np.minimum(s + h, path.length)
    _, _, acc_lo = wheels(lo)
    _, _, acc_hi = wheels(hi)
    wheel_jerk = (acc_hi - acc_lo) / (hi - lo)[:, None]
    return JerkTerms(
        np.hstack([rate, m.q_dot[:, 3:]]), np.hstack([acc, m.q_ddot[:, 3:]]), np.hstack([wheel_jerk, m.joint_jerk])
    )


def scenario_jerk_limits(terms: JerkTerms) -> Arr:
    """(m,) each actuator's peak |q_sss| along the path: its peak jerk in the original motion (s = t) [rad/s^3].

    inf for an actuator that does not move (no jerk to bound).
    """
    peak = np.max(np.abs(terms.qsss), axis=0)
    moving = np.max(np.abs(terms.qs), axis=0) > 1e-9 * max(float(np.max(np.abs(terms.qs))), 1e-300)
    return np.where(moving & (peak > 0), peak, np.inf)


@dataclass(frozen=True)
class JerkBounded:
    """The jerk-bounded time law found by sequential linear programming.

    Attributes:
        duration: its duration [s]; start_duration: the uniform scaling's it started from [s].
        k: the uniform scaling's factor (the boundary speeds s' = k).
        jerk_limits: (m,) [rad/s^3 or m/s^3] per actuator (inf: not bounded); peak_jerk: (m,) on the check samples.
        iterations: linear programmes solved; accepted: steps taken.
        violations: what the law breaks on the check samples (empty: nothing).
        s, x: the law on the check samples (s'^2 at s); t_law: the times at s [s].
        knots, coef: the cubic B-spline x(s); motion: sampled every dt from 0.
    """

    duration: float
    start_duration: float
    k: float
    jerk_limits: Arr
    peak_jerk: Arr
    iterations: int
    accepted: int
    violations: tuple[str, ...]
    s: Arr
    x: Arr
    t_law: Arr
    knots: Arr
    coef: Arr
    motion: Motion

    def motion_at(self, path: GeometricPath, t: Arr) -> Motion:
        """The law's motion at times ``t`` [s] (:func:`law_motion`)."""
        return law_motion(path, self.knots, self.coef, self.s, self.t_law, np.asarray(t, dtype=float))


def law_motion(path: GeometricPath, knots: Arr, coef: Arr, s: Arr, t_law: Arr, t: Arr) -> Motion:
    """The motion of the spline law x(s) (``coef`` on ``knots``) at times ``t``; ``t_law``: the times at ``s``.

    s(t) is the cubic Hermite interpolation of (t_law, s) with the exact slopes s' = sqrt(x); then q(s) with
    s' = sqrt(x(s)), s'' = x_s / 2 and the third derivative x_ss sqrt(x) / 2.
    """
    s_out = np.clip(CubicHermiteSpline(t_law, s, np.sqrt(_basis(knots, len(coef), s)[0] @ coef))(t), 0.0,
                    path.length)  # fmt: skip
    xo, xso, xsso = (np.nan_to_num(b) @ coef for b in _basis(knots, len(coef), s_out))
    sd = np.sqrt(np.maximum(xo, 0.0))
    return retimed_motion(path, t, s_out, sd, 0.5 * xso, 0.5 * xsso * sd)


@dataclass(frozen=True)
class _Samples:
    """Everything the programme needs at a set of path points."""

    s: Arr
    basis: tuple[Arr, Arr, Arr]  # B, B_s, B_ss: (n, n_coef)
    co: PathCoefficients
    terms: JerkTerms
    ground: GroundPath | None


def _basis(knots: Arr, n_coef: int, s: Arr) -> tuple[Arr, Arr, Arr]:
    eye = np.eye(n_coef)
    spline = BSpline(knots, eye, 3, extrapolate=False)
    return spline(s), spline(s, nu=1), spline(s, nu=2)


def _samples(robot: Robot, path: GeometricPath, knots: Arr, n_coef: int, s: Arr,
             ground: GroundOptions | None) -> _Samples:  # fmt: skip
    co = path_coefficients(robot, path.sample(s))
    rows, _ = ground_for(robot, co, ground)
    basis = tuple(np.nan_to_num(b) for b in _basis(knots, n_coef, s))
    return _Samples(s, basis, co, jerk_terms(robot, path, s), rows)  # type: ignore[arg-type]


def _evaluate(sm: _Samples, coef: Arr, limits: RetimeLimits, jerk: Arr) -> tuple[Arr, Arr, Arr, Arr]:
    """Excess of every constraint at the samples (<= 0: kept): efforts, speeds, ground rows, jerks (relative)."""
    b0, b1, b2 = sm.basis
    x, xs, xss = b0 @ coef, b1 @ coef, b2 @ coef
    u = 0.5 * xs
    co = sm.co
    eff = co.a * u[:, None] + co.b * x[:, None] + co.c
    bounds = limits.bounds
    with np.errstate(invalid="ignore", divide="ignore"):
        e_ex = np.where(np.isfinite(bounds), np.abs(eff) / bounds - 1.0, -1.0)
        v_ex = np.where(np.isfinite(limits.velocity), np.abs(co.w) * np.sqrt(np.maximum(x, 0))[:, None]
                        / limits.velocity - 1.0, -1.0)  # fmt: skip
    if sm.ground is not None:
        y = sm.ground.ya * u[:, None] + sm.ground.yb * x[:, None] + sm.ground.yc
        g_ex = sm.ground.exact_rows(y)
    else:
        g_ex = np.zeros((len(x), 0))
    t = sm.terms
    root = np.sqrt(np.maximum(x, 0.0))[:, None]
    j = root * (t.qsss * x[:, None] + 1.5 * t.qss * xs[:, None] + 0.5 * t.qs * xss[:, None])
    with np.errstate(invalid="ignore", divide="ignore"):
        j_ex = np.where(np.isfinite(jerk), np.abs(j) / jerk - 1.0, -1.0)
    return e_ex, v_ex, g_ex, j_ex


def _duration(s: Arr, x: Arr) -> float:
    """int ds / sqrt(x) by the trapezoid rule on the samples [s]."""
    return float(np.sum(np.diff(s) * 0.5 * (1.0 / np.sqrt(x[1:]) + 1.0 / np.sqrt(x[:-1]))))


def _programme(sm: _Samples, coef: Arr, limits: RetimeLimits, jerk: Arr, radius: float, backoff: Arr) -> Arr | None:
    """The step d of the linear programme about ``coef`` (None: no solution).

    ``backoff`` (m,): the fraction of each actuator's jerk limit kept free, where an earlier step's true jerk
    overshot its linearisation (never below the current jerk, so the programme stays feasible).
    """
    b0, b1, b2 = sm.basis
    x, xs, xss = b0 @ coef, b1 @ coef, b2 @ coef
    co = sm.co
    rows, rhs = [], []
    keep = np.flatnonzero(np.isfinite(limits.bounds))
    for k in keep:  # a (B_s / 2) + b B: the effort's change; |f + df| <= bound
        m = 0.5 * co.a[:, k, None] * b1 + co.b[:, k, None] * b0
        f = co.a[:, k] * 0.5 * xs + co.b[:, k] * x + co.c[:, k]
        bound = np.maximum(limits.bounds[k] * (1 - LP_BACKOFF), np.abs(f))  # HiGHS keeps rows to ~1e-7
        rows += [m, -m]
        rhs += [bound - f, bound + f]
    for k in np.flatnonzero(np.isfinite(limits.velocity)):  # w^2 x <= V^2
        rows.append(co.w[:, k, None] ** 2 * b0)
        top = np.maximum(limits.velocity[k] ** 2 * (1 - LP_BACKOFF), co.w[:, k] ** 2 * x)
        rhs.append(top - co.w[:, k] ** 2 * x)
    if sm.ground is not None:
        g = sm.ground
        u = 0.5 * xs
        share = g.share(g.ya * u[:, None] + g.yb * x[:, None] + g.yc)
        mat = g.matrix(share)
        ra, rb, rc = (np.einsum("nry,ny->nr", mat, y) for y in (g.ya, g.yb, g.yc))
        value = ra * u[:, None] + rb * x[:, None] + rc
        for r in range(ra.shape[1]):
            rows.append(0.5 * ra[:, r, None] * b1 + rb[:, r, None] * b0)
            rhs.append(np.maximum(-LP_BACKOFF * np.abs(rc[:, r]), value[:, r]) - value[:, r])
    t = sm.terms
    root = np.sqrt(x)[:, None]
    poly = t.qsss * x[:, None] + 1.5 * t.qss * xs[:, None] + 0.5 * t.qs * xss[:, None]
    j = root * poly
    for k in np.flatnonzero(np.isfinite(jerk)):  # dj = poly / (2 sqrt x) dx + sqrt x (q_sss dx + 3/2 q_ss dx_s + ...)
        dj = (poly[:, k] / (2.0 * root[:, 0]) + root[:, 0] * t.qsss[:, k])[:, None] * b0 + root * (
            1.5 * t.qss[:, k, None] * b1 + 0.5 * t.qs[:, k, None] * b2
        )
        lim = np.maximum(jerk[k] * (1.0 - LP_BACKOFF - backoff[k]), np.abs(j[:, k]))
        rows += [dj, -dj]
        rhs += [lim - j[:, k], lim + j[:, k]]
    floor = 1e-3 * float(np.min(x))
    rows.append(-b0)  # x stays positive (s' > 0: the motion never stops in between)
    rhs.append(x - floor)
    a_ub = np.vstack(rows)
    b_ub = np.concatenate(rhs)
    weight = 0.5 * np.diff(sm.s)
    inv = x**-1.5
    grad = -0.5 * (np.append(weight, 0.0) * inv + np.append(0.0, weight) * inv) @ b0  # dT/dcoef
    n = len(coef)
    bounds = [(-radius, radius)] * n
    bounds[0] = bounds[-1] = (0.0, 0.0)  # the boundary speeds stay those of the uniform scaling
    res = linprog(grad, A_ub=a_ub, b_ub=b_ub, bounds=bounds, method="highs")
    return res.x if res.status == 0 else None


def _slp(ev: _Samples, start: Arr, limits: RetimeLimits, jerk: Arr, k: float) -> tuple[Arr, int, int]:
    """Sequential linear programming from ``start`` on the samples ``ev``: the law, programmes solved, steps taken."""
    coef = start.copy()
    best = _duration(ev.s, ev.basis[0] @ coef)
    radius = 0.5 * k * k
    backoff = np.zeros(len(jerk))
    iterations = accepted = 0
    while iterations < ITERATIONS and radius > 1e-6 * k * k:
        iterations += 1
        step = _programme(ev, coef, limits, jerk, radius, backoff)
        if step is None:
            radius *= 0.5
            continue
        trial = coef + step
        value = _duration(ev.s, ev.basis[0] @ trial)
        excess = _evaluate(ev, trial, limits, jerk) if np.min(ev.basis[0] @ trial) > 0 else None
        kept = None if excess is None else [float(np.max(e, initial=-1.0)) <= 1e-9 for e in excess]
        if kept is not None and value < best and all(kept):
            relative = (best - value) / best
            coef, best, accepted = trial, value, accepted + 1
            if relative < 1e-6:
                break
        elif excess is not None and kept is not None and value < best and all(kept[:3]):
            backoff = np.minimum(backoff + np.max(np.maximum(excess[3], 0.0), axis=0) * 1.5, 0.5)  # jerk overshot
        else:
            radius *= 0.5
    return coef, iterations, accepted


def refine_jerk_bounded(
    robot: Robot,
    path: GeometricPath,
    limits: RetimeLimits,
    k: float,
    *,
    ground: GroundOptions | None = None,
    jerk_limits: Arr | None = None,
    dt: float = 0.01,
    max_samples: int | None = None,
) -> JerkBounded:
    """The jerk-bounded time law, from the uniform scaling s' = k, by sequential linear programming.

    ``jerk_limits`` (m,) per actuator [rad/s^3 or m/s^3], inf for none (default: :func:`scenario_jerk_limits`).
    The uniform scaling x = k^2 must keep every limit (its own jerk k^3 q_sss included).
    """
    n_coef = SPANS + 3
    knots = np.concatenate([[0.0] * 3, np.linspace(0.0, path.length, SPANS + 1), [path.length] * 3])
    s_eval = np.unique(np.concatenate([np.linspace(0.0, path.length, SPANS * PER_SPAN + 1), path.breakpoints]))
    s_check = np.unique(np.concatenate([np.linspace(0.0, path.length, SPANS * PER_SPAN * CHECK + 1),
                                        path.breakpoints]))  # fmt: skip
    check = _samples(robot, path, knots, n_coef, s_check, ground)
    jerk = scenario_jerk_limits(check.terms) if jerk_limits is None else np.asarray(jerk_limits, dtype=float)
    start = np.full(n_coef, k * k)

    def feasible(c: Arr, sm: _Samples, tol: float) -> bool:
        x = sm.basis[0] @ c
        if np.min(x) <= 0:
            return False
        return all(float(np.max(e, initial=-1.0)) <= tol for e in _evaluate(sm, c, limits, jerk))

    if not feasible(start, check, JERK_RTOL):
        raise RetimeError("the uniform scaling the jerk-bounded law starts from breaks a limit; no refinement")
    iterations = accepted = 0
    coef = start
    for _ in range(ROUNDS):  # constraint generation: the check samples that a law breaks join the programme
        ev = _samples(robot, path, knots, n_coef, s_eval, ground)
        coef, its, acc = _slp(ev, start, limits, jerk, k)
        iterations, accepted = iterations + its, accepted + acc
        worst = np.max(np.hstack([e.reshape(len(s_check), -1) for e in _evaluate(check, coef, limits, jerk)]), axis=1)
        broken = worst > JERK_RTOL
        if not broken.any():
            break
        s_eval = np.unique(np.concatenate([s_eval, s_check[broken]]))
    for _ in range(30):  # still broken after the last round: back towards the (feasible) start until it holds
        if feasible(coef, check, JERK_RTOL):
            break
        coef = start + 0.5 * (coef - start)
    x = check.basis[0] @ coef
    excess = _evaluate(check, coef, limits, jerk)
    violations = tuple(
        f"{what} exceeded on the check samples" for what, e in zip(("an effort", "a speed", "a ground condition",
                                                                    "a jerk"), excess)
        if float(np.max(e, initial=-1.0)) > JERK_RTOL
    )  # fmt: skip
    b0, b1, b2 = check.basis
    xs, xss = b1 @ coef, b2 @ coef
    t_check = np.concatenate([[0.0], np.cumsum(np.diff(s_check) * 0.5 * (x[1:] ** -0.5 + x[:-1] ** -0.5))])
    root = np.sqrt(x)
    times = output_times(float(t_check[-1]), dt, max_samples, robot.model.nv)
    motion = law_motion(path, knots, coef, s_check, t_check, times)
    t = check.terms
    j = root[:, None] * (t.qsss * x[:, None] + 1.5 * t.qss * xs[:, None] + 0.5 * t.qs * xss[:, None])
    return JerkBounded(
        duration=float(t_check[-1]), start_duration=path.length / k, k=k, jerk_limits=jerk,
        peak_jerk=np.max(np.abs(j), axis=0), iterations=iterations, accepted=accepted, violations=violations,
        s=s_check, x=x, t_law=t_check, knots=knots, coef=coef, motion=motion,
    )  # fmt: skip
