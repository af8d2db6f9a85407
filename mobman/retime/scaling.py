"""The jerk-bounded variant: the whole motion played faster or slower, q_k(t) = q(k t).

Scaling the soft-motion profiles' limits as J k^3, A k^2, V k and the
platform's time law by k together gives exactly q_k(t) = q(k t): the shape
of the paper's jerk-bounded motion is kept, its jerk scaled by k^3. With
s = k t (s' = k, s'' = 0) every effort is tau = b(s) k^2 + c(s) and every
speed w(s) k, so the largest k within the limits is a closed form at each
path point: k^2 <= (E - c) / b for b > 0, (E + c) / (-b) for b < 0,
V^2 / w^2 for the speeds. It is the minimum over a dense sampling of the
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
from mobman.retime.limits import RetimeLimits, check_standstill, urdf_limits
from mobman.retime.optimal import SAFETY, output_times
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
        limiting: the actuator (or "lambda") that reaches its limit; kind: "effort", "speed" or "lateral force".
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


def scaled_motion(path: GeometricPath, k: float, t: Arr) -> Motion:
    """q(k t) and its exact derivatives k q_s, k^2 q_ss, k^3 q_sss at times ``t`` [s]."""
    p = path.sample(np.minimum(k * np.asarray(t, dtype=float), path.length))
    return Motion(np.asarray(t, dtype=float), p.q, k * p.q_dot, k**2 * p.q_ddot, k**3 * p.joint_jerk)


def scale_uniformly(
    robot: Robot,
    path: GeometricPath,
    *,
    grid: int = 1000,
    margin: float = 1.0,
    lateral_force: float | None = None,
    dt: float = 0.01,
    max_samples: int | None = None,
) -> UniformScaling:
    """The fastest uniform time scaling of ``path`` within the URDF limits (times ``margin``).

    ``max_samples``: the most samples of the scaled motion (default :data:`mobman.motion.MAX_SAMPLES`).

    Raises:
        RetimeError: a limit broken at rest, or nothing bounds the speed.
        BudgetError: the scaled motion would have more than ``max_samples`` samples.
    """
    if isinstance(grid, bool) or not isinstance(grid, (int, np.integer)) or grid < 3:
        raise RetimeError(f"the grid needs at least 3 points, got {grid!r}")
    limits = urdf_limits(robot, margin, lateral_force)
    s = path.grid(2 * grid - 1)
    co = path_coefficients(robot, path.sample(s))
    check_standstill(robot, co, limits)
    bounds = _bounds(co, limits)
    for _ in range(2):
        i = int(np.argmin(np.min(bounds, axis=1)))
        lo, hi = co.s[max(i - 1, 0)], co.s[min(i + 1, len(co.s) - 1)]
        start = co.wheel_angle[max(i - 1, 0)]
        co = path_coefficients(robot, path.sample(np.linspace(lo, hi, ZOOM)), start)
        check_standstill(robot, co, limits)
        bounds = _bounds(co, limits)
    i, j = (int(x) for x in np.unravel_index(int(np.argmin(bounds)), bounds.shape))
    k2 = float(bounds[i, j])
    if not np.isfinite(k2):
        raise RetimeError("no limit bounds the speed of this path: give its actuators effort or velocity limits")
    k = float(np.sqrt(k2 * (1 - SAFETY)))
    m = len(limits.names)
    name = limits.quantity_names[j] if j <= m else limits.names[j - m - 1]
    kind = "speed" if j > m else ("lateral force" if j == m else "effort")
    duration = path.length / k
    motion = scaled_motion(path, k, output_times(duration, dt, max_samples))
    at_s = float(co.s[i])
    return UniformScaling(k, duration, path.length, name, kind, at_s, at_s / k, limits, motion, torques(robot, motion))


def smoothness(result: TorqueResult) -> tuple[float, float]:
    """Peak |jerk| of the arm joints [rad/s^3 or m/s^3] and peak |d tau / dt| [N m/s], by finite differences.

    On the samples of the motion (so a jump of acceleration or torque shows as jump / dt).
    """
    t = result.motion.t
    step = np.diff(t)[:, None]
    jerk = np.diff(result.motion.q_ddot[:, 3:], axis=0) / step
    rate = np.diff(result.tau, axis=0) / step
    return float(np.max(np.abs(jerk), initial=0.0)), float(np.max(np.abs(rate), initial=0.0))
