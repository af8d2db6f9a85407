"""The efforts and speeds between the grid points of a time law, where the grid does not look.

On an interval [s_i, s_i+1] with s'' = u constant, s'^2 = x_i + 2 u (s - s_i)
is linear, and each effort a(s) u + b(s) s'^2 + c(s) is a smooth function of
s (the path's breakpoints are grid points, so no interval holds a corner).
Its values at both ends and at the midpoint fix a parabola whose extreme on
the interval is the effort's extreme to third order in ds; likewise for the
speeds w(s) s'.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mobman.retime.path import PathCoefficients

Arr = NDArray[np.float64]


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


def extremes_between(co: PathCoefficients, x: Arr, u: Arr, ds: Arr) -> tuple[Arr, Arr, Arr, Arr]:
    """Extremes of the efforts (N - 1, m + 1) and |speeds| (N - 1, m) on every interval."""
    a, b, c, w = co.a, co.b, co.c, co.w
    uu = u[:, None]
    f0 = a[0:-2:2] * uu + b[0:-2:2] * x[:-1, None] + c[0:-2:2]
    fm = a[1::2] * uu + b[1::2] * (x[:-1] + u * ds)[:, None] + c[1::2]
    f1 = a[2::2] * uu + b[2::2] * x[1:, None] + c[2::2]
    top, bottom = parabola_extremes(f0, fm, f1)
    v0 = w[0:-2:2] * np.sqrt(x[:-1])[:, None]
    vm = w[1::2] * np.sqrt(np.maximum(x[:-1] + u * ds, 0.0))[:, None]
    v1 = w[2::2] * np.sqrt(x[1:])[:, None]
    vtop, vbottom = parabola_extremes(v0, vm, v1)
    return top, bottom, vtop, vbottom
