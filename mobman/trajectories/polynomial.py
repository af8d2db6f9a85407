"""Polynomial joint trajectories: Eq. (18)/(19) and its lower orders.

A polynomial of order 2m - 1 meets m boundary conditions at each end
(position, velocity, acceleration, jerk for m = 4: the seventh-order
polynomial of Eq. (18), coefficients from Eq. (19)). Eq. (19) written in raw
time is a Vandermonde system whose condition number grows like tf^14; here
it is solved in normalised time s = (t - t0) / T, T = tf - t0, where the
matrix is fixed and well conditioned, and the k-th derivative condition is
scaled by T^k. That matrix has integer entries, so its inverse is computed
once in exact rational arithmetic: the coefficients of a rest-to-rest motion
are then exact (35, -84, 70, -20 for Eq. (18)), and so are its end states
(no rounding left in the boundary acceleration that the out-of-span rule
below would carry on).

Outside [t0, tf] a trajectory continues with its boundary acceleration
(zero jerk), the rule of every joint trajectory here: after tf,
p = pf + vf dt + af dt^2/2, v = vf + af dt, a = af with dt = t - tf, and
likewise backwards from the start state before t0. A polynomial that ends
at rest (vf = af = 0) therefore holds its goal.
"""

from __future__ import annotations

from fractions import Fraction
from functools import cache
from math import factorial

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mobman.errors import TrajectoryError

State = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]


