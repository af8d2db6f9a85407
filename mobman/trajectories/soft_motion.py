"""Soft motion: the 7-segment jerk-bounded profile of Eq. (15)-(17).

Each axis follows seven cubic segments whose jerk is +-J_max or 0
(Broquere et al. 2009): jerk +J, acceleration held at +A, jerk -J, cruise at
the peak velocity, jerk -J, acceleration held at -A, jerk +J. Segments 2, 4
and 6 vanish when the acceleration or velocity bound is not reached.

This module plans rest-to-rest moves, time-optimally: for a displacement D
the profile reaches V_max when D is long enough, otherwise the highest peak
velocity whose profile covers exactly D. With several axes, every axis
shares the same seven intervals and moves on a straight line in joint space
(as Broquere's planner does): the path parameter s in [0, 1] is planned with
the tightest of the limits J_i / |D_i|, A_i / |D_i|, V_i / |D_i|.

Evaluation is exact (Eq. (15)-(17) integrated segment by segment) and
vectorised over time. Outside [0, duration] the state at the nearer end is
returned.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mobman.errors import TrajectoryError

State = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]
SEGMENT_JERK_SIGNS = np.array([1.0, 0.0, -1.0, 0.0, -1.0, 0.0, 1.0])


def rest_to_rest_segments(d: ArrayLike, jmax: ArrayLike, amax: ArrayLike, vmax: ArrayLike) -> NDArray[np.float64]:
    """Time-optimal segment durations (..., 7) [s] for a rest-to-rest move of d >= 0.

    Closed form: with peak velocity vp, the acceleration phase lasts
    t_j = A/J, t_a = vp/A - A/J when vp >= A^2/J (A reached), else
    t_j = sqrt(vp/J), t_a = 0; accelerating and braking cover vp (2 t_j + t_a).
    """
    d, j, a, v = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (d, jmax, amax, vmax)))
    knee = a * a / j  # peak velocity from which A is reached
    full = np.where(v >= knee, v * (v / a + a / j), 2.0 * v * np.sqrt(v / j))
    cruise = d >= full
    # Peak velocity without cruise: solve the distance equation for vp.
    vp_a = 0.5 * (-knee + np.sqrt(knee * knee + 4.0 * a * d))  # A reached
    vp_j = np.cbrt(j) * np.cbrt(d / 2.0) ** 2  # A not reached
    reach_a = d >= 2.0 * a**3 / (j * j)
    vp = np.where(cruise, v, np.where(reach_a, vp_a, vp_j))
    tj = np.where(vp >= knee, a / j, np.sqrt(vp / j))
    ta = np.where(vp >= knee, vp / a - a / j, 0.0)
    tv = np.where(cruise, (d - full) / np.where(v > 0, v, 1.0), 0.0)
    ta = np.maximum(ta, 0.0)
    return np.stack([tj, ta, tj, np.maximum(tv, 0.0), tj, ta, tj], axis=-1)


@dataclass(frozen=True)
class SoftMotion:
    """A 7-segment profile per axis.

    Attributes:
        start: initial position per axis (n_axes,).
        segment_durations: (n_axes, 7) [s].
        segment_jerks: (n_axes, 7), the constant jerk of each segment [unit/s^3].
        v0, a0: initial velocity and acceleration per axis.
    """

    start: NDArray[np.float64]
    segment_durations: NDArray[np.float64]
    segment_jerks: NDArray[np.float64]
    v0: NDArray[np.float64]
    a0: NDArray[np.float64]

    @property
    def n_axes(self) -> int:
        return self.start.shape[0]

    @property
    def durations(self) -> NDArray[np.float64]:
        """Each axis's duration [s], (n_axes,)."""
        return self.segment_durations.sum(axis=1)

    @property
    def duration(self) -> float:
        """Time until every axis has arrived [s]."""
        return float(self.durations.max()) if self.n_axes else 0.0

    def _knots(self) -> tuple[NDArray[np.float64], ...]:
        """Segment start times and the state (p, v, a) at each segment start: (n_axes, 8)."""
        dt, jk = self.segment_durations, self.segment_jerks
        n = self.n_axes
        t = np.zeros((n, 8))
        p, v, a = (np.zeros((n, 8)) for _ in range(3))
        p[:, 0], v[:, 0], a[:, 0] = self.start, self.v0, self.a0
        for k in range(7):
            h = dt[:, k]
            t[:, k + 1] = t[:, k] + h
            a[:, k + 1] = a[:, k] + jk[:, k] * h
            v[:, k + 1] = v[:, k] + a[:, k] * h + jk[:, k] * h**2 / 2
            p[:, k + 1] = p[:, k] + v[:, k] * h + a[:, k] * h**2 / 2 + jk[:, k] * h**3 / 6
        return t, p, v, a

    def at(self, t: ArrayLike) -> State:
        """Position, velocity, acceleration and jerk at ``t`` [s].

        ``t`` a float gives arrays of shape (n_axes,), an array gives
        (len(t), n_axes). Before 0 the start state; after an axis's end its
        final state (held with zero jerk and acceleration at rest).
        """
        t_arr = np.asarray(t, dtype=float)
        if not np.all(np.isfinite(t_arr)):
            raise TrajectoryError("sample times must be finite")
        scalar = t_arr.ndim == 0
        tt = np.atleast_1d(t_arr)
        knots, p, v, a = self._knots()
        n = self.n_axes
        out = [np.empty((len(tt), n)) for _ in range(4)]
        for i in range(n):
            ti = np.clip(tt, 0.0, knots[i, 7])
            k = np.clip(np.searchsorted(knots[i, 1:7], ti, side="right"), 0, 6)
            h = ti - knots[i, k]
            jk = self.segment_jerks[i, k]
            # Outside [0, end] the nearer end state is held: zero jerk.
            jk = np.where((tt < 0.0) | (tt >= knots[i, 7]), 0.0, jk)
            out[3][:, i] = jk
            out[2][:, i] = a[i, k] + self.segment_jerks[i, k] * h
            out[1][:, i] = v[i, k] + a[i, k] * h + self.segment_jerks[i, k] * h**2 / 2
            out[0][:, i] = p[i, k] + v[i, k] * h + a[i, k] * h**2 / 2 + self.segment_jerks[i, k] * h**3 / 6
        if scalar:
            return out[0][0], out[1][0], out[2][0], out[3][0]
        return out[0], out[1], out[2], out[3]


