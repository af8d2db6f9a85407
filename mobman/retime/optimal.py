"""Time-optimal retiming of a path under effort, speed, lateral-force and ground limits (TOPP-RA).

The path's grid (``grid`` points, uniform in s) carries the coefficients
of :mod:`mobman.retime.path` (efforts) and :mod:`mobman.retime.ground`
(tip-over, normal loads, friction: linear rows of the same stages);
:mod:`mobman.retime.reachability` solves the grid problem. The time law is
s'' = u_i constant on each interval, so s'^2 is linear in s there and the
time of an interval is 2 ds / (s'_i + s'_i+1).

A grid only enforces the limits at its points. Between them the quantities
still vary with s, so after each solve every quantity (efforts, speeds and
the ground rows with the exact lateral share) is evaluated on the grid ten
times denser (:mod:`mobman.retime.between`); where one exceeds its bound on
an interval, that interval's bound is tightened by the excess below the row's
value at the interval's ends (:func:`_tightened`, :func:`_gain`; a speed's cap
from the law's own s'^2 there) and the grid problem is solved again, until
nothing exceeds (at most :data:`ROUNDS` solves). Whatever still exceeds then is listed in ``Retiming.violations``:
the motion is returned, but it does not keep its limits, and
``mobman retime`` refuses to write it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

import mobman.memory as memory
from mobman.analysis.contact.geometry import ContactError
from mobman.dynamics.inverse import TorqueResult, torques
from mobman.errors import BudgetError
from mobman.motion import MAX_SAMPLES, Motion
from mobman.retime.between import DENSE, dense_law, dense_points, interval_extremes, interval_samples
from mobman.retime.ground import GroundOptions, GroundPath, base_ground_path, ground_path
from mobman.retime.limits import RetimeLimits, check_limited, check_standstill, urdf_limits
from mobman.retime.path import GeometricPath, PathCoefficients, path_coefficients
from mobman.retime.reachability import (
    Reachability,
    RetimeError,
    StageInfeasible,
    Unbounded,
    solve_reachability,
    static_upper,
)
from mobman.robot.robot import Robot

Arr = NDArray[np.float64]
ROUNDS = 16
"""Most solves of the grid problem while tightening between grid points."""
EXCESS_RTOL = 1e-10
"""Relative excess over a limit between grid points that ends the tightening."""
GROUND_TOL = 1e-10
"""Excess of a ground row [m for tip-over, fraction of the weight otherwise] that ends the tightening."""
VERDICT_RTOL = 1e-6
"""Relative excess (ground rows: absolute, in their units) on the dense samples that counts as a violation."""
SAFETY = 1e-10
"""Relative distance kept from every limit, so that rounding never reports one as exceeded."""
AT_LIMIT = 1e-4
"""An actuator within this fraction of its limit counts as at its limit (bang-bang)."""
RELINEARISE = 3
"""Solves after which the friction rows' lateral share is taken again from the latest law (then it is kept)."""


@dataclass(frozen=True)
class LimitSegment:
    """Where one limit governs the time law.

    ``kind``: "effort", "speed", "lateral force", "tip-over", "normal load", "friction" or "switch".
    """

    name: str
    kind: str
    s_start: float
    s_end: float
    t_start: float
    t_end: float


