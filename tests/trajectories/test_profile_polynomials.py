"""The profile polynomials, derived again here with sympy from the segment equations (independent)."""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest
import sympy as sp

from mobman.trajectories.jerk import polynomials as poly

J, A, pd, v0, a0, vf, af = sp.symbols("J A pd v0 a0 vf af", real=True)
PATTERN = [J, 0, -J, 0, -J, 0, J]


def _end(durations):
    p, v, a = 0, v0, a0
    for h, j in zip(durations, PATTERN):
        p, v, a = p + v * h + a * h**2 / 2 + j * h**3 / 6, v + a * h + j * h**2 / 2, a + j * h
    return sp.expand(p), sp.expand(v), sp.expand(a)


def _eliminate(durations, unknown, var):
    """Solve the velocity equation for ``unknown``; return it and the position equation's numerator in ``var``."""
    p, v, a = _end(durations)
    assert sp.simplify(a - af) == 0  # the acceleration equation holds by construction
    solved = sp.solve(sp.Eq(v, vf), unknown)[0]
    numerator = sp.numer(sp.together(p.subs(unknown, solved) - pd))
    return solved, sp.Poly(sp.expand(numerator), var)


@cache
def derivations():
    x, y, w, w2 = sp.symbols("x y w w2", real=True)
    out = {}
    # NONE: x from the velocity equation (rational in y).
    p, v, a = _end([x, 0, y, 0, 0, 0, (af - a0) / J - x + y])
    x_of_y = sp.solve(sp.Eq(v, vf), x)
    # the velocity equation is linear in x once z is substituted
    assert len(x_of_y) == 1
    out["none"] = (sp.Poly(sp.expand(sp.numer(sp.together(p.subs(x, x_of_y[0]) - pd))), y), x_of_y[0], y)
    out["acc0"] = (*_eliminate([(A - a0) / J, w, y, 0, 0, 0, y + (af - A) / J], w, y)[::-1], y)
    out["acc1"] = (*_eliminate([x, 0, x + (a0 + A) / J, 0, 0, w, (af + A) / J], w, x)[::-1], x)
    out["acc0_acc1"] = (*_eliminate([(A - a0) / J, w, 2 * A / J, 0, 0, w2, (af + A) / J], w2, w)[::-1], w)
    return out


def _numeric(rng):
    return dict(
        pd=rng.uniform(-3, 3),
        v0=rng.uniform(-1, 1),
        a0=rng.uniform(-1, 1),
        vf=rng.uniform(-1, 1),
        af=rng.uniform(-1, 1),
        J=rng.uniform(0.5, 3),
        A=rng.uniform(1, 2),
    )


def _same_polynomial(expected: sp.Poly, values: dict, got: np.ndarray) -> None:
    subs = {sp.Symbol(k, real=True): v for k, v in values.items()}
    coeffs = np.array([float(c.subs(subs)) for c in expected.all_coeffs()])
    # Compare up to the common factor: normalise by the leading coefficient.
    np.testing.assert_allclose(got / got[0], coeffs / coeffs[0], rtol=1e-10, atol=1e-10)


FUNCTIONS = {
    "none": (poly.none_quartic, poly.none_first_segment, False),
    "acc0": (poly.acc0_quartic, poly.acc0_plateau, True),
    "acc1": (poly.acc1_quartic, poly.acc1_plateau, True),
    "acc0_acc1": (poly.acc0_acc1_quadratic, poly.acc0_acc1_second_plateau, True),
}


@pytest.mark.parametrize("family", sorted(FUNCTIONS))
def test_polynomials_match_sympy(family, rng):
    expected, solved, var = derivations()[family]
    coefficients, eliminated, takes_amax = FUNCTIONS[family]
    for _ in range(10):
        n = _numeric(rng)
        args = (n["pd"], n["v0"], n["a0"], n["vf"], n["af"], n["J"]) + ((n["A"],) if takes_amax else ())
        _same_polynomial(expected, n, np.asarray(coefficients(*args), dtype=float))
        # The eliminated unknown, at a sample value of the polynomial's variable.
        value = rng.uniform(0.1, 2.0)
        subs = {sp.Symbol(k, real=True): v for k, v in n.items()} | {var: value}
        assert float(eliminated(value, *args[1:])) == pytest.approx(float(solved.subs(subs)), rel=1e-10, abs=1e-12)
