"""The jerk-bounded variant: the whole motion played faster or slower, q_k(t) = q(k t).

Scaling the soft-motion profiles' limits as J k^3, A k^2, V k and the
platform's time law by k together gives exactly q_k(t) = q(k t): the shape
of the paper's jerk-bounded motion is kept, its jerk scaled by k^3. With
s = k t (s' = k, s'' = 0) every effort is tau = b(s) k^2 + c(s) and every
speed w(s) k, so the largest k within the limits is a closed form at each
path point: k^2 <= (E - c) / b for b > 0, (E + c) / (-b) for b < 0,
V^2 / w^2 for the speeds; likewise each ground row of :mod:`mobman.retime.ground`
(its lateral share taken at the k found, three times over) and each jerk limit,
k^3 |q_sss| <= J. It is the minimum over a dense sampling of the
path (the retiming grid and its midpoints, breakpoints included), refined by zooming twice into
the neighbourhood of the minimising point (32 times finer each). A closed
form replaces the bisection on k: k^2 enters linearly, so a bisection
converges to the same number; the tests check that k keeps every limit and
k (1 + 1e-9) breaks one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mobman.dynamics.inverse import TorqueResult, torques
from mobman.motion import Motion
from mobman.retime.ground import GroundOptions, GroundPath
from mobman.retime.jerk import jerk_terms
from mobman.retime.limits import RetimeLimits, check_limited, check_standstill, urdf_limits
from mobman.retime.optimal import SAFETY, ground_for, output_times
from mobman.retime.path import GeometricPath, PathCoefficients, path_coefficients
from mobman.retime.reachability import RetimeError
from mobman.robot.robot import Robot

Arr = NDArray[np.float64]
ZOOM = 33
"""Samples of each zoom around the minimising point."""


@dataclass(frozen=True)
class UniformScaling:
    """q_k(t) = q(k t) with the largest k within the limits.

    Attributes:
        k: the time scale (k > 1: faster than the original motion).
        duration: path_duration / k [s]; path_duration: the original duration [s].
        limiting: the actuator (or "lambda", or a ground row's name) that reaches its limit; kind: "effort",
            "speed", "lateral force", "tip-over", "normal load", "friction" or "jerk".
        at_s: where on the path [s of the original motion]; at_t: when in the scaled motion [s].
        limits: the limits kept; motion: the scaled motion every ``dt`` from 0; result: its torques.
    """

    k: float
    duration: float
    path_duration: float
    limiting: str
    kind: str
    at_s: float
    at_t: float
    limits: RetimeLimits
    motion: Motion
    result: TorqueResult


def _bounds(co: PathCoefficients, limits: RetimeLimits) -> Arr:
    """(N, 2m + 1) the largest k^2 each effort (then lambda) and each speed allows at each point."""
    bound = limits.bounds
    b, c = co.b, co.c
    with np.errstate(divide="ignore", invalid="ignore"):
        effort = np.where(b > 0, (bound - c) / b, np.where(b < 0, (bound + c) / -b, np.inf))
        speed = np.where(co.w != 0, limits.velocity**2 / co.w**2, np.inf)
    out = np.hstack([effort, speed])
    return np.where(np.isnan(out), np.inf, out)


def _ground_bounds(g: GroundPath, k2: float) -> Arr:
    """(N, R) the largest k^2 each ground row allows (G (y_b k^2 + y_c) <= 0), the lateral share taken at ``k2``."""
    share = g.share(g.yb * k2 + g.yc)
    mat = g.matrix(share)
    rb, rc = (np.einsum("nry,ny->nr", mat, y) for y in (g.yb, g.yc))
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(rb > 0, -rc / rb, np.inf)
    return np.where(np.isnan(out), np.inf, out)


def _jerk_bounds(robot: Robot, path: GeometricPath, s: Arr, jerk: Arr | None) -> Arr:
    """(N, m) the largest k^2 each actuator's jerk limit allows: k^3 |q_sss| <= J."""
    if jerk is None:
        return np.zeros((len(s), 0))
    qsss = np.abs(jerk_terms(robot, path, s).qsss)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(qsss > 0, (jerk / qsss) ** (2.0 / 3.0), np.inf)
    return np.where(np.isnan(out), np.inf, out)


def _all_bounds(
    robot: Robot,
    path: GeometricPath,
    co: PathCoefficients,
    limits: RetimeLimits,
    ground: GroundOptions | None,
    jerk: Arr | None,
) -> tuple[Arr, list[str], list[str]]:
    """(N, C) the largest k^2 every limit allows at each point of ``co``, with each column's name and kind."""
    m = len(limits.names)
    names = [*limits.quantity_names, *limits.names]
    kinds = ["effort"] * m + ["lateral force"] + ["speed"] * m
    parts = [_bounds(co, limits)]
    g, _ = ground_for(robot, co, ground)
    if g is not None:
        k2 = float(np.min(parts[0]))
        for _ in range(3):  # the lateral share at the k^2 found, then again (it changes slowly with k)
            gb = _ground_bounds(g, k2 if np.isfinite(k2) else 0.0)
            k2 = min(float(np.min(parts[0])), float(np.min(gb)))
        parts.append(gb)
        names += list(g.names)
        kinds += list(g.kinds)
    if jerk is not None:
        parts.append(_jerk_bounds(robot, path, co.s, jerk))
        names += list(limits.names)
        kinds += ["jerk"] * m
    return np.hstack(parts), names, kinds


def scaled_motion(path: GeometricPath, k: float, t: Arr) -> Motion:
    """q(k t) and its exact derivatives k q_s, k^2 q_ss, k^3 q_sss at times ``t`` [s] (the platform's jerk too,
    where the path gives it)."""
    p = path.sample(np.minimum(k * np.asarray(t, dtype=float), path.length))
    platform = None if p.platform_jerk is None else k**3 * p.platform_jerk
    return Motion(np.asarray(t, dtype=float), p.q, k * p.q_dot, k**2 * p.q_ddot, k**3 * p.joint_jerk, platform)


def scale_uniformly(
    robot: Robot,
    path: GeometricPath,
    *,
    grid: int = 1000,
    margin: float = 1.0,
    lateral_force: float | None = None,
    dt: float = 0.01,
    max_samples: int | None = None,
    ground: GroundOptions | None = None,
    jerk_limits: Arr | None = None,
    allow_unlimited: bool = False,
) -> UniformScaling:
    """The fastest uniform time scaling of ``path`` within the actuator limits (times ``margin``).

    ``ground``: the tip-over, load and friction conditions too (None: none). ``jerk_limits`` (m,) per actuator
    [rad/s^3 or m/s^3, inf: none]: k^3 |q_sss| stays below them (None: no jerk limit).
    ``max_samples``: the most samples of the scaled motion (default :data:`mobman.motion.MAX_SAMPLES`).

    Raises:
        RetimeError: an actuator without limits (unless ``allow_unlimited``), a limit broken at rest, or
            nothing bounds the speed.
        BudgetError: the scaled motion would have more than ``max_samples`` samples.
    """
    if isinstance(grid, bool) or not isinstance(grid, (int, np.integer)) or grid < 3:
        raise RetimeError(f"the grid needs at least 3 points, got {grid!r}")
    limits = urdf_limits(robot, margin, lateral_force)
    if not allow_unlimited:
        check_limited(limits, robot)
    s = path.grid(2 * grid - 1)
    co = path_coefficients(robot, path.sample(s))
    check_standstill(robot, co, limits)
    bounds, names, kinds = _all_bounds(robot, path, co, limits, ground, jerk_limits)
    for _ in range(2):
        i = int(np.argmin(np.min(bounds, axis=1)))
        lo, hi = co.s[max(i - 1, 0)], co.s[min(i + 1, len(co.s) - 1)]
        start = co.wheel_angle[max(i - 1, 0)]
        co = path_coefficients(robot, path.sample(np.linspace(lo, hi, ZOOM)), start)
        check_standstill(robot, co, limits)
        bounds, names, kinds = _all_bounds(robot, path, co, limits, ground, jerk_limits)
    i, j = (int(x) for x in np.unravel_index(int(np.argmin(bounds)), bounds.shape))
    k2 = float(bounds[i, j])
    if not np.isfinite(k2):
        raise RetimeError("no limit bounds the speed of this path: give its actuators effort or velocity limits")
    k = float(np.sqrt(k2 * (1 - SAFETY)))
    duration = path.length / k
    motion = scaled_motion(path, k, output_times(duration, dt, max_samples, robot.model.nv))
    at_s = float(co.s[i])
    return UniformScaling(k, duration, path.length, names[j], kinds[j], at_s, at_s / k, limits, motion,
                          torques(robot, motion))  # fmt: skip


def smoothness(result: TorqueResult) -> tuple[float, float]:
    """Peak |jerk| of the arm joints [rad/s^3 or m/s^3] and peak |d tau / dt| [N m/s], by finite differences.

    On the samples of the motion (so a jump of acceleration or torque shows as jump / dt).
    """
    t = result.motion.t
    step = np.diff(t)[:, None]
    jerk = np.diff(result.motion.q_ddot[:, 3:], axis=0) / step
    rate = np.diff(result.tau, axis=0) / step
    return float(np.max(np.abs(jerk), initial=0.0)), float(np.max(np.abs(rate), initial=0.0))