def _axes(name: str, value: ArrayLike, n: int | None = None) -> NDArray[np.float64]:
    try:
        arr = np.atleast_1d(np.asarray(value, dtype=float))
    except (TypeError, ValueError) as exc:
        raise TrajectoryError(f"{name} must be a number or an array of numbers, got {value!r}") from exc
    if arr.ndim != 1:
        raise TrajectoryError(f"{name} must be a scalar or a 1-D array of axes, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise TrajectoryError(f"{name} must be finite, got {arr.tolist()}")
    if n is not None and arr.shape[0] not in (1, n):
        raise TrajectoryError(f"{name} has {arr.shape[0]} axes, expected {n}")
    return arr if n is None else np.broadcast_to(arr, (n,)).copy()


def soft_motion(start: ArrayLike, goal: ArrayLike, *, jmax: ArrayLike, amax: ArrayLike, vmax: ArrayLike) -> SoftMotion:
    """Time-optimal rest-to-rest soft motion from ``start`` to ``goal``, all axes in step.

    Args:
        start, goal: positions per axis (scalars or arrays of n axes).
        jmax: jerk bound per axis [unit/s^3], > 0.
        amax: acceleration bound per axis [unit/s^2], > 0.
        vmax: velocity bound per axis [unit/s], > 0.
    """
    p0, p1 = _axes("start", start), _axes("goal", goal)
    n = max(p0.shape[0], p1.shape[0])
    p0, p1 = _axes("start", p0, n), _axes("goal", p1, n)
    limits = {}
    for name, value in (("jmax", jmax), ("amax", amax), ("vmax", vmax)):
        arr = _axes(name, value, n)
        if np.any(arr <= 0):
            raise TrajectoryError(f"{name} must be positive, got {arr.tolist()}")
        limits[name] = arr
    delta = p1 - p0
    moving = np.abs(delta) > 0
    if not np.any(moving):
        return SoftMotion(p0, np.zeros((n, 7)), np.zeros((n, 7)), np.zeros(n), np.zeros(n))
    mag = np.abs(delta[moving])
    js = np.min(limits["jmax"][moving] / mag)
    as_ = np.min(limits["amax"][moving] / mag)
    vs = np.min(limits["vmax"][moving] / mag)
    seg = rest_to_rest_segments(1.0, js, as_, vs)
    durations = np.broadcast_to(seg, (n, 7)).copy()
    jerks = delta[:, None] * (js * SEGMENT_JERK_SIGNS)[None, :]
    return SoftMotion(p0, durations, jerks, np.zeros(n), np.zeros(n))
