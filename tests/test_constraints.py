"""The generic constraint layer, on models it was not written for."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from constraints import (
    ConstraintError,
    JointActuation,
    ModelError,
    RollingWheelConstraint,
    ShapeError,
    StackedConstraint,
    Wheel,
    inverse_dynamics,
    matrix_rank,
    orthogonal_complement,
    solve_constrained,
)
from mobman.robot import planar_root_joint

TOL = 1e-12
FD_STEP = 1e-6
FD_TOL = 1e-7


def unicycle(radius: float = 0.3) -> pin.Model:
    """A planar root carrying one wheel (axle along the body y) with mass: built here, by hand."""
    model = pin.Model()
    root = model.addJoint(0, planar_root_joint(), pin.SE3.Identity(), "root")
    model.appendBodyToJoint(
        root, pin.Inertia(10.0, np.array([0.1, 0.0, 0.0]), np.diag([1.0, 1.0, 1.5])), pin.SE3.Identity()
    )
    placement = pin.SE3(np.eye(3), np.array([0.0, 0.0, radius]))
    wheel = model.addJoint(root, pin.JointModelRUBY(), placement, "wheel")
    model.appendBodyToJoint(wheel, pin.Inertia(1.0, np.zeros(3), np.diag([0.03, 0.05, 0.03])), pin.SE3.Identity())
    return model


def test_unicycle_rows_are_the_textbook_constraints(rng):
    radius = 0.3
    model = unicycle(radius)
    c = RollingWheelConstraint(model, [Wheel("wheel", radius)])
    for _ in range(20):
        q = pin.randomConfiguration(model, -np.ones(model.nq) * 3, np.ones(model.nq) * 3)
        phi = q[2]
        # x_dot = r cos(phi) w, y_dot = r sin(phi) w: A = [[1, 0, 0, -r c], [0, 1, 0, -r s]].
        expected = np.array([[1.0, 0.0, 0.0, -radius * np.cos(phi)], [0.0, 1.0, 0.0, -radius * np.sin(phi)]])
        np.testing.assert_allclose(c.matrix(q), expected, atol=TOL)


def test_wheel_drift_is_time_derivative_of_matrix(robot, rng):
    model = robot.model
    c = RollingWheelConstraint(model, robot.wheels)
    for _ in range(10):
        q = pin.randomConfiguration(model, -np.ones(model.nq) * 3, np.ones(model.nq) * 3)
        v = rng.uniform(-2, 2, model.nv)
        ap = c.matrix(pin.integrate(model, q, v * FD_STEP))
        am = c.matrix(pin.integrate(model, q, -v * FD_STEP))
        np.testing.assert_allclose(c.drift(q, v), (ap - am) @ v / (2 * FD_STEP), atol=FD_TOL)


def test_two_wheels_on_one_axle_are_rank_deficient(robot):
    c = RollingWheelConstraint(robot.model, robot.wheels)
    q = pin.neutral(robot.model)
    a = c.matrix(q)
    assert a.shape == (4, robot.model.nv)
    assert matrix_rank(a) == 3
    s = c.null_space(q)
    assert s.shape == (robot.model.nv, 4)
    np.testing.assert_allclose(a @ s, 0, atol=TOL)
    np.testing.assert_allclose(s.T @ s, np.eye(4), atol=TOL)


def test_orthogonal_complement_of_redundant_rows(rng):
    base = rng.normal(size=(2, 6))
    a = np.vstack([base, base[0] * 2.0, base.sum(axis=0)])  # rank 2 with 4 rows
    s = orthogonal_complement(a)
    assert s.shape == (6, 4)
    np.testing.assert_allclose(a @ s, 0, atol=1e-12)
    np.testing.assert_allclose(s.T @ s, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(orthogonal_complement(np.zeros((0, 3))), np.eye(3))


def test_orthogonal_complement_rejects_bad_input():
    with pytest.raises(ShapeError, match="2-D"):
        orthogonal_complement(np.zeros(3))
    with pytest.raises(ShapeError, match="NaN"):
        orthogonal_complement(np.array([[np.nan, 1.0]]))


def test_unicycle_inverse_dynamics_matches_newton(rng):
    """Driving straight along the heading with acceleration u_dot: tau = (m_total + I_w / r^2) r u_dot."""
    radius = 0.3
    model = unicycle(radius)
    c = RollingWheelConstraint(model, [Wheel("wheel", radius)])
    act = JointActuation(model, ["wheel"])
    phi = 0.7
    u, u_dot = 1.2, 0.8
    q = np.array([0.0, 0.0, phi, 1.0, 0.0])
    v = np.array([u * np.cos(phi), u * np.sin(phi), 0.0, u / radius])
    a = np.array([u_dot * np.cos(phi), u_dot * np.sin(phi), 0.0, u_dot / radius])
    sol = inverse_dynamics(model, c, act, q[None], v[None], a[None])
    expected = (11.0 + 0.05 / radius**2) * radius * u_dot
    assert sol.tau[0, 0] == pytest.approx(expected, rel=1e-12)
    assert sol.constraint_residual[0] < 1e-14
    assert sol.fit_residual[0] < 1e-12


def test_solve_constrained_square_system_is_exact(rng):
    nv, k = 5, 1
    a = rng.normal(size=(1, k, nv))
    e = rng.normal(size=(1, nv, nv - k))
    tau = rng.normal(size=(nv - k,))
    lam = rng.normal(size=(k,))
    h = e[0] @ tau - a[0].T @ lam
    s = orthogonal_complement(a[0])[None]
    t, lm, fit = solve_constrained(h[None], e, a, s)
    np.testing.assert_allclose(t[0], tau, atol=1e-10)
    np.testing.assert_allclose(lm[0], lam, atol=1e-10)
    assert fit[0] < 1e-10


def test_solve_constrained_redundant_rows_gives_minimum_norm(rng):
    nv = 4
    row = rng.normal(size=nv)
    a = np.vstack([row, row])[None]  # the same row twice
    e = rng.normal(size=(1, nv, 3))
    tau = rng.normal(size=3)
    h = e[0] @ tau - row * 2.0  # total multiplier 2 split over two equal rows
    t, lm, fit = solve_constrained(h[None], e, a, orthogonal_complement(a[0])[None])
    np.testing.assert_allclose(t[0], tau, atol=1e-10)
    np.testing.assert_allclose(lm[0], [1.0, 1.0], atol=1e-10)  # minimum norm splits evenly
    assert fit[0] < 1e-10


def test_fewer_actuators_than_freedoms_reports_fit_residual(rng):
    nv = 4
    a = rng.normal(size=(1, 1, nv))
    e = rng.normal(size=(1, nv, 2))  # 3 free directions, 2 actuators
    h = rng.normal(size=(1, nv))
    _, _, fit = solve_constrained(h, e, a, orthogonal_complement(a[0])[None])
    assert fit[0] > 1e-3


def test_singular_actuation_is_an_error():
    a = np.array([[[1.0, 0.0, 0.0]]])
    e = np.array([[[1.0, 0.0], [0.0, 0.0], [0.0, 0.0]]])  # nothing acts along y or z
    s = orthogonal_complement(a[0])[None]
    with pytest.raises(ConstraintError, match="singular"):
        solve_constrained(np.zeros((1, 3)), e, a, s)


def test_errors_name_the_problem(robot):
    with pytest.raises(ModelError, match="'nope'"):
        RollingWheelConstraint(robot.model, [Wheel("nope", 0.2)])
    with pytest.raises(ModelError, match="radius -1"):
        RollingWheelConstraint(robot.model, [Wheel("wheel_left_joint", -1)])
    with pytest.raises(ModelError, match="'root_joint' has 3 velocities"):
        JointActuation(robot.model, ["root_joint"])
    c = RollingWheelConstraint(robot.model, robot.wheels)
    with pytest.raises(ShapeError, match="shape"):
        c.matrix(np.zeros(3))
    with pytest.raises(ShapeError, match="NaN"):
        c.residual(np.full(robot.model.nq, np.nan), np.zeros(robot.model.nv))
    act = JointActuation(robot.model, robot.actuators)
    bad = np.zeros((2, robot.model.nq))
    with pytest.raises(ShapeError, match="v must have shape"):
        inverse_dynamics(robot.model, c, act, bad, np.zeros((3, robot.model.nv)), np.zeros((2, robot.model.nv)))
    with pytest.raises(ShapeError, match="at least one"):
        StackedConstraint([])


def test_stacked_constraint_stacks_rows(robot):
    left = RollingWheelConstraint(robot.model, robot.wheels[:1])
    right = RollingWheelConstraint(robot.model, robot.wheels[1:])
    both = RollingWheelConstraint(robot.model, robot.wheels)
    stacked = StackedConstraint([left, right])
    q = pin.neutral(robot.model)
    v = np.linspace(-1, 1, robot.model.nv)
    np.testing.assert_allclose(stacked.matrix(q), both.matrix(q), atol=TOL)
    np.testing.assert_allclose(stacked.drift(q, v), both.drift(q, v), atol=TOL)
    assert stacked.size == 4


def test_batched_complements_match_single_ones_and_refuse_rank_changes(rng):
    from constraints import orthogonal_complements

    stack = rng.normal(size=(5, 2, 6))
    batched = orthogonal_complements(stack)
    for a, s in zip(stack, batched):
        np.testing.assert_allclose(a @ s, 0, atol=1e-12)
        single = orthogonal_complement(a)
        # Same subspace: the projectors agree.
        np.testing.assert_allclose(s @ s.T, single @ single.T, atol=1e-12)
    stack[2, 1] = stack[2, 0]
    with pytest.raises(ShapeError, match=r"ranks \[1, 2\]"):
        orthogonal_complements(stack)
