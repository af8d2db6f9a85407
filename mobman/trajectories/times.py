"""Time stamps every trajectory and motion is sampled at: checked once, here."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mobman.errors import TrajectoryError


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
