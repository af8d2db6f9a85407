"""A whole motion sampled on a time grid: platform and joints together.

Coordinates are the paper's, q = [x_F, y_F, phi, theta_1, ..., theta_n],
with exact time derivatives taken from the trajectories' definitions (never
finite differences).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mobman.errors import BudgetError, TrajectoryError
from mobman.trajectories.times import check_times

if TYPE_CHECKING:
    from mobman.trajectories.platform import PlatformMotion

MAX_SAMPLES = 10_000_000
"""Default budget of time samples in one motion (override: ``max_samples``, ``--max-samples``)."""
CONSISTENCY_RTOL = 1e-7
"""Sampled velocities must integrate to the positions (and accelerations to the velocities) within this
fraction of the motion's scale, beyond the integration rule's own error (see :func:`check_consistency`)."""


class JointTrajectory(Protocol):
    """Anything with ``at(t) -> (pos, vel, acc, jerk)``, arrays (len(t), n_axes)."""

    def at(self, t: ArrayLike) -> tuple[NDArray[np.float64], ...]: ...


@dataclass(frozen=True)
class Motion:
    """Samples of a motion.

    Attributes:
        t: times (N,) [s], strictly increasing.
        q: (N, 3 + n) [m, m, rad, rad...]; q_dot, q_ddot: its derivatives.
        joint_jerk: (N, n) arm joint jerks [rad/s^3].
        platform_jerk: (N, 3) d^3/dt^3 of (x_F, y_F, phi) [m/s^3, rad/s^3] where the platform motion gives it
            (:meth:`mobman.trajectories.PlatformMotion.jerk`), else None.
        base_angle: (N, len(robot.base_joints)) the base's own joint angles (wheel spins, steering and swivel
            angles) [rad] where the motion determines them beyond its samples, else None (they are then found
            from the samples: :func:`mobman.dynamics.bases.base_kinematics`). A retimed path's are functions of
            the path parameter s, found once on the path's dense grid (:func:`mobman.retime.optimal.retimed_motion`).
    """

    t: NDArray[np.float64]
    q: NDArray[np.float64]
    q_dot: NDArray[np.float64]
    q_ddot: NDArray[np.float64]
    joint_jerk: NDArray[np.float64]
    platform_jerk: NDArray[np.float64] | None = None
    base_angle: NDArray[np.float64] | None = None


def time_grid(duration: float, dt: float, max_samples: int = MAX_SAMPLES) -> NDArray[np.float64]:
    """0, dt, 2 dt, ... up to ``duration`` [s] (included when it is a whole number of steps).

    More than ``max_samples`` samples is a :class:`BudgetError`, before anything is allocated.
    """
    if not (np.isfinite(duration) and duration > 0):
        raise TrajectoryError(f"duration must be positive and finite, got {duration} s")
    if not (np.isfinite(dt) and dt > 0):
        raise TrajectoryError(f"time step must be positive and finite, got dt={dt} s")
    if dt > duration:
        raise TrajectoryError(f"time step dt={dt} s is longer than the duration {duration} s")
    steps = np.floor(duration / dt + 1e-9)
    if steps + 1 > max_samples:
        raise BudgetError("time samples", steps + 1, max_samples, "--max-samples")
    n = int(steps)
    tt = check_times(np.arange(n + 1) * dt)
    if np.any(np.diff(tt) <= 0) or tt[-1] <= tt[0]:
        raise TrajectoryError(f"time step dt={dt} s is too small to be resolved at t={duration} s")
    return tt


class JointMotions:
    """Each arm joint's own trajectory, side by side as one ``at(t)`` (in the robot's joint order).

    Every part is a single-axis trajectory (``soft_motion`` or ``poly7`` of one axis, a
    :class:`Hold`, a :class:`mobman.trajectories.sampled.SampledJoint`...) or a multi-axis one;
    their axes are concatenated in order.
    """

    def __init__(self, parts: Sequence[JointTrajectory]) -> None:
        self.parts = tuple(parts)

    def at(self, t: ArrayLike) -> tuple[NDArray[np.float64], ...]:
        samples = [part.at(t) for part in self.parts]
        n = len(np.atleast_1d(t))
        return tuple(
            np.hstack([np.asarray(s[k], dtype=float).reshape(n, -1) for s in samples]) if samples else np.zeros((n, 0))
            for k in range(4)
        )


class Hold:
    """A joint at rest at ``value`` [rad or m]."""

    def __init__(self, value: float = 0.0) -> None:
        self.value = float(value)

    def at(self, t: ArrayLike) -> tuple[NDArray[np.float64], ...]:
        n = len(np.atleast_1d(t))
        return (np.full((n, 1), self.value), *(np.zeros((n, 1)) for _ in range(3)))


def sample_motion(
    platform: PlatformMotion,
    joints: JointTrajectory,
    t: ArrayLike,
    names: Sequence[str] | None = None,
    *,
    check: bool = True,
) -> Motion:
    """Sample the platform and the arm joints at times ``t`` [s], then :func:`check_consistency`.

    ``names``: the coordinates' names for error messages (x_F, y_F, phi, then the joints).
    ``check``: run the consistency check (it needs samples fine enough to follow the motion;
    pass False for a few scattered times).
    """
    tt = check_times(t)
    pose, vel, acc = platform.at(tt)
    jp, jv, ja, jj = (np.asarray(x, dtype=float) for x in joints.at(tt))
    q = np.hstack([pose, jp])
    jerk = platform.jerk(tt)
    if jerk is not None and not np.all(np.isfinite(jerk)):
        jerk = None  # the steering accelerations fall back to finite differences
    motion = Motion(tt, q, np.hstack([vel, jv]), np.hstack([acc, ja]), jj,
                    None if jerk is None else np.asarray(jerk, dtype=float))  # fmt: skip
    for name in ("q", "q_dot", "q_ddot", "joint_jerk"):
        values = getattr(motion, name)
        bad = np.argwhere(~np.isfinite(values))
        if bad.size:
            i, k = bad[0]
            column = k + 3 if name == "joint_jerk" else k
            labels = list(names) if names is not None else []
            which = labels[column] if column < len(labels) else f"coordinate {column}"
            raise TrajectoryError(f"motion {name} of {which} is not finite at t={tt[i]} s")
    if check:
        check_consistency(motion, names)
    return motion


def _excess(change, rule, bound, values, rtol):  # type: ignore[no-untyped-def]
    scale = np.ptp(values, axis=0) + np.max(np.abs(values), axis=0)
    return np.abs(change - rule) - bound - rtol * scale - 1e-12


def _with_neighbours(d: NDArray[np.float64], x: NDArray[np.float64]) -> NDArray[np.float64]:
    """|x_1 - x_0| plus the largest second difference of x at either end of each step (which sees a kink)."""
    if len(x) > 2:
        d2 = np.abs(np.diff(x, 2, axis=0))
        return d + np.maximum(np.vstack([d2[:1], d2]), np.vstack([d2, d2[-1:]]))
    return d


def check_consistency(motion: Motion, names: Sequence[str] | None = None, rtol: float = CONSISTENCY_RTOL) -> None:
    """Check that the sampled velocities integrate to the positions, and accelerations to the velocities.

    Over each step h, the changes are compared with two-point Hermite rules:
    for the arm joints, whose jerks j are sampled too, position changes with
    h (v_0 + v_1) / 2 + h^2 (a_0 - a_1) / 10 + h^3 (j_0 + j_1) / 120 (exact for
    quintic motions) and velocity changes with h (a_0 + a_1) / 2 + h^2 (j_0 - j_1) / 12
    (exact for quartic ones); for the platform, h (v_0 + v_1) / 2 + h^2 (a_0 - a_1) / 12
    and h (a_0 + a_1) / 2. Where the highest sampled derivative has a kink or a
    jump inside a step (a jerk switch of a soft motion), the rules err by up to
    about h^k D / 8, with D that derivative's change over the step plus its
    largest second difference at either end (which sees such a kink); that is
    allowed, and so is ``rtol`` times the coordinate's range (and 1e-12). A
    larger mismatch is a :class:`TrajectoryError` naming the coordinate and the
    time: for example a profile that holds its position while its velocity stays
    non-zero.
    """
    t, q, v, a, j = motion.t, motion.q, motion.q_dot, motion.q_ddot, motion.joint_jerk
    if len(t) < 2:
        return
    labels = list(names) if names is not None else ["x_F", "y_F", "phi"] + [f"joint {i + 1}" for i in range(j.shape[1])]
    h = np.diff(t)[:, None]
    dq, dv = np.diff(q, axis=0), np.diff(v, axis=0)
    d_acc = _with_neighbours(np.abs(np.diff(a, axis=0)), a)
    rules = {
        "position": h * (v[:-1] + v[1:]) / 2 + h * h * (a[:-1] - a[1:]) / 12,
        "velocity": h * (a[:-1] + a[1:]) / 2,
    }
    bounds = {"position": h * h * d_acc / 8, "velocity": h * d_acc / 2}
    n_arm = j.shape[1]
    if n_arm:
        arm = slice(3, 3 + n_arm)
        d_jerk = _with_neighbours(np.abs(np.diff(j, axis=0)), j)
        aa, vv = a[:, arm], v[:, arm]
        rules["position"][:, arm] = (
            h * (vv[:-1] + vv[1:]) / 2 + h**2 * (aa[:-1] - aa[1:]) / 10 + h**3 * (j[:-1] + j[1:]) / 120
        )
        rules["velocity"][:, arm] = h * (aa[:-1] + aa[1:]) / 2 + h**2 * (j[:-1] - j[1:]) / 12
        bounds["position"][:, arm] = h**3 * d_jerk / 8
        bounds["velocity"][:, arm] = h**2 * d_jerk / 8
    for what, change, values in (("position", dq, q), ("velocity", dv, v)):
        bad = np.argwhere(_excess(change, rules[what], bounds[what], values, rtol) > 0)
        if bad.size:
            i, k = bad[0]
            source = "velocities" if what == "position" else "accelerations"
            raise TrajectoryError(
                f"the motion of {labels[k]} is inconsistent at t={t[i]:.6g} s: its {source} do not integrate to its "
                f"{what} (change {change[i, k]:.6g}, expected {rules[what][i, k]:.6g}); a trajectory must continue "
                "its motion outside its span (see the README's out-of-span rule)"
            )
