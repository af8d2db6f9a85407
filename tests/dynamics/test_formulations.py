"""Formulations (a) and (b) agree; Eq. (14) holds; power balance on feasible motions."""

from __future__ import annotations

import numpy as np
import pytest

from mobman import feasible_paper_platform, load_robot, paper_torques, poly7, published_platform, soft_motion
from mobman.dynamics.inverse import wheel_solution
from mobman.motion import sample_motion, time_grid
from mobman.robot.paper_parameters import PaperParameters
from mobman.trajectories import HeadingFromConstraint
from tests.support.symbolic_paper import derive

AGREE_TOL = 1e-9  # [N m]
EQ14_TOL = 1e-9
POWER_RTOL = 1e-6
T = 3.5


def _joint_trajectories():
    z, g = np.zeros(2), np.full(2, 0.5)
    return {
        "soft_motion": soft_motion(z, g, jmax=0.5, amax=0.75, vmax=1.0),
        "poly7": poly7(0.0, T, (z, z, z, np.full(2, 0.5)), (g, z, z, np.full(2, 0.5))),
        "poly7_large": poly7(0.0, T, (np.array([0.3, -1.0]), z, z, z), (np.array([-1.5, 2.0]), z, z, z)),
    }


def _feasible_platforms(l_g: float):
    return {
        "paper_feasible": feasible_paper_platform(l_g, (0.0, T)),
        "curvy": HeadingFromConstraint([0.0, 0.3, -0.05, 0.01], [0.0, 0.05, 0.1, -0.02], l_g, (0.0, T), phi0=0.4),
    }


@pytest.mark.parametrize("joint", ["soft_motion", "poly7", "poly7_large"])
@pytest.mark.parametrize("platform", ["paper_feasible", "curvy"])
def test_formulations_agree_on_feasible_motions(robot, joint, platform):
    t = time_grid(T, 0.01)
    motion = sample_motion(_feasible_platforms(robot.reference_offset)[platform], _joint_trajectories()[joint], t)
    a = paper_torques(robot, motion)
    b = wheel_solution(robot, motion)
    assert np.max(np.abs(a.residual)) < 1e-12
    assert np.max(b.constraint_residual) < 1e-12
    np.testing.assert_allclose(a.tau, b.tau, atol=AGREE_TOL, rtol=0)


def test_torques_satisfy_eq14_with_symbolic_matrices(robot):
    """On the published (slipping) motion too: M a + V = E tau - A^T lambda, M, V, E, A from sympy."""
    sym = derive()
    t = time_grid(T, 0.05)
    for platform in (published_platform(), feasible_paper_platform(robot.reference_offset, (0.0, T))):
        for traj in _joint_trajectories().values():
            res = paper_torques(robot, sample_motion(platform, traj, t))
            m = res.motion
            for i in range(len(t)):
                q, v, acc = m.q[i], m.q_dot[i], m.q_ddot[i]
                lhs = np.array(sym["M"](q, v), dtype=float) @ acc + np.array(sym["V"](q, v), dtype=float).ravel()
                e = np.array(sym["E"](q, v), dtype=float)
                a_row = np.array(sym["A"](q, v), dtype=float)
                rhs = e @ res.tau[i] - a_row.T[:, 0] * res.lam[i]
                np.testing.assert_allclose(lhs, rhs, atol=EQ14_TOL, rtol=0)
                assert res.residual[i] == pytest.approx((a_row @ v)[0], abs=1e-14)


def test_published_motion_violates_the_constraint(robot):
    res = paper_torques(robot, sample_motion(published_platform(), _joint_trajectories()["poly7"], time_grid(T, 0.01)))
    # Eq. (1) at t = 0: x' sin 0 - y' cos 0 + l_G * 0 = -0.1 m/s.
    assert res.residual[0] == pytest.approx(-0.1, abs=1e-15)
    peak, at = res.max_residual
    phi = 0.15 * T**2
    assert peak == pytest.approx(0.1 * np.sin(phi) - 0.1 * np.cos(phi) + 0.5 * 0.3 * T, abs=1e-12)
    assert at == pytest.approx(T)


