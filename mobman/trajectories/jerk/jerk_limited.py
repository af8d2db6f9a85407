"""Time-optimal jerk-limited profiles of many independent problems (batch mode).

The problem, its profile families and the method are described in
:mod:`mobman.trajectories.jerk.one_axis`, the planner's one implementation;
:func:`time_optimal` hands N problems to the planner in use
(:func:`mobman.trajectories.jerk.planner.active`), compiled once the process has
its library (about 2 us a problem), else in Python (about 100 us). Profiles
of a prescribed duration (time synchronisation) are in
:mod:`mobman.trajectories.jerk.fixed_duration`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mobman.trajectories.jerk import one_axis, planner
from mobman.trajectories.jerk.one_axis import FAMILIES, LIMIT_RTOL, TARGET_RTOL  # noqa: F401 - the batch API's names

PATTERN = np.array(one_axis.PATTERN)
"""Jerk signs of the seven segments for direction s = +1."""

Arr = NDArray[np.float64]


def time_optimal(
    p0: Arr, v0: Arr, a0: Arr, pf: Arr, vf: Arr, af: Arr, jmax: Arr, amax: Arr, vmax: Arr
) -> tuple[Arr, Arr, Arr]:
    """Time-optimal profiles of N independent problems (1-D arrays, limits positive).

    Returns segment durations (N, 7) [s], segment jerks (N, 7) and durations
    (N,); a duration is inf (and the segments NaN) where no profile was found.
    """
    args = [np.ascontiguousarray(x, dtype=np.float64) for x in (p0, v0, a0, pf, vf, af, jmax, amax, vmax)]
    n = len(args[0])
    seg, sign, total = np.empty((n, 7)), np.empty(n), np.empty(n)
    planner.active().solve_many(*args, seg, sign, total)
    return seg, (sign * args[6])[:, None] * PATTERN, total


def rest_to_rest(d: Arr, jmax: Arr, amax: Arr, vmax: Arr) -> Arr:
    """Time-optimal segment durations (N, 7) [s] of rest-to-rest moves d >= 0 (1-D arrays; the closed form
    of :func:`mobman.trajectories.jerk.one_axis.rest_to_rest`)."""
    args = [np.ascontiguousarray(x, dtype=np.float64) for x in (d, jmax, amax, vmax)]
    seg = np.empty((len(args[0]), 7))
    planner.active().rest_to_rest_many(*args, seg)
    return seg
