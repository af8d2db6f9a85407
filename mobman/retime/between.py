"""The constrained quantities between the grid points of a time law, where the grid does not look.

On an interval [s_i, s_i+1] with s'' = u constant, s'^2 = x_i + 2 u (s - s_i)
is linear, and each quantity a(s) u + b(s) s'^2 + c(s) is a smooth function
of s (the path's breakpoints are grid points, so no interval holds a corner).
The checks sample every interval at ``DENSE`` equal steps (the grid ten times
denser, its points included) and fit a parabola through each three
consecutive samples: its extreme is the quantity's extreme on those two steps
to third order in the step; likewise for the speeds w(s) s'.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Arr = NDArray[np.float64]
DENSE = 10
"""Samples per grid interval of the checks between grid points (even: parabolas over pairs of steps)."""


def dense_points(s: Arr, dense: int = DENSE) -> Arr:
    """The grid ``s`` with ``dense`` - 1 equally spaced points inserted in every interval (grid point i at i dense)."""
    frac = np.arange(dense) / dense
    inner = (s[:-1, None] + frac[None, :] * np.diff(s)[:, None]).ravel()
    return np.append(inner, s[-1])


def interval_samples(n: int, dense: int = DENSE) -> NDArray[np.int64]:
    """(n - 1, dense + 1) indices into :func:`dense_points` of each interval's samples, both ends included."""
    return np.arange(n - 1)[:, None] * dense + np.arange(dense + 1)[None, :]


def dense_law(x: Arr, u: Arr, dense: int = DENSE) -> tuple[Arr, Arr]:
    """(n - 1, dense + 1) s'^2 and s'' of the grid law (x at the grid, u per interval) on each interval's samples.

    Each interval has its own s'' at both its ends (s'' jumps at the grid points, and so do the efforts).
    """
    frac = np.arange(dense + 1) / dense
    xd = x[:-1, None] + (x[1:] - x[:-1])[:, None] * frac[None, :]  # s'^2 is linear in s on an interval
    return np.maximum(xd, 0.0), np.repeat(u[:, None], dense + 1, axis=1)


def parabola_extremes(f0: Arr, fm: Arr, f1: Arr) -> tuple[Arr, Arr]:
    """Largest and smallest value on [0, 1] of the parabola through (0, f0), (1/2, fm), (1, f1)."""
    lin = -3.0 * f0 + 4.0 * fm - f1
    quad = 2.0 * f0 - 4.0 * fm + 2.0 * f1
    with np.errstate(divide="ignore", invalid="ignore"):
        z = -lin / (2.0 * quad)
        vertex = f0 - lin**2 / (4.0 * quad)
    inside = (quad != 0) & (z > 0) & (z < 1)
    top = np.maximum.reduce([f0, fm, f1, np.where(inside & (quad < 0), vertex, -np.inf)])
    bottom = np.minimum.reduce([f0, fm, f1, np.where(inside & (quad > 0), vertex, np.inf)])
    return top, bottom


def interval_extremes(values: Arr) -> tuple[Arr, Arr]:
    """Per interval, the largest and smallest of ``values`` (n - 1, dense + 1, F) between its samples."""
    top, bottom = parabola_extremes(values[:, 0:-2:2], values[:, 1::2], values[:, 2::2])  # over each two steps
    return top.max(axis=1), bottom.min(axis=1)
