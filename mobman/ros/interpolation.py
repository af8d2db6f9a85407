"""Through trajectory points as ros2_control's joint_trajectory_controller interpolates them.

Between two points the controller (``interpolation_method: splines``, its
default) uses the richest polynomial both points allow:

- positions, velocities and accelerations at both: a quintic that meets all six values
  (c_0 = p_0, c_1 = v_0, c_2 = a_0 / 2 and, with d = p_1 - p_0 and the segment's length h,
  c_3 = (20 d - (8 v_1 + 12 v_0) h - (3 a_0 - a_1) h^2) / (2 h^3),
  c_4 = (-30 d + (14 v_1 + 16 v_0) h + (3 a_0 - 2 a_1) h^2) / (2 h^4),
  c_5 = (12 d - 6 (v_1 + v_0) h - (a_0 - a_1) h^2) / (2 h^5));
- positions and velocities: the cubic Hermite polynomial
  (c_2 = (3 d - (2 v_0 + v_1) h) / h^2, c_3 = (-2 d + (v_0 + v_1) h) / h^3);
- positions only: a straight line (its velocity jumps at the points).

Outside the points' span the motion continues from the nearer end with that end's velocity and
acceleration and zero jerk: mobman's out-of-span rule (a trajectory that ends at rest holds).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mobman.errors import TrajectoryError
from mobman.motion import check_times

Arr = NDArray[np.float64]


def _coefficients(h: Arr, p: Arr, v: Arr | None, a: Arr | None) -> tuple[Arr, str]:
    """(segments, 6, axes) polynomial coefficients in the local time of each segment, and its kind."""
    n_seg, n_axes = len(h), p.shape[1]
    c = np.zeros((n_seg, 6, n_axes))
    hh = h[:, None]
    d = p[1:] - p[:-1]
    c[:, 0] = p[:-1]
    if v is None:
        c[:, 1] = d / hh
        return c, "linear"
    v0, v1 = v[:-1], v[1:]
    c[:, 1] = v0
    if a is None:
        c[:, 2] = (3 * d - (2 * v0 + v1) * hh) / hh**2
        c[:, 3] = (-2 * d + (v0 + v1) * hh) / hh**3
        return c, "cubic"
    a0, a1 = a[:-1], a[1:]
    c[:, 2] = a0 / 2
    c[:, 3] = (20 * d - (8 * v1 + 12 * v0) * hh - (3 * a0 - a1) * hh**2) / (2 * hh**3)
    c[:, 4] = (-30 * d + (14 * v1 + 16 * v0) * hh + (3 * a0 - 2 * a1) * hh**2) / (2 * hh**4)
    c[:, 5] = (12 * d - 6 * (v1 + v0) * hh - (a0 - a1) * hh**2) / (2 * hh**5)
    return c, "quintic"


class PointTrajectory:
    """Points (t_i, p_i[, v_i[, a_i]]) of n axes joined as the joint_trajectory_controller joins them.

    Args:
        t: (N,) strictly increasing times [s], N >= 2.
        positions: (N, n) [rad or m]; velocities, accelerations: (N, n) or None (not given).
        source: what the points are, for messages.
    """

    def __init__(
        self,
        t: ArrayLike,
        positions: ArrayLike,
        velocities: ArrayLike | None = None,
        accelerations: ArrayLike | None = None,
        source: str = "trajectory",
    ) -> None:
        try:
            tt = check_times(t)
        except TrajectoryError as exc:
            raise TrajectoryError(f"{source}: {exc}") from None
        arrays: list[Arr | None] = []
        for what, values in (("positions", positions), ("velocities", velocities), ("accelerations", accelerations)):
            if values is None:
                arrays.append(None)
                continue
            arr = np.asarray(values, dtype=float)
            arr = arr[:, None] if arr.ndim == 1 else arr
            if arr.ndim != 2 or arr.shape[0] != tt.size:
                raise TrajectoryError(f"{source}: {what} have shape {arr.shape} for {tt.size} times")
            bad = np.argwhere(~np.isfinite(arr))
            if bad.size:
                raise TrajectoryError(f"{source}: {what} not finite at t={tt[bad[0][0]]} s")
            arrays.append(arr)
        p, v, a = arrays
        assert p is not None
        if a is not None and v is None:
            a = None  # the controller's rule: accelerations without velocities give a straight line
        self.t, self.p, self.v, self.a = tt, p, v, a
        self.coefficients, self.kind = _coefficients(np.diff(tt), p, v, a)

    @property
    def n_axes(self) -> int:
        return int(self.p.shape[1])

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])

    @property
    def t0(self) -> float:
        return float(self.t[0])

    @property
    def tf(self) -> float:
        return float(self.t[-1])

    def axis(self, k: int) -> _Axis:
        """Axis ``k`` alone, as a single-axis trajectory."""
        return _Axis(self, k)

    def at(self, t: ArrayLike) -> tuple[Arr, ...]:
        """Position, velocity, acceleration and jerk at times ``t`` [s], each (len(t), n).

        At a point the segment that starts there is used (the last point: the segment that ends there).
        """
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        tc = np.clip(tt, self.t[0], self.t[-1])
        i = np.clip(np.searchsorted(self.t, tc, side="right") - 1, 0, len(self.t) - 2)
        tau = (tc - self.t[i])[:, None]
        c = self.coefficients[i]
        pos = c[:, 0] + tau * (c[:, 1] + tau * (c[:, 2] + tau * (c[:, 3] + tau * (c[:, 4] + tau * c[:, 5]))))
        vel = c[:, 1] + tau * (2 * c[:, 2] + tau * (3 * c[:, 3] + tau * (4 * c[:, 4] + tau * 5 * c[:, 5])))
        acc = 2 * c[:, 2] + tau * (6 * c[:, 3] + tau * (12 * c[:, 4] + tau * 20 * c[:, 5]))
        jerk = 6 * c[:, 3] + tau * (24 * c[:, 4] + tau * 60 * c[:, 5])
        dt = (tt - tc)[:, None]
        outside = dt != 0
        pos = pos + dt * (vel + dt * acc / 2)
        vel = vel + dt * acc
        jerk = np.where(outside, 0.0, jerk)
        return pos, vel, acc, jerk


class _Axis:
    """One axis of a :class:`PointTrajectory` (a scenario's joints are single-axis)."""

    def __init__(self, trajectory: PointTrajectory, k: int) -> None:
        self.trajectory, self.k = trajectory, k
        self.t0, self.tf = trajectory.t0, trajectory.tf

    @property
    def duration(self) -> float:
        return self.trajectory.duration

    def at(self, t: ArrayLike) -> tuple[Arr, ...]:
        return tuple(x[:, self.k : self.k + 1] for x in self.trajectory.at(t))