@dataclass(frozen=True)
class Retiming:
    """The fastest time law of a path and the motion it gives.

    Attributes:
        s: (N,) grid of the path [s of the original motion]; t: (N,) the new times at s [s].
        s_dot_squared: (N,) s'^2 at s; s_ddot: (N - 1,) s'' on each interval [1/s].
        duration: new duration [s]; path_duration: the original one, s_end [s].
        limits: the limits kept; utilisation: (N - 1, m + 1) largest |effort| / limit on each interval
            (actuators then lambda); speed_utilisation: (N - 1, m).
        ground: the ground rows (None: not applied); ground_note: why not ("" when applied);
            ground_utilisation: (N - 1, R) per ground row, 1 + its largest value / |its value at rest|
            (0 at rest, 1 at the limit); ground_matrix: (N, R, 11) the rows G at the grid points as the
            last solve linearised them (G y <= 0, :mod:`mobman.retime.ground`).
        segments: which limit governs where.
        controllable: (N, 2) the controllable sets of s'^2; max_velocity: (N - 1,) the largest s'^2 each
            stage allows alone (the limit curve); speed_limit: (N,) the largest s'^2 the speeds allow;
            curves: {kind: (N - 1,) the largest s'^2 each stage allows under that kind of limit alone}.
        violations: what the law still breaks on the dense samples (empty: it keeps every limit).
        motion: the retimed motion sampled every ``dt`` from t = 0; result: its torques.
        rounds: solves of the grid problem.
    """

    s: Arr
    t: Arr
    s_dot_squared: Arr
    s_ddot: Arr
    duration: float
    path_duration: float
    limits: RetimeLimits
    utilisation: Arr
    speed_utilisation: Arr
    ground: GroundPath | None
    ground_note: str
    ground_utilisation: Arr
    ground_matrix: Arr
    segments: tuple[LimitSegment, ...]
    controllable: Arr
    max_velocity: Arr
    speed_limit: Arr
    curves: dict[str, Arr]
    violations: tuple[str, ...]
    motion: Motion
    result: TorqueResult
    rounds: int

    def time_law(self, t: Arr) -> tuple[Arr, Arr, Arr]:
        """s, s' and s'' at times ``t`` [s] (s'' is piecewise constant; right-continuous)."""
        return time_law(self.s, self.t, self.s_dot_squared, self.s_ddot, t)


def time_law(s: Arr, t_grid: Arr, x: Arr, u: Arr, t: Arr) -> tuple[Arr, Arr, Arr]:
    """s(t), s'(t), s''(t) of a grid law (s'' = u_i on [t_i, t_i+1])."""
    tt = np.clip(np.asarray(t, dtype=float), t_grid[0], t_grid[-1])
    i = np.clip(np.searchsorted(t_grid, tt, side="right") - 1, 0, len(s) - 2)
    tau = tt - t_grid[i]
    sd0 = np.sqrt(x[i])
    sd = np.maximum(sd0 + u[i] * tau, 0.0)
    ss = np.minimum(s[i] + sd0 * tau + 0.5 * u[i] * tau**2, s[i + 1])
    return ss, sd, u[i]


def retimed_motion(path: GeometricPath, t: Arr, s: Arr, sd: Arr, sdd: Arr, sddd: Arr | None = None,
                   base: PathCoefficients | None = None) -> Motion:  # fmt: skip
    """q(s(t)) with q_dot = q_s s', q_ddot = q_s s'' + q_ss s'^2 and the jerks (the arm's; the platform's where
    the path gives it).

    The jerk is q_sss s'^3 + 3 q_ss s' s'' + q_s s''', with ``sddd`` = s''' at ``t`` (None: 0, as between
    the switches of a grid law). ``base``: the path's coefficients on its dense grid, whose base angles in s
    (:meth:`PathCoefficients.base_angle_at`) become the motion's ``base_angle`` on a base that is not a
    differential drive (its rates and accelerations, solved from these samples, then agree with them).
    """
    values, inverse = np.unique(s, return_inverse=True)
    p = path.sample(values)
    q, qs, qss, qsss = p.q[inverse], p.q_dot[inverse], p.q_ddot[inverse], p.joint_jerk[inverse]
    sd_, sdd_ = sd[:, None], sdd[:, None]
    third = None if sddd is None else np.asarray(sddd, dtype=float)[:, None]

    def jerk_of(d3: Arr, cols: slice) -> Arr:
        out = d3 * sd_**3 + 3.0 * qss[:, cols] * sd_ * sdd_
        return out if third is None else out + qs[:, cols] * third

    platform = None if p.platform_jerk is None else jerk_of(p.platform_jerk[inverse], slice(0, 3))
    angles = None if base is None else base.base_angle_at(np.asarray(s, dtype=float))
    return Motion(np.asarray(t, dtype=float), q, qs * sd_, qs * sdd_ + qss * sd_**2, jerk_of(qsss, slice(3, None)),
                  platform, angles)  # fmt: skip


