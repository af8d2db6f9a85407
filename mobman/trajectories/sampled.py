"""Joint motion from samples (a real robot's log, another planner): an interpolating quintic spline.

The spline (scipy ``make_interp_spline``, degree 5, not-a-knot ends)
passes through every sample and is C^4, so velocity, acceleration and jerk
are continuous. What that does to torques: a spline reproduces smooth data
to O(dt^6) in position, but noise in the samples is differentiated too; its
effect on acceleration, hence on the inertial part of the torques, grows
like noise / dt^2. With ``smoothing`` > 0 a penalised cubic smoothing
spline (scipy ``make_smoothing_spline``, lam = smoothing) replaces it: it no
longer passes through the samples, its acceleration is continuous and its
jerk piecewise constant, and it damps that noise at the cost of rounding
fast features of the motion. Outside the samples' span the motion continues
with its boundary acceleration (zero jerk), like every trajectory here.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

import mobman.memory as memory
from mobman.errors import TrajectoryError
from mobman.trajectories.times import check_times


class SampledJoint:
    """One joint's positions at strictly increasing times, as a smooth trajectory."""

    def __init__(self, t: ArrayLike, position: ArrayLike, smoothing: float = 0.0, source: str = "samples") -> None:
        try:
            tt = check_times(t)
        except TrajectoryError as exc:
            raise TrajectoryError(f"{source}: {exc}") from None
        p = np.asarray(position, dtype=float)
        if p.shape != tt.shape:
            raise TrajectoryError(f"{source}: {p.size} positions for {tt.size} times")
        bad = np.flatnonzero(~np.isfinite(p))
        if bad.size:
            raise TrajectoryError(f"{source}: position is not finite at t={tt[bad[0]]} s")
        if not (np.isfinite(smoothing) and smoothing >= 0):
            raise TrajectoryError(f"{source}: smoothing must be non-negative, got {smoothing}")
        if smoothing == 0 and len(tt) < 6:
            raise TrajectoryError(f"{source}: an interpolating quintic spline needs at least 6 samples, got {len(tt)}")
        if smoothing > 0 and len(tt) < 5:
            raise TrajectoryError(f"{source}: a smoothing spline needs at least 5 samples, got {len(tt)}")
        memory.check(memory.spline_bytes(len(tt)), f"a spline through {len(tt)} samples of {source}")
        self.t0, self.tf = float(tt[0]), float(tt[-1])
        from scipy.interpolate import make_interp_spline, make_smoothing_spline  # (0.3 s: only where sampled)

        self.spline = make_interp_spline(tt, p, k=5) if smoothing == 0 else make_smoothing_spline(tt, p, lam=smoothing)
        self.derivatives = [self.spline.derivative(k) for k in (1, 2, 3)]

    @property
    def duration(self) -> float:
        return self.tf - self.t0

    def at(self, t: ArrayLike) -> tuple[NDArray[np.float64], ...]:
        """Position, velocity, acceleration, jerk, each (len(t), 1).

        Outside the samples' span the motion continues from the nearer end with that end's
        acceleration and zero jerk (the out-of-span rule of every trajectory).
        """
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        tc = np.clip(tt, self.t0, self.tf)
        p, v, a, j = self.spline(tc), *(d(tc) for d in self.derivatives)
        dt = tt - tc
        outside = dt != 0
        p = p + dt * (v + dt * a / 2)
        v = v + dt * a
        j = np.where(outside, 0.0, j)
        return tuple(np.asarray(x, dtype=float)[:, None] for x in (p, v, a, j))
