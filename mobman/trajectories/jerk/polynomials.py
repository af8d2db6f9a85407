"""Polynomials whose roots give the no-cruise time-optimal profiles (direction s = +1).

Segments have jerks (+J, 0, -J, 0, -J, 0, +J). With no cruise the middle
segments merge; eliminating one unknown with the velocity equation leaves
the position equation as a polynomial in the other (derived with sympy;
``tests/test_profile_polynomials.py`` derives them again and compares):

- NONE, t = [x, 0, y, 0, 0, 0, z]: a quartic in y, the middle segment;
- ACC0, t = [(A - a0)/J, w, y, 0, 0, 0, y + (af - A)/J]: a quartic in y;
- ACC1, t = [x, 0, x + (a0 + A)/J, 0, 0, w, (af + A)/J]: a quartic in x;
- ACC0_ACC1, t = [(A - a0)/J, w1, 2A/J, 0, 0, w2, (af + A)/J]: a quadratic in w1.

Also here, for the quartics' roots: the steps of Ferrari's method that are
plain arithmetic (:func:`depressed_quartic`, :func:`resolvent`,
:func:`resolvent_at`).

Each function returns its coefficients as a tuple, highest power first, and
uses plain arithmetic only: the planner's kernel (``@kernel``, compiled by
numba) on floats, and NumPy arrays alike (the tests); ``pd`` is
pf - p0. Powers are written as products (``x**4`` costs a ``pow`` per element).
"""

from __future__ import annotations

from typing import TypeVar

import numpy as np

from mobman.trajectories.jerk.kernel import kernel

Arr = TypeVar("Arr", float, np.ndarray)


@kernel
def none_quartic(pd: Arr, v0: Arr, a0: Arr, vf: Arr, af: Arr, j: Arr) -> tuple[Arr, Arr, Arr, Arr, Arr]:
    a02, af2, j2 = a0 * a0, af * af, j * j
    k = 2 * j * (v0 - vf) - a02 + af2
    return (
        12 * j2 * j2,
        0.0 * pd,
        24 * j2 * (2 * j * (v0 + vf) - a02 - af2),
        -16 * j * (3 * j2 * pd + 3 * j * (a0 * v0 - af * vf) - a02 * a0 + af2 * af),
        -3 * k * k,
    )


@kernel
def none_first_segment(y: Arr, v0: Arr, a0: Arr, vf: Arr, af: Arr, j: Arr) -> Arr:
    """x of the NONE profile from y (the velocity equation); y must be non-zero."""
    peak = (2 * j * (vf - v0) + a0 * a0 - af * af + 2 * j * j * y * y) / (4 * j * y)
    return (peak - a0) / j


@kernel
def acc0_quartic(pd: Arr, v0: Arr, a0: Arr, vf: Arr, af: Arr, j: Arr, amax: Arr) -> tuple[Arr, Arr, Arr, Arr, Arr]:
    A, A2, a02, af2, j2 = amax, amax * amax, a0 * a0, af * af, j * j
    c0 = (
        12 * A2 * j * (v0 - vf) + 6 * A2 * (af2 - a02) - 24 * A * j2 * pd + 24 * A * j * (af * vf - a0 * v0)
        + 8 * A * (a02 * a0 - af2 * af) + 12 * j2 * (vf * vf - v0 * v0) + 12 * j * (a02 * v0 - af2 * vf)
        + 3 * (af2 * af2 - a02 * a02)
    )  # fmt: skip
    return 12 * j2 * j2, -24 * A * j2 * j, 12 * j2 * (A2 + 2 * j * vf - af2), 0.0 * pd, c0


@kernel
def acc0_plateau(y: Arr, v0: Arr, a0: Arr, vf: Arr, af: Arr, j: Arr, amax: Arr) -> Arr:
    """w of the ACC0 profile from y."""
    return (-4 * amax * j * y + 2 * j * j * y * y + 2 * j * (vf - v0) + a0 * a0 - af * af) / (2 * amax * j)