def output_times(duration: float, dt: float, max_samples: int | None = None, nv: int = 0) -> Arr:
    """0, dt, 2 dt, ... and ``duration`` itself [s].

    More than ``max_samples`` samples (default :data:`mobman.motion.MAX_SAMPLES`) is a :class:`BudgetError`,
    before anything is allocated (a small margin makes a long motion), as is a motion whose dynamics for a
    model of ``nv`` velocities (0: not checked) would need more memory than ``--max-memory``.
    """
    budget = MAX_SAMPLES if max_samples is None else max_samples
    needed = np.floor(duration / dt) + 2  # the last step may be a partial one
    if not needed <= budget:
        raise BudgetError("retimed motion samples", float(needed), budget, "--max-samples")
    if nv:
        memory.check_motion(int(needed), nv, "the retimed motion")
    t = np.arange(0.0, duration, dt)
    return np.append(t[t < duration - 1e-9 * dt], duration)


def _at_rest(co: PathCoefficients) -> str:
    """Why the path cannot be retimed where it does not move (every coordinate at rest over a whole grid interval),
    or "" when it moves everywhere: nothing bounds the speed of a path at rest."""
    speed = np.max(np.abs(co.path.q_dot), axis=1)  # at the dense points
    moving = speed > 1e-12 * max(float(np.max(speed)), 1e-300)  # rounding of a profile's final state is rest
    still = ~moving[interval_samples(len(co.s[::DENSE]))].any(axis=1)
    if not still.any():
        return ""
    i = int(np.argmax(still)) * DENSE
    start, end = i, i
    while start > 0 and not moving[start - 1]:
        start -= 1
    while end < len(moving) - 1 and not moving[end + 1]:
        end += 1
    return (
        f"the path does not move between s={co.s[start]:.4g} s and s={co.s[end]:.4g} s (every coordinate at "
        "rest): nothing bounds its speed there; trim the scenario's time span to the motion"
    )


def _unbounded(co: PathCoefficients, s: Arr, stage: int) -> str:
    """Why nothing bounds the speed near grid point ``stage``: a path at rest there, or actuators without limits."""
    return _at_rest(co) or (
        f"nothing bounds the speed at s={s[stage]:.4g} s of the path: the actuators that move there have no "
        "effort or velocity limit"
    )


def _segments(util: Arr, names: list[str], kinds: list[str], s: Arr, t: Arr) -> tuple[LimitSegment, ...]:
    """Stretches of the path governed by one limit: the most used one on each interval, when at its limit."""
    best = np.argmax(util, axis=1)
    at_limit = util[np.arange(len(best)), best] >= 1.0 - AT_LIMIT
    labels = [(names[k], kinds[k]) if ok else ("-", "switch") for k, ok in zip(best, at_limit)]
    out: list[LimitSegment] = []
    start = 0
    for i in range(1, len(labels) + 1):
        if i == len(labels) or labels[i] != labels[start]:
            name, kind = labels[start]
            out.append(LimitSegment(name, kind, float(s[start]), float(s[i]), float(t[start]), float(t[i])))
            start = i
    return tuple(out)


MAX_GRID = 100_000
"""The most grid points a retiming may use (the checks between them sample ten times as many points: about
1 GB of coefficients for TIAGo)."""


def _check(grid: int, start_speed: float, end_speed: float, dt: float) -> None:
    if isinstance(grid, bool) or not isinstance(grid, (int, np.integer)) or grid < 3:
        raise RetimeError(f"the grid needs at least 3 points, got {grid!r}")
    if grid > MAX_GRID:
        raise RetimeError(f"the grid has {grid} points, more than the {MAX_GRID} a retiming may use (--grid)")
    for name, value in (("start speed", start_speed), ("end speed", end_speed)):
        if not (np.isfinite(value) and value >= 0):
            raise RetimeError(f"the {name} s' must be finite and not negative, got {value!r}")
    if not (np.isfinite(dt) and dt > 0):
        raise RetimeError(f"the output time step must be positive, got dt={dt!r} s")


