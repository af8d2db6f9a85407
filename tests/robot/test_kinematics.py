"""Eq. (2), (3), (8)-(10) against Pinocchio's frame velocities; the l_G = 0 singularity; wheel angles."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from mobman import SingularKinematicsError, TrajectoryError, feasible_paper_platform
from mobman.robot.kinematics import (
    end_effector_position,
    end_effector_velocity,
    platform_velocity,
    system_jacobian,
    wheel_angles,
    wheel_rates,
    wheel_rates_from_point_velocity,
)
from mobman.robot.paper_parameters import PAPER
from mobman.trajectories import HeadingFromConstraint

TOL = 1e-12
GEOM = {"r": PAPER.r, "b": PAPER.b, "l_G": PAPER.l_G}
ARM = {"l_1": PAPER.l_1, "l_2": PAPER.l_2}


def _feasible_full_state(robot, rng):
    """A random configuration of the full model and a velocity that rolls without slipping."""
    model = robot.model
    q = pin.randomConfiguration(model, -np.ones(model.nq) * 3, np.ones(model.nq) * 3)
    wl, wr, t1d, t2d = rng.uniform(-3, 3, 4)
    platform = platform_velocity(q[2], [wl, wr], **GEOM)
    v = np.zeros(model.nv)
    v[:3] = platform
    idx = {name: model.joints[model.getJointId(name)].idx_v for name in robot.actuators}
    v[idx["wheel_left_joint"]], v[idx["wheel_right_joint"]] = wl, wr
    v[idx["joint_1"]], v[idx["joint_2"]] = t1d, t2d
    return q, v, np.array([wl, wr, t1d, t2d])


def _frame_velocity(model, q, v, frame):
    data = model.createData()
    pin.forwardKinematics(model, data, q, v)
    pin.updateFramePlacements(model, data)
    return pin.getFrameVelocity(model, data, model.getFrameId(frame), pin.LOCAL_WORLD_ALIGNED).linear


def test_eq2_rolls_the_wheels_without_slip(robot, rng):
    """Eq. (2) gives platform velocities under which Pinocchio's wheel contact points are at rest."""
    model = robot.model
    data = model.createData()
    for _ in range(20):
        q, v, _ = _feasible_full_state(robot, rng)
        pin.forwardKinematics(model, data, q, v)
        for wheel in robot.wheels:
            vel = pin.getVelocity(model, data, model.getJointId(wheel.joint), pin.LOCAL_WORLD_ALIGNED)
            contact = vel.linear + np.cross(vel.angular, [0.0, 0.0, -wheel.radius])
            np.testing.assert_allclose(contact[:2], 0.0, atol=TOL)


def test_eq8_and_eq10_match_pinocchio_end_effector_velocity(robot, rng):
    for _ in range(20):
        q, v, rates = _feasible_full_state(robot, rng)
        theta = np.array([q[model_idx] for model_idx in _arm_q_indices(robot)])
        q5 = np.array([q[0], q[1], q[2], *theta])
        qd5 = np.array([v[0], v[1], v[2], rates[2], rates[3]])
        expected = _frame_velocity(robot.model, q, v, "end_effector")[:2]
        np.testing.assert_allclose(end_effector_velocity(q5, qd5, **ARM), expected, atol=TOL)
        full = system_jacobian(q5, **GEOM, **ARM) @ rates
        np.testing.assert_allclose(full[:2], expected, atol=TOL)
        np.testing.assert_allclose(full[2:], _frame_velocity(robot.model, q, v, "base_link")[:2], atol=TOL)


def _arm_q_indices(robot):
    return [robot.model.joints[robot.model.getJointId(n)].idx_q for n in robot.arm_joints]


def test_end_effector_position_matches_pinocchio(robot, rng):
    model = robot.reduced_model
    data = model.createData()
    for _ in range(20):
        q = rng.uniform(-3, 3, 5)
        pin.framesForwardKinematics(model, data, q)
        expected = data.oMf[model.getFrameId("end_effector")].translation[:2]
        np.testing.assert_allclose(end_effector_position(q, **ARM), expected, atol=TOL)