@pytest.mark.parametrize("joint", ["soft_motion", "poly7", "poly7_large"])
def test_power_balance_on_feasible_motion(robot, joint):
    """sum tau_i * rate_i = dT/dt, T from Eq. (12) in sympy, dT/dt by central differences in time."""
    sym = derive()
    platform = _feasible_platforms(robot.reference_offset)["curvy"]
    traj = _joint_trajectories()[joint]
    t = np.linspace(0.05, T - 0.05, 60)
    h = 1e-5
    res = paper_torques(robot, sample_motion(platform, traj, t))
    rates = np.hstack([res.wheel_rate, res.motion.q_dot[:, 3:]])
    power = np.sum(res.tau * rates, axis=1)
    # The constraint force does no work: lambda * A q_dot = 0.
    assert np.max(np.abs(res.lam * res.residual)) < 1e-12

    def kinetic(times):
        m = sample_motion(platform, traj, times)
        return np.array([sym["T"](q, v) for q, v in zip(m.q, m.q_dot)], dtype=float)

    d_kinetic = (kinetic(t + h) - kinetic(t - h)) / (2 * h)
    scale = np.max(np.abs(power))
    # soft motion has jerk steps, so its T is C^2 at the knots: central differences stay accurate there.
    np.testing.assert_allclose(power, d_kinetic, atol=POWER_RTOL * scale, rtol=0)


def test_power_balance_with_wheel_inertia():
    """Formulation (b) with 3 kg wheels: power = d/dt (T of Eq. (12) + the wheels' own kinetic energy)."""
    mass, r, b, l_g = 3.0, 0.2, 0.6, 0.5
    heavy = load_robot(params=PaperParameters(wheel_mass=mass))
    i_axle = mass * r**2 / 2
    i_diam = mass * (3 * r**2 + 0.06**2) / 12  # WHEEL_WIDTH = 0.06 m in the URDF
    sym = derive()
    platform = HeadingFromConstraint([0.0, 0.3, -0.05, 0.01], [0.0, 0.05, 0.1, -0.02], l_g, (0.0, T), phi0=0.4)
    traj = _joint_trajectories()["poly7_large"]
    t = np.linspace(0.05, T - 0.05, 40)
    h = 1e-5

    def kinetic(times):
        m = sample_motion(platform, traj, times)
        phi, qd = m.q[:, 2], m.q_dot
        n = np.stack([-np.sin(phi), np.cos(phi)], -1)
        e = np.stack([np.cos(phi), np.sin(phi)], -1)
        v_g = qd[:, :2] - l_g * qd[:, 2:3] * n
        total = np.array([sym["T"](q, v) for q, v in zip(m.q, qd)], dtype=float)
        for side in (1.0, -1.0):
            v_wheel = v_g - side * b / 2 * qd[:, 2:3] * e  # d/dt (G + side b/2 n)
            spin = (np.sum(v_g * e, axis=1) - side * b / 2 * qd[:, 2]) / r
            total += 0.5 * mass * np.sum(v_wheel**2, axis=1) + 0.5 * i_axle * spin**2 + 0.5 * i_diam * qd[:, 2] ** 2
        return total

    motion = sample_motion(platform, traj, t)
    sol = wheel_solution(heavy, motion)
    light = paper_torques(heavy, motion)  # wheels locked: their inertia is left out
    rates = np.hstack([light.wheel_rate, motion.q_dot[:, 3:]])
    power = np.sum(sol.tau * rates, axis=1)
    d_kinetic = (kinetic(t + h) - kinetic(t - h)) / (2 * h)
    np.testing.assert_allclose(power, d_kinetic, atol=POWER_RTOL * np.max(np.abs(power)), rtol=0)
    # ... and the wheels' inertia is visible: formulation (a) does not balance this energy.
    light_power = np.sum(light.tau * rates, axis=1)
    assert np.max(np.abs(light_power - d_kinetic)) > 100 * POWER_RTOL * np.max(np.abs(power))