@dataclass(frozen=True)
class _Problem:
    """The constrained quantities at the dense points: f = a s'' + b s'^2 + c within [lo, hi] (effort rows)."""

    a: Arr
    b: Arr
    c: Arr
    bound: Arr
    names: list[str]
    kinds: list[str]


def ground_for(robot: Robot, co: PathCoefficients, options: GroundOptions | None) -> tuple[GroundPath | None, str]:
    """The ground rows along ``co`` (None and the reason when the contact analysis does not apply or is off)."""
    if options is None:
        return None, "not applied (turned off)"
    try:
        if co.states is not None:  # a base that is not a differential drive
            return base_ground_path(robot, co, options), ""
        return ground_path(robot, co.path, co.wheel_angle, (co.a, co.b, co.c), options), ""
    except ContactError as exc:
        return None, f"not applied: {exc}"


def check_ground_at_rest(ground: GroundPath, co: PathCoefficients) -> None:
    """A ground row broken at rest (the ZMP of the robot standing still within the tip margin) is a RetimeError."""
    rows = ground.exact_rows(ground.yc)
    bad = rows > GROUND_TOL
    if bad.any():
        i, k = (int(v) for v in np.argwhere(bad)[0])
        what: Any = {"tip-over": f"its ZMP is less than the tip margin {ground.options.tip_margin:g} m inside the "
                            f"support polygon at its {ground.names[k]}",
                "normal load": f"the contact {ground.names[k]} carries no load",
                "friction": f"the wheel {ground.names[k]} needs more friction than mu allows"}  # fmt: skip
        what = what[ground.kinds[k]]
        raise RetimeError(
            f"at rest at s={co.s[i]:.4g} s of the path {what}: no speed makes this path feasible on the ground"
        )


