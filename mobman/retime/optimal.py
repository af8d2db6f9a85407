"""Time-optimal retiming of a path under effort, speed and lateral-force limits (TOPP-RA).

The path's grid (``grid`` points, uniform in s) carries the coefficients
of :mod:`mobman.retime.path`; :mod:`mobman.retime.reachability` solves the
grid problem. The time law is s'' = u_i constant on each interval, so
s'^2 is linear in s there and the time of an interval is
2 ds / (s'_i + s'_i+1).

A grid only enforces the limits at its points. Between them the efforts
still vary with s, so after each solve the efforts and speeds are also
evaluated at every interval's midpoint; a parabola through the two ends and
the midpoint gives the interval's extreme, and where it exceeds a limit
that interval's bounds are tightened by the excess and the grid problem is
solved again (a few rounds, each excess second order in ds). The retimed
motion then keeps its limits between the grid points too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mobman.dynamics.inverse import TorqueResult, torques
from mobman.errors import BudgetError
from mobman.motion import MAX_SAMPLES, Motion
from mobman.retime.between import extremes_between
from mobman.retime.limits import RetimeLimits, check_standstill, urdf_limits
from mobman.retime.path import GeometricPath, PathCoefficients, path_coefficients
from mobman.retime.reachability import Reachability, RetimeError, StageInfeasible, Unbounded, solve_reachability
from mobman.robot.robot import Robot

Arr = NDArray[np.float64]
ROUNDS = 8
"""Most solves of the grid problem while tightening between grid points."""
EXCESS_RTOL = 1e-10
"""Relative excess over a limit between grid points that ends the tightening."""
SAFETY = 1e-10
"""Relative distance kept from every limit, so that rounding never reports one as exceeded."""
AT_LIMIT = 1e-4
"""An actuator within this fraction of its limit counts as at its limit (bang-bang)."""


@dataclass(frozen=True)
class LimitSegment:
    """Where one limit governs the time law: ``kind`` is "effort", "speed", "lateral force" or "switch"."""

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
        segments: which actuator limits where.
        controllable: (N, 2) the controllable sets of s'^2; max_velocity: (N - 1,) the largest s'^2 each
            stage allows alone (the limit curve); speed_limit: (N,) the largest s'^2 the speeds allow.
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
    segments: tuple[LimitSegment, ...]
    controllable: Arr
    max_velocity: Arr
    speed_limit: Arr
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


def retimed_motion(path: GeometricPath, t: Arr, s: Arr, sd: Arr, sdd: Arr) -> Motion:
    """q(s(t)) with q_dot = q_s s', q_ddot = q_s s'' + q_ss s'^2 and the arm jerk (s''' = 0 between switches)."""
    values, inverse = np.unique(s, return_inverse=True)
    p = path.sample(values)
    q, qs, qss, qsss = p.q[inverse], p.q_dot[inverse], p.q_ddot[inverse], p.joint_jerk[inverse]
    sd_, sdd_ = sd[:, None], sdd[:, None]
    jerk = qsss * sd_**3 + 3.0 * qss[:, 3:] * sd_ * sdd_
    return Motion(np.asarray(t, dtype=float), q, qs * sd_, qs * sdd_ + qss * sd_**2, jerk)


def output_times(duration: float, dt: float, max_samples: int | None = None) -> Arr:
    """0, dt, 2 dt, ... and ``duration`` itself [s].

    More than ``max_samples`` samples (default :data:`mobman.motion.MAX_SAMPLES`) is a :class:`BudgetError`,
    before anything is allocated (a small margin makes a long motion).
    """
    budget = MAX_SAMPLES if max_samples is None else max_samples
    needed = np.floor(duration / dt) + 2  # the last step may be a partial one
    if not needed <= budget:
        raise BudgetError("retimed motion samples", float(needed), budget, "--max-samples")
    t = np.arange(0.0, duration, dt)
    return np.append(t[t < duration - 1e-9 * dt], duration)


def _unbounded(co: PathCoefficients, s: Arr, stage: int) -> str:
    """Why nothing bounds the speed near grid point ``stage``: a path at rest there, or actuators without limits."""
    speed = np.max(np.abs(co.path.q_dot), axis=1)  # at the grid points and midpoints
    moving = speed > 1e-12 * max(float(np.max(speed)), 1e-300)  # rounding of a profile's final state is rest
    i = min(2 * stage, len(moving) - 1)
    if not moving[i : i + 3].any():
        start, end = i, i
        while start > 0 and not moving[start - 1]:
            start -= 1
        while end < len(moving) - 1 and not moving[end + 1]:
            end += 1
        return (
            f"the path does not move between s={co.s[start]:.4g} s and s={co.s[end]:.4g} s (every coordinate at "
            "rest): nothing bounds its speed there; trim the scenario's time span to the motion"
        )
    return (
        f"nothing bounds the speed at s={s[stage]:.4g} s of the path: the actuators that move there have no "
        "effort or velocity limit in the URDF"
    )


def _segments(util: Arr, vutil: Arr, limits: RetimeLimits, s: Arr, t: Arr) -> tuple[LimitSegment, ...]:
    both = np.hstack([util, vutil])
    kinds = ["effort"] * len(limits.names) + ["lateral force"] + ["speed"] * len(limits.names)
    names = [*limits.quantity_names, *limits.names]
    best = np.argmax(both, axis=1)
    at_limit = both[np.arange(len(best)), best] >= 1.0 - AT_LIMIT
    labels = [(names[k], kinds[k]) if ok else ("-", "switch") for k, ok in zip(best, at_limit)]
    out: list[LimitSegment] = []
    start = 0
    for i in range(1, len(labels) + 1):
        if i == len(labels) or labels[i] != labels[start]:
            name, kind = labels[start]
            out.append(LimitSegment(name, kind, float(s[start]), float(s[i]), float(t[start]), float(t[i])))
            start = i
    return tuple(out)


MAX_GRID = 1_000_000
"""The most grid points a retiming may use (about 1 GB of path coefficients for TIAGo)."""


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
) -> Retiming:
    """The fastest time law of ``path`` within the URDF limits (times ``margin``).

    Args:
        robot: the robot.
        path: the geometric path (e.g. ``GeometricPath.of_scenario(scenario)``: s = the scenario's time).
        grid: grid points, uniform in s (the path's breakpoints replace their nearest ones).
        margin: factor on every effort and velocity limit (e.g. 0.9).
        lateral_force: bound on |lambda| of Eq. (14) [N], None for none.
        start_speed, end_speed: s' at the ends (0: rest to rest; 1: the original motion's speed there).
        dt: sample step of the returned motion [s].
        check_between: keep the limits between the grid points too (False: at the grid points only,
            TOPP-RA's own problem).
        max_samples: the most samples of the returned motion (default :data:`mobman.motion.MAX_SAMPLES`).

    Raises:
        RetimeError: bad arguments, or a limit the path breaks at every speed (named with its place).
        BudgetError: the returned motion would have more than ``max_samples`` samples.
    """
    _check(grid, start_speed, end_speed, dt)
    limits = urdf_limits(robot, margin, lateral_force)
    s = path.grid(grid)
    fine = np.empty(2 * len(s) - 1)
    fine[::2], fine[1::2] = s, 0.5 * (s[:-1] + s[1:])
    co = path_coefficients(robot, path.sample(fine))
    check_standstill(robot, co, limits)
    ds = np.diff(s)
    keep = np.flatnonzero(np.isfinite(limits.bounds))
    bound = limits.bounds[keep] * (1 - SAFETY)
    a, b, c = co.a[::2][:, keep], co.b[::2][:, keep], co.c[::2][:, keep]
    lo, hi = np.tile(-bound, (len(s) - 1, 1)), np.tile(bound, (len(s) - 1, 1))
    with np.errstate(divide="ignore"):
        speed_limit = np.min((limits.velocity * (1 - SAFETY)) ** 2 / co.w[::2] ** 2, axis=1, initial=np.inf)
    xmax = speed_limit.copy()
    rounds = 0
    while True:
        rounds += 1
        try:
            sol = solve_reachability(ds, a, b, c, lo, hi, xmax, start_speed**2, end_speed**2)
        except Unbounded as exc:
            raise RetimeError(_unbounded(co, s, exc.stage)) from exc
        except StageInfeasible as exc:
            where = s[min(exc.stage, len(s) - 1)]
            raise RetimeError(f"cannot retime the path: {exc} (s={where:.4g} s of the path)") from exc
        top, bottom, vtop, vbottom = extremes_between(co, sol.x, sol.u, ds)
        over_hi = top[:, keep] - bound  # excess over the true limit between the grid points
        over_lo = -bound - bottom[:, keep]
        speed = np.maximum(vtop, -vbottom)
        with np.errstate(invalid="ignore"):
            vmax = limits.velocity * (1 - SAFETY)
            vratio = np.max(np.where(np.isfinite(vmax), speed / vmax, 0.0), axis=1)
        tol = EXCESS_RTOL * bound
        exceeds = (over_hi > tol).any() or (over_lo > tol).any() or (vratio > 1 + EXCESS_RTOL).any()
        if not (check_between and exceeds) or rounds == ROUNDS:
            break
        hi -= np.where(over_hi > tol, over_hi * 1.01 + tol, 0.0)
        lo += np.where(over_lo > tol, over_lo * 1.01 + tol, 0.0)
        shrink = np.where(vratio > 1 + EXCESS_RTOL, (1 - EXCESS_RTOL) / vratio**2, 1.0)
        xmax[:-1] *= shrink
        xmax[1:] *= shrink
    return _result(robot, path, co, sol, limits, top, bottom, speed, speed_limit, dt, rounds, max_samples)


def _result(
    robot: Robot,
    path: GeometricPath,
    co: PathCoefficients,
    sol: Reachability,
    limits: RetimeLimits,
    top: Arr,
    bottom: Arr,
    speed: Arr,
    speed_limit: Arr,
    dt: float,
    rounds: int,
    max_samples: int | None,
) -> Retiming:
    s = co.s[::2]
    sd = np.sqrt(sol.x)
    with np.errstate(divide="ignore"):
        steps = 2.0 * np.diff(s) / (sd[:-1] + sd[1:])
    if not np.all(np.isfinite(steps)):
        i = int(np.flatnonzero(~np.isfinite(steps))[0])
        raise RetimeError(
            f"the path cannot move between s={s[i]:.4g} s and s={s[i + 1]:.4g} s: a limit holds it at rest there"
        )
    t = np.concatenate([[0.0], np.cumsum(steps)])
    with np.errstate(divide="ignore", invalid="ignore"):
        util = np.maximum(top, -bottom) / limits.bounds
        vutil = speed / limits.velocity
    util = np.nan_to_num(util, nan=0.0, posinf=0.0)
    vutil = np.nan_to_num(vutil, nan=0.0, posinf=0.0)
    times = output_times(float(t[-1]), dt, max_samples)
    motion = retimed_motion(path, times, *time_law(s, t, sol.x, sol.u, times))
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
        segments=_segments(util, vutil, limits, s, t),
        controllable=sol.controllable,
        max_velocity=sol.static[:, 1],
        speed_limit=speed_limit,
        motion=motion,
        result=torques(robot, motion),
        rounds=rounds,
    )