def test_wheel_rates_invert_eq2(rng):
    for _ in range(20):
        phi = rng.uniform(-3, 3)
        rates = rng.uniform(-3, 3, 2)
        platform = platform_velocity(phi, rates, **GEOM)
        np.testing.assert_allclose(wheel_rates(phi, platform, r=PAPER.r, b=PAPER.b), rates, atol=TOL)
        np.testing.assert_allclose(wheel_rates_from_point_velocity(phi, platform[:2], **GEOM), rates, atol=TOL)


def test_eq3_is_singular_on_the_axle():
    with pytest.raises(SingularKinematicsError, match="l_G=0.0 m"):
        wheel_rates_from_point_velocity(0.0, [0.1, 0.1], r=0.2, b=0.6, l_G=0.0)
    with pytest.raises(SingularKinematicsError, match="l_G=0 m"):
        feasible_paper_platform(0, (0.0, 1.0))


def test_integrated_heading_matches_closed_form():
    """x' = y' = 0.1: phi' = 0.2 sqrt(2) cos(phi + pi/4), so phi = gd(k t + gd^-1(pi/4)) - pi/4."""
    t = np.linspace(0.0, 3.5, 351)
    pose, vel, acc = feasible_paper_platform(0.5, (0.0, 3.5)).at(t)
    k = 0.2 * np.sqrt(2.0)
    c = np.log(np.sqrt(2.0) + 1.0)
    expected = 2.0 * np.arctan(np.tanh((k * t + c) / 2.0)) - np.pi / 4
    np.testing.assert_allclose(pose[:, 2], expected, atol=1e-10)
    residual = vel[:, 0] * np.sin(pose[:, 2]) - vel[:, 1] * np.cos(pose[:, 2]) + 0.5 * vel[:, 2]
    assert np.max(np.abs(residual)) < 1e-9
    np.testing.assert_allclose(vel[:, 2], k * np.cos(expected + np.pi / 4), atol=1e-10)
    np.testing.assert_allclose(acc[:, 2], -k * np.sin(expected + np.pi / 4) * vel[:, 2], atol=1e-10)


def test_integrated_heading_outside_its_span_is_an_error():
    motion = HeadingFromConstraint([0.0, 0.1], [0.0, 0.1], 0.5, (0.0, 1.0))
    with pytest.raises(TrajectoryError, match=r"integrated over \[0.0, 1.0\] s"):
        motion.at([2.0])


def test_wheel_angles_integrate_the_rates(rng):
    """theta_dot = (cos t, 2 t) on an uneven grid: theta = (sin t, t^2) within the trapezoid rule's error bound.

    The bound: the sum over the steps of h^3 max|d^2 theta_dot/dt^2| / 12, with max |cos| = 1; the linear 2 t is
    integrated exactly. SciPy's cumulative_trapezoid, written independently, gives the same sums to rounding.
    """
    from scipy.integrate import cumulative_trapezoid

    t = np.sort(np.concatenate([[0.0, 2.0], rng.uniform(0.0, 2.0, 198)]))
    rates = np.column_stack([np.cos(t), 2 * t])
    angles = wheel_angles(t, rates)
    bound = np.sum(np.diff(t) ** 3) / 12
    np.testing.assert_allclose(angles[:, 0], np.sin(t), rtol=0, atol=bound)
    np.testing.assert_allclose(angles[:, 1], t**2, rtol=0, atol=10 * TOL)
    np.testing.assert_allclose(angles, cumulative_trapezoid(rates, t, axis=0, initial=0.0), rtol=0, atol=TOL)
    assert wheel_angles([0.5], [[1.0, -1.0]]).tolist() == [[0.0, 0.0]]  # one sample: the angles start at 0