def retime(
    robot: Robot,
    path: GeometricPath,
    *,
    grid: int = 1000,
    margin: float = 1.0,
    lateral_force: float | None = None,
    start_speed: float = 0.0,
    end_speed: float = 0.0,
    dt: float = 0.01,
    check_between: bool = True,
    max_samples: int | None = None,
    ground: GroundOptions | None = None,
    allow_unlimited: bool = False,
) -> Retiming:
    """The fastest time law of ``path`` within the actuator limits (times ``margin``) and, if asked, on the ground.

    Args:
        robot: the robot.
        path: the geometric path (e.g. ``GeometricPath.of_scenario(scenario)``: s = the scenario's time).
        grid: grid points, uniform in s (the path's breakpoints replace their nearest ones).
        margin: factor on every effort and velocity limit (e.g. 0.9).
        lateral_force: bound on |lambda| of Eq. (14) [N], None for none.
        start_speed, end_speed: s' at the ends (0: rest to rest; 1: the original motion's speed there).
        dt: sample step of the returned motion [s].
        check_between: keep the limits between the grid points too (False: at the grid points only,
            TOPP-RA's own problem; the dense samples are still checked and ``violations`` filled).
        max_samples: the most samples of the returned motion (default :data:`mobman.motion.MAX_SAMPLES`).
        ground: tip-over, friction and normal-load conditions (None: none; they apply only to a robot with
            a support polygon, ``ground_note`` says why not otherwise).
        allow_unlimited: retime even when an actuator has neither an effort nor a velocity limit.

    Raises:
        RetimeError: bad arguments, an actuator without limits, or a limit the path breaks at every speed.
        BudgetError: the returned motion would have more than ``max_samples`` samples.
    """
    _check(grid, start_speed, end_speed, dt)
    memory.check(memory.retime_grid_bytes(grid, robot.model.nv), f"a retiming grid of {grid} points (--grid)")
    limits = urdf_limits(robot, margin, lateral_force)
    if not allow_unlimited:
        check_limited(limits, robot)
    s = path.grid(grid)
    co = path_coefficients(robot, path.sample(dense_points(s)))
    check_standstill(robot, co, limits)
    rest = _at_rest(co)
    if rest:
        raise RetimeError(rest)
    ground_rows, note = ground_for(robot, co, ground)
    if ground_rows is not None:
        check_ground_at_rest(ground_rows, co)
    keep = np.flatnonzero(np.isfinite(limits.bounds))
    kinds = ["effort"] * len(limits.names) + ["lateral force"]
    problem = _Problem(co.a[:, keep], co.b[:, keep], co.c[:, keep], limits.bounds[keep] * (1 - SAFETY),
                       [limits.quantity_names[k] for k in keep], [kinds[k] for k in keep])  # fmt: skip
    ds = np.diff(s)
    on_grid = np.arange(len(s), dtype=np.int64) * DENSE
    n_e = len(keep)
    n_g = 0 if ground_rows is None else len(ground_rows.names)
    hi = np.tile(np.append(problem.bound, np.full(n_g, -GROUND_TOL)), (len(s) - 1, 1))
    lo = np.tile(np.append(-problem.bound, np.full(n_g, -np.inf)), (len(s) - 1, 1))
    tol = np.append(EXCESS_RTOL * problem.bound, np.full(n_g, GROUND_TOL))
    with np.errstate(divide="ignore"):
        speed_limit = np.min((limits.velocity * (1 - SAFETY)) ** 2 / co.w[on_grid] ** 2, axis=1, initial=np.inf)
    vmax = limits.velocity * (1 - SAFETY)
    xmax = speed_limit.copy()
    share = None if ground_rows is None else ground_rows.share(ground_rows.yc[on_grid], on_grid)
    rounds = 0
    before: tuple[Arr, Arr, Arr, Arr] | None = None  # the last round's excesses and end values (the gains)
    while True:
        rounds += 1
        a, b, c, gmat = _grid_rows(problem, ground_rows, share, on_grid)
        try:
            sol = solve_reachability(ds, a, b, c, lo, hi, xmax, start_speed**2, end_speed**2)
        except Unbounded as exc:
            raise RetimeError(_unbounded(co, s, exc.stage)) from exc
        except StageInfeasible as exc:
            where = s[min(exc.stage, len(s) - 1)]
            raise RetimeError(f"cannot retime the path: {exc} (s={where:.4g} s of the path)") from exc
        top, bottom, speed, ends = _between(problem, ground_rows, co, s, sol)
        over_hi = top - np.append(problem.bound, np.zeros(n_g))  # excess over the true bound (ground rows: <= 0)
        over_lo = np.full_like(over_hi, -np.inf)
        over_lo[:, :n_e] = -problem.bound - bottom[:, :n_e]
        with np.errstate(invalid="ignore"):
            vratio = np.max(np.where(np.isfinite(vmax), speed / vmax, 0.0), axis=1)
        exceeds = (over_hi > tol).any() or (over_lo > tol).any() or (vratio > 1 + EXCESS_RTOL).any()
        if not (check_between and exceeds) or rounds == ROUNDS:
            break
        small = np.append(problem.bound, np.ones(n_g)) * GAIN_BELOW  # the excesses a gain may multiply
        up = over_hi * 1.01 * _gain(over_hi, ends[0], None if before is None else before[::2], small) + tol
        down = over_lo * 1.01 * _gain(over_lo, -ends[1], None if before is None else before[1::2], small) + tol
        before = (over_hi, over_lo, ends[0], -ends[1])
        hi = np.where(over_hi > tol, _tightened(hi, ends[0], ends[2], up), hi)
        lo = -np.where(over_lo > tol, _tightened(-lo, -ends[1], -ends[3], down), -lo)
        fast = vratio > 1 + EXCESS_RTOL  # a speed peaks above its limit between the grid points: s'^2, linear in s
        shrink = np.where(fast, (1 - EXCESS_RTOL) / vratio**2, 1.0)  # on the interval, scales it by 1 / vratio
        xmax[:-1] = np.where(fast, np.minimum(xmax[:-1], sol.x[:-1]) * shrink, xmax[:-1])  # from the law's own
        xmax[1:] = np.minimum(xmax[1:], np.where(fast, np.minimum(xmax[1:], sol.x[1:]) * shrink, xmax[1:]))
        if ground_rows is not None and rounds < RELINEARISE:
            share = ground_rows.share(_quantities(ground_rows, sol, on_grid), on_grid)
    violations = _violations(problem, ground_rows, top, bottom, speed, vmax, limits, s)
    curves = _curves(problem, ground_rows, ds, a, b, c, lo, hi, speed_limit)
    return _result(robot, path, co, sol, limits, problem, ground_rows, note, gmat, top, bottom, speed,
                   speed_limit, curves, violations, dt, rounds, max_samples)  # fmt: skip


