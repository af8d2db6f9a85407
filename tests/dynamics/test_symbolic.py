"""Eq. (12)-(14) derived symbolically in the tests equal the Pinocchio path."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from mobman.dynamics.inverse import paper_formulation
from tests.support.symbolic_paper import derive

TOL = 1e-10


def _random_state(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    q = rng.uniform(-3, 3, 5)
    v = rng.uniform(-2, 2, 5)
    return q, v


def _states(robot, rng: np.random.Generator, n: int):  # type: ignore[no-untyped-def]
    """(model, data, q, v) of the paper robot's reduced model at ``n`` random states."""
    model = robot.reduced_model
    data = model.createData()
    for _ in range(n):
        yield (model, data, *_random_state(rng))


def test_mass_matrix_matches_symbolic_derivation(robot, rng):
    sym = derive()
    for model, data, q, v in _states(robot, rng, 50):
        m = pin.crba(model, data, q)
        m = np.triu(m) + np.triu(m, 1).T
        np.testing.assert_allclose(m, np.array(sym["M"](q, v), dtype=float), atol=TOL, rtol=0)


def test_velocity_terms_match_symbolic_derivation(robot, rng):
    sym = derive()
    for model, data, q, v in _states(robot, rng, 50):
        h = pin.rnea(model, data, q, v, np.zeros(5))
        np.testing.assert_allclose(h, np.array(sym["V"](q, v), dtype=float).ravel(), atol=TOL, rtol=0)


def test_rnea_equals_symbolic_m_a_plus_v(robot, rng):
    sym = derive()
    for model, data, q, v in _states(robot, rng, 20):
        a = rng.uniform(-5, 5, 5)
        expected = np.array(sym["M"](q, v), dtype=float) @ a + np.array(sym["V"](q, v), dtype=float).ravel()
        np.testing.assert_allclose(pin.rnea(model, data, q, v, a), expected, atol=TOL, rtol=0)


def test_input_matrix_and_constraint_match_symbolic_derivation(robot, rng):
    sym = derive()
    constraint, actuation = paper_formulation(robot)
    for _ in range(50):
        q, v = _random_state(rng)
        np.testing.assert_allclose(actuation.matrix(q), np.array(sym["E"](q, v), dtype=float), atol=TOL, rtol=0)
        np.testing.assert_allclose(constraint.matrix(q), np.array(sym["A"](q, v), dtype=float), atol=TOL, rtol=0)
