"""Polynomials whose roots give the no-cruise time-optimal profiles (direction s = +1).

Segments have jerks (+J, 0, -J, 0, -J, 0, +J). With no cruise the middle
segments merge; eliminating one unknown with the velocity equation leaves
the position equation as a polynomial in the other (derived with sympy;
``tests/test_profile_polynomials.py`` derives them again and compares):

- NONE, t = [x, 0, y, 0, 0, 0, z]: a quartic in y, the middle segment;
- ACC0, t = [(A - a0)/J, w, y, 0, 0, 0, y + (af - A)/J]: a quartic in y;
- ACC1, t = [x, 0, x + (a0 + A)/J, 0, 0, w, (af + A)/J]: a quartic in x;
- ACC0_ACC1, t = [(A - a0)/J, w1, 2A/J, 0, 0, w2, (af + A)/J]: a quadratic in w1.

Coefficients are stacked on the last axis, highest power first; ``pd`` is
pf - p0 and every argument broadcasts.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Arr = NDArray[np.float64]


def none_quartic(pd: Arr, v0: Arr, a0: Arr, vf: Arr, af: Arr, j: Arr) -> Arr:
    k = 2 * j * v0 - 2 * j * vf - a0**2 + af**2
    return np.stack(
        np.broadcast_arrays(
            12 * j**4,
            0.0 * pd,
            24 * j**2 * (2 * j * v0 + 2 * j * vf - a0**2 - af**2),
            -16 * j * (3 * j**2 * pd + 3 * j * a0 * v0 - 3 * j * af * vf - a0**3 + af**3),
            -3 * k**2,
        ),
        -1,
    )


def none_first_segment(y: Arr, v0: Arr, a0: Arr, vf: Arr, af: Arr, j: Arr) -> Arr:
    """x of the NONE profile from y (the velocity equation); y must be non-zero."""
    peak = (2 * j * (vf - v0) + a0**2 - af**2 + 2 * j**2 * y**2) / (4 * j * y)
    return (peak - a0) / j


def acc0_quartic(pd: Arr, v0: Arr, a0: Arr, vf: Arr, af: Arr, j: Arr, amax: Arr) -> Arr:
    A = amax
    c0 = (
        12 * A**2 * j * v0 - 12 * A**2 * j * vf - 6 * A**2 * a0**2 + 6 * A**2 * af**2 - 24 * A * j**2 * pd
        - 24 * A * j * a0 * v0 + 24 * A * j * af * vf + 8 * A * a0**3 - 8 * A * af**3 - 12 * j**2 * v0**2
        + 12 * j**2 * vf**2 + 12 * j * a0**2 * v0 - 12 * j * af**2 * vf - 3 * a0**4 + 3 * af**4
    )  # fmt: skip
    return np.stack(
        np.broadcast_arrays(12 * j**4, -24 * A * j**3, 12 * j**2 * (A**2 + 2 * j * vf - af**2), 0.0 * pd, c0), -1
    )


def acc0_plateau(y: Arr, v0: Arr, a0: Arr, vf: Arr, af: Arr, j: Arr, amax: Arr) -> Arr:
    """w of the ACC0 profile from y."""
    return (-4 * amax * j * y + 2 * j**2 * y**2 - 2 * j * v0 + 2 * j * vf + a0**2 - af**2) / (2 * amax * j)


def acc1_quartic(pd: Arr, v0: Arr, a0: Arr, vf: Arr, af: Arr, j: Arr, amax: Arr) -> Arr:
    A = amax
    c0 = (
        12 * A**2 * j * v0 + 12 * A**2 * j * vf + 6 * A**2 * a0**2 - 6 * A**2 * af**2 - 24 * A * j**2 * pd
        + 24 * A * j * a0 * v0 + 24 * A * j * af * vf + 8 * A * a0**3 - 8 * A * af**3 + 12 * j**2 * v0**2
        - 12 * j**2 * vf**2 + 12 * j * a0**2 * v0 + 12 * j * af**2 * vf + 3 * a0**4 - 3 * af**4
    )  # fmt: skip
    return np.stack(
        np.broadcast_arrays(
            12 * j**4,
            24 * j**3 * (A + 2 * a0),
            12 * j**2 * (A**2 + 6 * A * a0 + 2 * j * v0 + 5 * a0**2),
            24 * j * (A + a0) * (A * a0 + 2 * j * v0 + a0**2),
            c0,
        ),
        -1,
    )


def acc1_plateau(x: Arr, v0: Arr, a0: Arr, vf: Arr, af: Arr, j: Arr, amax: Arr) -> Arr:
    """w of the ACC1 profile from x."""
    return (-2 * amax**2 + 2 * j**2 * x**2 + 4 * j * a0 * x + 2 * j * v0 - 2 * j * vf + a0**2 + af**2) / (2 * amax * j)


def acc0_acc1_quadratic(pd: Arr, v0: Arr, a0: Arr, vf: Arr, af: Arr, j: Arr, amax: Arr) -> Arr:
    A = amax
    c0 = (
        48 * A**4 + 84 * A**2 * j * v0 + 12 * A**2 * j * vf - 42 * A**2 * a0**2 - 6 * A**2 * af**2
        - 24 * A * j**2 * pd - 24 * A * j * a0 * v0 + 24 * A * j * af * vf + 8 * A * a0**3 - 8 * A * af**3
        + 12 * j**2 * v0**2 - 12 * j**2 * vf**2 - 12 * j * a0**2 * v0 + 12 * j * af**2 * vf + 3 * a0**4 - 3 * af**4
    )  # fmt: skip
    return np.stack(np.broadcast_arrays(24 * A**2 * j**2, 24 * A * j * (3 * A**2 + 2 * j * v0 - a0**2), c0), -1)


def acc0_acc1_second_plateau(w1: Arr, v0: Arr, a0: Arr, vf: Arr, af: Arr, j: Arr, amax: Arr) -> Arr:
    """w2 of the ACC0_ACC1 profile from w1."""
    return (2 * amax * j * w1 + 2 * j * v0 - 2 * j * vf - a0**2 + af**2) / (2 * amax * j)