def _boundary_matrix(m: int) -> list[list[Fraction]]:
    """Rows: derivative d = 0..m-1 at s = 0, then at s = 1, of sum_k c_k s^k (exact integers)."""
    n = 2 * m
    out = [[Fraction(0)] * n for _ in range(n)]
    for d in range(m):
        out[d][d] = Fraction(factorial(d))
        for k in range(d, n):
            out[m + d][k] = Fraction(factorial(k) // factorial(k - d))
    return out


@cache
def _boundary_inverse(m: int) -> NDArray[np.float64]:
    """The inverse of :func:`_boundary_matrix` by Gauss-Jordan elimination on fractions, rounded once to floats."""
    a = _boundary_matrix(m)
    n = len(a)
    inv = [[Fraction(int(i == j)) for j in range(n)] for i in range(n)]
    for col in range(n):
        pivot = next(r for r in range(col, n) if a[r][col] != 0)
        a[col], a[pivot], inv[col], inv[pivot] = a[pivot], a[col], inv[pivot], inv[col]
        scale = a[col][col]
        a[col] = [x / scale for x in a[col]]
        inv[col] = [x / scale for x in inv[col]]
        for r in range(n):
            if r != col and a[r][col] != 0:
                f = a[r][col]
                a[r] = [x - f * y for x, y in zip(a[r], a[col])]
                inv[r] = [x - f * y for x, y in zip(inv[r], inv[col])]
    return np.array([[float(x) for x in row] for row in inv])


class PolynomialTrajectory:
    """One polynomial per axis on [t0, tf], in normalised time.

    Attributes:
        t0, tf: start and end times [s].
        coefficients: (n_axes, order + 1), c_k of s^k with s = (t - t0) / (tf - t0).
    """

    def __init__(self, t0: float, tf: float, coefficients: NDArray[np.float64]) -> None:
        self.t0, self.tf = float(t0), float(tf)
        self.coefficients = coefficients

    @property
    def duration(self) -> float:
        """tf - t0 [s]."""
        return self.tf - self.t0

    @property
    def order(self) -> int:
        return self.coefficients.shape[1] - 1

    @property
    def n_axes(self) -> int:
        return self.coefficients.shape[0]

    def at(self, t: ArrayLike) -> State:
        """Position, velocity, acceleration and jerk at ``t`` [s].

        ``t`` a float gives arrays of shape (n_axes,); an array gives
        (len(t), n_axes). Outside [t0, tf] the state continues from the
        nearer end with that end's acceleration and zero jerk.
        """
        t_arr = np.asarray(t, dtype=float)
        if not np.all(np.isfinite(t_arr)):
            raise TrajectoryError("sample times must be finite")
        scalar = t_arr.ndim == 0
        tt = np.atleast_1d(t_arr)
        span = self.duration
        s = np.clip((tt - self.t0) / span, 0.0, 1.0)[:, None]
        c = self.coefficients
        out = []
        for d in range(4):
            # d-th derivative in s: sum_k k!/(k-d)! c_k s^(k-d), by Horner
            acc = np.zeros((len(tt), self.n_axes))
            for k in range(self.order, d - 1, -1):
                acc = acc * s + (factorial(k) / factorial(k - d)) * c[:, k]
            out.append(acc / span**d)
        dt = (tt - np.clip(tt, self.t0, self.tf))[:, None]  # time beyond the nearer end, 0 inside
        outside = dt != 0
        if np.any(outside):
            p, v, a, j = out
            out = [p + dt * (v + dt * a / 2), v + dt * a, a, np.where(outside, 0.0, j)]
        if scalar:
            return out[0][0], out[1][0], out[2][0], out[3][0]
        return out[0], out[1], out[2], out[3]


def _boundary(values: object, m: int, name: str) -> NDArray[np.float64]:
    try:
        arr = [np.atleast_1d(np.asarray(x, dtype=float)) for x in values]  # type: ignore[attr-defined]
    except (TypeError, ValueError) as exc:
        raise TrajectoryError(f"{name} must be a tuple of {m} numbers or arrays, got {values!r}") from exc
    if len(arr) != m:
        raise TrajectoryError(f"{name} must give {m} values (position up to derivative {m - 1}), got {len(arr)}")
    try:
        stacked = np.broadcast_arrays(*arr)
    except ValueError as exc:
        raise TrajectoryError(f"{name} values have mismatched shapes: {[a.shape for a in arr]}") from exc
    out = np.stack(stacked)
    if out.ndim != 2:
        raise TrajectoryError(f"{name} values must be scalars or 1-D arrays of axes")
    if not np.all(np.isfinite(out)):
        raise TrajectoryError(f"{name} holds NaN or infinite values: {out.tolist()}")
    return out  # (m, n_axes)


MIN_SPAN = 1e-9
"""Shortest polynomial span tf - t0 [s]: below it the derivatives (1/T^k) overflow."""


def polynomial(t0: float, tf: float, start: object, goal: object, m: int) -> PolynomialTrajectory:
    """Polynomial of order 2m - 1 meeting m boundary conditions at each end."""
    for name, value in (("t0", t0), ("tf", tf)):
        if not isinstance(value, (int, float, np.floating, np.integer)) or not np.isfinite(value):
            raise TrajectoryError(f"{name} must be a finite number, got {value!r}")
    if not tf > t0:
        raise TrajectoryError(f"tf must be after t0, got t0={t0} s, tf={tf} s")
    if tf - t0 < MIN_SPAN:
        raise TrajectoryError(
            f"tf - t0 = {tf - t0:.3g} s is shorter than {MIN_SPAN:g} s: derivatives of order {2 * m - 1} over such a "
            f"span overflow (t0={t0} s, tf={tf} s)"
        )
    b0, b1 = _boundary(start, m, "start"), _boundary(goal, m, "goal")
    try:
        b0, b1 = np.broadcast_arrays(b0, b1)
    except ValueError as exc:
        raise TrajectoryError(f"start has {b0.shape[1]} axes but goal has {b1.shape[1]}") from exc
    span = tf - t0
    scale = span ** np.arange(m)[:, None]
    rhs = np.vstack([b0 * scale, b1 * scale])  # (2m, n_axes)
    coefficients = (_boundary_inverse(m) @ rhs).T
    return PolynomialTrajectory(t0, tf, coefficients)


def poly7(t0: float, tf: float, start: object, goal: object) -> PolynomialTrajectory:
    """Eq. (18)/(19): seventh order, start and goal = (position, velocity, acceleration, jerk)."""
    return polynomial(t0, tf, start, goal, 4)


def poly5(t0: float, tf: float, start: object, goal: object) -> PolynomialTrajectory:
    """Fifth order, start and goal = (position, velocity, acceleration)."""
    return polynomial(t0, tf, start, goal, 3)


def poly3(t0: float, tf: float, start: object, goal: object) -> PolynomialTrajectory:
    """Third order, start and goal = (position, velocity)."""
    return polynomial(t0, tf, start, goal, 2)