@kernel
def acc1_quartic(pd: Arr, v0: Arr, a0: Arr, vf: Arr, af: Arr, j: Arr, amax: Arr) -> tuple[Arr, Arr, Arr, Arr, Arr]:
    A, A2, a02, af2, j2 = amax, amax * amax, a0 * a0, af * af, j * j
    c0 = (
        12 * A2 * j * (v0 + vf) + 6 * A2 * (a02 - af2) - 24 * A * j2 * pd + 24 * A * j * (a0 * v0 + af * vf)
        + 8 * A * (a02 * a0 - af2 * af) + 12 * j2 * (v0 * v0 - vf * vf) + 12 * j * (a02 * v0 + af2 * vf)
        + 3 * (a02 * a02 - af2 * af2)
    )  # fmt: skip
    return (
        12 * j2 * j2,
        24 * j2 * j * (A + 2 * a0),
        12 * j2 * (A2 + 6 * A * a0 + 2 * j * v0 + 5 * a02),
        24 * j * (A + a0) * (A * a0 + 2 * j * v0 + a02),
        c0,
    )


@kernel
def acc1_plateau(x: Arr, v0: Arr, a0: Arr, vf: Arr, af: Arr, j: Arr, amax: Arr) -> Arr:
    """w of the ACC1 profile from x."""
    return (-2 * amax * amax + 2 * j * j * x * x + 4 * j * a0 * x + 2 * j * (v0 - vf) + a0 * a0 + af * af) / (
        2 * amax * j
    )


@kernel
def acc0_acc1_quadratic(pd: Arr, v0: Arr, a0: Arr, vf: Arr, af: Arr, j: Arr, amax: Arr) -> tuple[Arr, Arr, Arr]:
    A, A2, a02, af2, j2 = amax, amax * amax, a0 * a0, af * af, j * j
    c0 = (
        48 * A2 * A2 + A2 * (j * (84 * v0 + 12 * vf) - 42 * a02 - 6 * af2) - 24 * A * j2 * pd
        + 24 * A * j * (af * vf - a0 * v0) + 8 * A * (a02 * a0 - af2 * af) + 12 * j2 * (v0 * v0 - vf * vf)
        + 12 * j * (af2 * vf - a02 * v0) + 3 * (a02 * a02 - af2 * af2)
    )  # fmt: skip
    return 24 * A2 * j2, 24 * A * j * (3 * A2 + 2 * j * v0 - a02), c0


@kernel
def acc0_acc1_second_plateau(w1: Arr, v0: Arr, a0: Arr, vf: Arr, af: Arr, j: Arr, amax: Arr) -> Arr:
    """w2 of the ACC0_ACC1 profile from w1."""
    return (2 * amax * j * w1 + 2 * j * (v0 - vf) - a0 * a0 + af * af) / (2 * amax * j)


@kernel
def depressed_quartic(c0: Arr, c1: Arr, c2: Arr, c3: Arr, c4: Arr) -> tuple[Arr, Arr, Arr, Arr]:
    """c0 x^4 + c1 x^3 + c2 x^2 + c3 x + c4 divided by c0 and shifted, x = y - b4: (b4, p, q, r) of the
    depressed quartic y^4 + p y^2 + q y + r (the first step of Ferrari's method)."""
    b4 = c1 / c0 / 4
    c, d, e = c2 / c0, c3 / c0, c4 / c0
    bb = b4 * b4
    return b4, c - 6 * bb, d - 2 * c * b4 + 8 * bb * b4, e - d * b4 + c * bb - 3 * bb * bb


@kernel
def resolvent(p: Arr, q: Arr, r: Arr) -> tuple[Arr, Arr, Arr, Arr, Arr]:
    """Ferrari's resolvent cubic m^3 + p m^2 + c3r m + d3r of the depressed quartic, and its own depressed
    form u^3 + P u + Q (m = u - p/3) with the discriminant Q^2/4 + P^3/27: (P, Q, disc, c3r, d3r)."""
    P = -p * p / 12 - r
    Q = -p * p * p / 108 + p * r / 3 - q * q / 8
    return P, Q, Q * Q / 4 + P * P * P / 27, p * p / 4 - r, -q * q / 8


@kernel
def resolvent_at(m: Arr, p: Arr, c3r: Arr, d3r: Arr) -> tuple[Arr, Arr]:
    """The resolvent cubic and its derivative at m (for a Newton step)."""
    return ((m + p) * m + c3r) * m + d3r, (3 * m + 2 * p) * m + c3r