def _grid_rows(
    problem: _Problem, ground: GroundPath | None, share: Arr | None, on_grid: NDArray[np.int64]
) -> tuple[Arr, Arr, Arr, Arr]:
    """a, b, c of every row at the grid points (efforts, then the ground rows with the linearised share) and G."""
    a, b, c = problem.a[on_grid], problem.b[on_grid], problem.c[on_grid]
    if ground is None or share is None:
        return a, b, c, np.zeros((len(on_grid), 0, 11))
    g = ground.matrix(share, on_grid)
    rows = [np.einsum("nry,ny->nr", g, y[on_grid]) for y in (ground.ya, ground.yb, ground.yc)]
    return np.hstack([a, rows[0]]), np.hstack([b, rows[1]]), np.hstack([c, rows[2]]), g


def _quantities(ground: GroundPath, sol: Reachability, on_grid: NDArray[np.int64]) -> Arr:
    """y at the grid points under the grid law ``sol`` (each with the s'' of the interval that starts there)."""
    u = np.append(sol.u, sol.u[-1])
    return ground.ya[on_grid] * u[:, None] + ground.yb[on_grid] * sol.x[:, None] + ground.yc[on_grid]


GAIN = (1.0, 10.0)
"""Least and largest tightening per unit of excess between the grid points (:func:`_gain`)."""
GAIN_BELOW = 1e-4
"""A gain applies to excesses below this fraction of their bound (ground rows: of 1 m or the weight): the
tightening never loosens, so an overshoot would slow the law for good; below it, by at most 1e-3 of a limit."""


def _gain(over: Arr, end: Arr, before: tuple[Arr, Arr] | None, small: Arr) -> Arr:
    """How far each row's value at the interval's ends must fall for its excess between them to fall by one: the
    last round's fall of the end value over the fall of the excess (a secant), within :data:`GAIN` (1 without a
    last round, where either did not fall or where the excess is not ``small``). Where a row peaks between the
    grid points its excess falls by less than its ends (by half on MPO-700's steered base near the start): a
    gain of 1 would take a solve per halving.
    """
    if before is None:
        return np.ones_like(over)
    last_over, last_end = before
    with np.errstate(invalid="ignore", divide="ignore"):
        fell, lowered = last_over - over, last_end - end
        gain = np.where((fell > 0) & (lowered > 0) & (over < small), lowered / fell, 1.0)
    return np.clip(np.nan_to_num(gain, nan=1.0, posinf=GAIN[1]), *GAIN)


def _tightened(bound: Arr, end: Arr, rest: Arr, excess: Arr) -> Arr:
    """An interval's upper bound on a row that exceeded it between the grid points by ``excess``.

    The bound is lowered by the excess below the row's larger value at the interval's two ends under the last
    law (``end``), not only below the bound itself: a row with slack at the ends (it peaks between them) would
    otherwise need as many solves as its slack holds excesses (MPO-700's steered base, a friction row at
    grid 200: 16 solves, still broken; 7 with this, 4 with :func:`_gain`). That step stops halfway to the
    row's value at rest there (``rest``), which the grid problem must keep feasible, but never short of the
    bound minus the excess.
    """
    reached = np.minimum(bound, end)
    floor = rest + 0.5 * (reached - rest)
    return np.minimum(bound - excess, np.maximum(reached - excess, floor))


