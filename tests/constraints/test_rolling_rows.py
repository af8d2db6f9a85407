"""Formulation (b) on mobman's robots: rows from the wheel geometry equal the Jacobian rows; lambda's sign."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

from constraints import (
    JointActuation,
    ModelError,
    PlanarRollingConstraint,
    RollingWheelConstraint,
    inverse_dynamics,
)
from mobman import load_robot, paper_torques, poly7, sample_motion, torques
from mobman.dynamics.inverse import wheel_solution
from mobman.robot.paper_parameters import PaperParameters
from mobman.robot.robot import ROOT_JOINT
from mobman.trajectories import Unicycle

TOL = 1e-12  # rows [m/s per unit velocity] and drifts [m/s^2]
AGREE_RTOL = 1e-12  # tau, lambda: relative to the largest magnitude compared
FIT_TOL = 1e-9  # [N, N m]
TURN_TOL = 1e-9  # [N]
WHEEL_MASS = 3.0  # [kg]


@pytest.fixture(scope="module")
def robots():
    return {
        "tiago": load_robot("tiago_no_hand"),
        "heavy paper": load_robot(params=PaperParameters(wheel_mass=WHEEL_MASS)),
    }


def _states(model: pin.Model, rng: np.random.Generator, n: int):
    q = np.array([pin.integrate(model, pin.neutral(model), rng.uniform(-3, 3, model.nv)) for _ in range(n)])
    return q, rng.uniform(-2, 2, (n, model.nv)), rng.uniform(-5, 5, (n, model.nv))


@pytest.mark.parametrize("name", ["tiago", "heavy paper"])
def test_geometric_rows_agree_with_the_jacobian_rows(robots, name, rng):
    robot = robots[name]
    model = robot.model
    jacobian = RollingWheelConstraint(model, robot.wheels)
    geometric = PlanarRollingConstraint.from_model(model, ROOT_JOINT, robot.wheels)
    q, v, a = _states(model, rng, 100)
    np.testing.assert_allclose(geometric.matrices(q), jacobian.matrices(q), atol=TOL, rtol=0)
    np.testing.assert_allclose(geometric.drifts(q, v), jacobian.drifts(q, v), atol=TOL, rtol=0)
    np.testing.assert_allclose(jacobian.matrices(q) @ geometric.null_spaces(q), 0, atol=TOL)
    act = JointActuation(model, robot.actuators)
    ref, fast = inverse_dynamics(model, jacobian, act, q, v, a), inverse_dynamics(model, geometric, act, q, v, a)
    for field in ("tau", "lam", "constraint_residual"):
        x, y = getattr(fast, field), getattr(ref, field)
        np.testing.assert_allclose(x, y, atol=AGREE_RTOL * max(1.0, np.max(np.abs(y))), rtol=0, err_msg=field)
    assert max(np.max(fast.fit_residual), np.max(ref.fit_residual)) < FIT_TOL


def test_wheel_torques_fall_back_to_the_jacobian_rows(robots, monkeypatch):
    robot = robots["heavy paper"]
    motion = _left_turn(robot)
    fast = wheel_solution(robot, motion)

    def refuse(*args, **kwargs):
        raise ModelError("wheel not on the root body")

    monkeypatch.setattr(PlanarRollingConstraint, "from_model", refuse)
    fresh = dataclasses.replace(robot)  # the robot keeps its rows once built: a copy builds them again
    assert fresh.planar_wheel_rows is None
    general = wheel_solution(fresh, motion)
    np.testing.assert_allclose(fast.tau, general.tau, atol=AGREE_RTOL * np.max(np.abs(general.tau)), rtol=0)


def _left_turn(robot, u: float = 0.5, omega: float = 0.5):
    """Axle midpoint G at speed u [m/s] turning left at omega [rad/s], the arm held at zero."""
    z = np.zeros(len(robot.arm_joints))
    hold = poly7(0.0, 2.0, (z, z, z, z), (z, z, z, z))
    return sample_motion(Unicycle([u], [omega], robot.reference_offset, (0.0, 2.0)), hold, np.linspace(0.0, 2.0, 9))


def _sideways_newton(model: pin.Model, q_model: np.ndarray, motion, l_g: float, u: float, omega: float):
    """m (u omega - omega^2 p_n): the rigid robot turns about the centre G + (u / omega) n; p_n = (c - G) . n."""
    data = model.createData()
    mass = sum(inertia.mass for inertia in model.inertias)
    out = []
    for qm, q in zip(q_model, motion.q):
        com = pin.centerOfMass(model, data, qm)[:2]
        e, n = np.array([np.cos(q[2]), np.sin(q[2])]), np.array([-np.sin(q[2]), np.cos(q[2])])
        g = q[:2] - l_g * e
        out.append(mass * (u * omega - omega**2 * (com - g) @ n))
    return np.array(out), mass


def test_left_turn_lambda_is_the_push_towards_the_centre(robot):
    """Formulation (a), paper robot, u = omega = 0.5: lambda = +m u omega (the arm lies along the heading)."""
    u = omega = 0.5
    motion = _left_turn(robot, u, omega)
    res = paper_torques(robot, motion)
    expected, mass = _sideways_newton(robot.reduced_model, motion.q, motion, robot.reference_offset, u, omega)
    np.testing.assert_allclose(expected, mass * u * omega, atol=TURN_TOL, rtol=0)  # centre of mass on the heading
    np.testing.assert_allclose(res.lam, mass * u * omega, atol=TURN_TOL, rtol=0)
    assert np.all(res.lam > 0)


@pytest.mark.parametrize("name", ["tiago", "heavy paper"])
def test_left_turn_sideways_force_with_wheels_as_joints(robots, name):
    """Formulation (b): torques()'s lam, the ground's sideways push along +n, is m (u omega - omega^2 p_n)."""
    robot = robots[name]
    u = omega = 0.5
    motion = _left_turn(robot, u, omega)
    res = torques(robot, motion)
    zeros = np.zeros((len(motion.t), 2))
    qf, _, _ = robot.full_state(motion.q, motion.q_dot, motion.q_ddot, zeros, zeros, zeros)
    expected, _ = _sideways_newton(robot.model, qf, motion, robot.reference_offset, u, omega)
    np.testing.assert_allclose(res.lam, expected, atol=TURN_TOL, rtol=0)
    assert np.all(res.lam > 0)


def test_a_long_motion_solved_in_blocks_is_the_motion_solved_at_once(robots, monkeypatch):
    """inverse_dynamics solves BLOCK_STATES states at a time: blocks of 7 (the last one short) give the solve of
    all 61 states at once, and the blocks join in order (a turn whose sideways force changes along it)."""
    import constraints.inverse as inverse

    robot = robots["heavy paper"]
    z = np.zeros(len(robot.arm_joints))
    arm = poly7(0.0, 2.0, (z, z, z, z), (z + 0.3, z, z, z))
    motion = sample_motion(Unicycle([0.1, 0.4], [0.0, 0.6], robot.reference_offset, (0.0, 2.0)), arm,
                           np.linspace(0.0, 2.0, 61))  # fmt: skip
    whole = wheel_solution(robot, motion)
    monkeypatch.setattr(inverse, "BLOCK_STATES", 7)
    blocks = wheel_solution(robot, motion)
    for name in ("tau", "lam", "fit_residual", "constraint_residual"):
        a, b = getattr(whole, name), getattr(blocks, name)
        assert a.shape == b.shape, name
        np.testing.assert_allclose(b, a, rtol=1e-13, atol=1e-13 * np.max(np.abs(a)), err_msg=name)
    assert np.ptp(whole.lam[:, 1]) > 1.0  # the states differ: a misplaced block would show
