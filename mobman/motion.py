"""A whole motion sampled on a time grid: platform and joints together.

Coordinates are the paper's, q = [x_F, y_F, phi, theta_1, ..., theta_n],
with exact time derivatives taken from the trajectories' definitions (never
finite differences).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mobman.errors import TrajectoryError
from mobman.trajectories.platform import PlatformMotion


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
    """

    t: NDArray[np.float64]
    q: NDArray[np.float64]
    q_dot: NDArray[np.float64]
    q_ddot: NDArray[np.float64]
    joint_jerk: NDArray[np.float64]


def check_times(t: ArrayLike) -> NDArray[np.float64]:
    """``t`` as a float array, or a :class:`TrajectoryError` naming the bad value."""
    tt = np.asarray(t, dtype=float)
    if tt.ndim != 1 or tt.size < 2:
        raise TrajectoryError(f"times must be a 1-D array of at least 2 samples, got shape {tt.shape}")
    bad = np.flatnonzero(~np.isfinite(tt))
    if bad.size:
        raise TrajectoryError(f"time {tt[bad[0]]} at sample {bad[0]} is not finite")
    step = np.diff(tt)
    bad = np.flatnonzero(step <= 0)
    if bad.size:
        i = bad[0]
        raise TrajectoryError(f"times must increase strictly: t[{i + 1}]={tt[i + 1]} s follows t[{i}]={tt[i]} s")
    return tt


def time_grid(duration: float, dt: float) -> NDArray[np.float64]:
    """0, dt, 2 dt, ... up to ``duration`` [s] (included when it is a whole number of steps)."""
    if not (np.isfinite(duration) and duration > 0):
        raise TrajectoryError(f"duration must be positive and finite, got {duration} s")
    if not (np.isfinite(dt) and dt > 0):
        raise TrajectoryError(f"time step must be positive and finite, got dt={dt} s")
    if dt > duration:
        raise TrajectoryError(f"time step dt={dt} s is longer than the duration {duration} s")
    n = int(np.floor(duration / dt + 1e-9))
    return check_times(np.arange(n + 1) * dt)


def sample_motion(platform: PlatformMotion, joints: JointTrajectory, t: ArrayLike) -> Motion:
    """Sample the platform and the arm joints at times ``t`` [s]."""
    tt = check_times(t)
    pose, vel, acc = platform.at(tt)
    jp, jv, ja, jj = (np.asarray(x, dtype=float) for x in joints.at(tt))
    q = np.hstack([pose, jp])
    motion = Motion(tt, q, np.hstack([vel, jv]), np.hstack([acc, ja]), jj)
    for name in ("q", "q_dot", "q_ddot", "joint_jerk"):
        values = getattr(motion, name)
        bad = np.argwhere(~np.isfinite(values))
        if bad.size:
            i = bad[0][0]
            raise TrajectoryError(f"motion {name} is not finite at t={tt[i]} s")
    return motion