def _between(
    problem: _Problem, ground: GroundPath | None, co: PathCoefficients, s: Arr, sol: Reachability
) -> tuple[Arr, Arr, Arr, tuple[Arr, Arr, Arr, Arr]]:
    """Per interval: the largest and smallest value of every row (ground rows with the exact share), |speed|,
    and at the interval's two ends (the grid points) the row's larger and smaller value under the law and at
    rest."""
    xd, ud = dense_law(sol.x, sol.u)
    idx = interval_samples(len(s))
    x3, u3 = xd[..., None], ud[..., None]
    values = problem.a[idx] * u3 + problem.b[idx] * x3 + problem.c[idx]
    rest = problem.c[idx[:, [0, -1]]]
    if ground is not None:
        y = ground.ya[idx] * u3 + ground.yb[idx] * x3 + ground.yc[idx]
        flat = y.reshape(-1, y.shape[-1])
        rows = ground.exact_rows(flat, idx.ravel()).reshape(idx.shape + (-1,))
        values = np.concatenate([values, rows], axis=-1)
        at_ends = idx[:, [0, -1]]
        still = ground.exact_rows(ground.yc[at_ends].reshape(-1, flat.shape[-1]), at_ends.ravel())
        rest = np.concatenate([rest, still.reshape(at_ends.shape + (-1,))], axis=-1)
    top, bottom = interval_extremes(values)
    vtop, vbottom = interval_extremes(co.w[idx] * np.sqrt(x3))
    ends = values[:, [0, -1]]
    extremes = (ends.max(axis=1), ends.min(axis=1), rest.max(axis=1), rest.min(axis=1))
    return top, bottom, np.maximum(vtop, -vbottom), extremes


def _violations(
    problem: _Problem,
    ground: GroundPath | None,
    top: Arr,
    bottom: Arr,
    speed: Arr,
    vmax: Arr,
    limits: RetimeLimits,
    s: Arr,
) -> tuple[str, ...]:
    """One sentence per limit the law breaks on the dense samples (beyond :data:`VERDICT_RTOL`)."""
    out = []
    n_e = len(problem.names)
    over = np.maximum(top[:, :n_e], -bottom[:, :n_e]) / problem.bound
    for k, name in enumerate(problem.names):
        i = int(np.argmax(over[:, k]))
        if over[i, k] > 1 + VERDICT_RTOL:
            out.append(f"{name} {problem.kinds[k]} reaches {100 * over[i, k]:.4g} % of its limit between "
                       f"s={s[i]:.4g} s and s={s[i + 1]:.4g} s of the path")  # fmt: skip
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = np.where(np.isfinite(vmax), speed / vmax, 0.0)
    for k, name in enumerate(limits.names):
        i = int(np.argmax(ratio[:, k]))
        if ratio[i, k] > 1 + VERDICT_RTOL:
            out.append(f"{name} speed reaches {100 * ratio[i, k]:.4g} % of its limit between s={s[i]:.4g} s and "
                       f"s={s[i + 1]:.4g} s of the path")  # fmt: skip
    if ground is not None:
        g = top[:, n_e:]
        for kind, unit in (("tip-over", "m"), ("normal load", "of the weight"), ("friction", "of the weight")):
            cols = [k for k, what in enumerate(ground.kinds) if what == kind]
            worst = g[:, cols].max(axis=1)
            i = int(np.argmax(worst))
            if worst[i] > VERDICT_RTOL:
                name = ground.names[cols[int(np.argmax(g[i, cols]))]]
                out.append(f"{kind} ({name}) is broken by {worst[i]:.3g} {unit} between s={s[i]:.4g} s and "
                           f"s={s[i + 1]:.4g} s of the path")  # fmt: skip
    return tuple(out)


def _curves(
    problem: _Problem,
    ground: GroundPath | None,
    ds: Arr,
    a: Arr,
    b: Arr,
    c: Arr,
    lo: Arr,
    hi: Arr,
    speed_limit: Arr,
) -> dict[str, Arr]:
    """The largest s'^2 each stage allows under each kind of limit alone (the phase plane's limit curves)."""
    kinds = list(problem.kinds) + ([] if ground is None else list(ground.kinds))
    out: dict[str, Arr] = {"speed": np.minimum(speed_limit[:-1], speed_limit[1:])}
    for kind in dict.fromkeys(kinds):
        cols = np.array([k for k, what in enumerate(kinds) if what == kind])
        out[kind] = static_upper(ds, a[:, cols], b[:, cols], c[:, cols], lo[:, cols], hi[:, cols])
    return out


def _result(
    robot: Robot,
    path: GeometricPath,
    co: PathCoefficients,
    sol: Reachability,
    limits: RetimeLimits,
    problem: _Problem,
    ground: GroundPath | None,
    note: str,
    gmat: Arr,
    top: Arr,
    bottom: Arr,
    speed: Arr,
    speed_limit: Arr,
    curves: dict[str, Arr],
    violations: tuple[str, ...],
    dt: float,
    rounds: int,
    max_samples: int | None,
) -> Retiming:
    s = co.s[::DENSE]
    sd = np.sqrt(sol.x)
    with np.errstate(divide="ignore"):
        steps = 2.0 * np.diff(s) / (sd[:-1] + sd[1:])
    if not np.all(np.isfinite(steps)):
        i = int(np.flatnonzero(~np.isfinite(steps))[0])
        raise RetimeError(
            f"the path cannot move between s={s[i]:.4g} s and s={s[i + 1]:.4g} s: a limit holds it at rest there"
        )
    t = np.concatenate([[0.0], np.cumsum(steps)])
    n_e = len(problem.names)
    keep = np.flatnonzero(np.isfinite(limits.bounds))
    util = np.zeros((len(s) - 1, len(limits.bounds)))
    util[:, keep] = np.maximum(top[:, :n_e], -bottom[:, :n_e]) / problem.bound
    with np.errstate(divide="ignore", invalid="ignore"):
        vutil = np.nan_to_num(speed / limits.velocity, nan=0.0, posinf=0.0)
    names = [*problem.names, *limits.names]
    kinds = [*problem.kinds, *["speed"] * len(limits.names)]
    parts = [util[:, keep], vutil]
    gutil = np.zeros((len(s) - 1, 0))
    if ground is not None:
        rest = np.abs(ground.exact_rows(ground.yc))
        scale = np.maximum(np.maximum(rest[:-1:DENSE], rest[DENSE::DENSE]), 1e-12)
        gutil = 1.0 + top[:, n_e:] / scale
        parts.append(gutil)
        names += list(ground.names)
        kinds += list(ground.kinds)
    times = output_times(float(t[-1]), dt, max_samples, robot.model.nv)
    motion = retimed_motion(path, times, *time_law(s, t, sol.x, sol.u, times), base=co)
    return Retiming(
        s=s,
        t=t,
        s_dot_squared=sol.x,
        s_ddot=sol.u,
        duration=float(t[-1]),
        path_duration=float(path.length),
        limits=limits,
        utilisation=util,
        speed_utilisation=vutil,
        ground=ground,
        ground_note=note,
        ground_utilisation=gutil,
        ground_matrix=gmat,
        segments=_segments(np.hstack(parts), names, kinds, s, t),
        controllable=sol.controllable,
        max_velocity=sol.static[:, 1],
        speed_limit=speed_limit,
        curves=curves,
        violations=violations,
        motion=motion,
        result=torques(robot, motion),
        rounds=rounds,
    )
