"""The skid-steer model on a whole robot (mobman.dynamics.skid_base) against closed forms written here.

- A steady turn: the side torques of Kozlowski and Pazderski's model (2004) in closed form, written in the
  centre-of-mass frame as they do (x_ICR measured from the centre of mass), for the URDF of a four-wheel
  skid-steered base (tests/support/base_urdfs.py): tau_L + tau_R = r (m x_K omega^2 + R_x),
  tau_R - tau_L = (r / c) (M_r + x_K lambda), lambda = -(m omega v_x + F_y).
- The normal loads at rest (the lever rule of a rectangle) and under a straight acceleration a (the
  centre of pressure h a / g behind the centre of mass).
- Power balance: sum of every actuator's power = d(kinetic + potential energy)/dt (Pinocchio's energies,
  central differences) + the power the friction takes, along a turning, accelerating motion with the arm moving.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from mobman.dynamics.skid_base import SkidWheel, ground_loads, skid_solution, skid_wheel_states
from mobman.robot.pinocchio_model import ROOT_JOINT, planar_root_joint
from tests.support.base_urdfs import ARM_JOINTS, Base, skid_steer_urdf

F_R, MU = 0.03, 0.6  # rolling resistance, lateral friction [-]
G = 9.81
TOL = 1e-9  # relative
POWER_RTOL = 1e-6  # of the largest power: central differences of the energy, h = 1e-5 s


def build(b: Base) -> tuple[pin.Model, list[SkidWheel]]:
    model = pin.buildModelFromXML(skid_steer_urdf(b), planar_root_joint(), ROOT_JOINT)
    model.gravity.linear = np.array([0.0, 0.0, -G])
    centres = b.wheel_centres().items()
    wheels = [SkidWheel(f"wheel_{corner}_joint", x, y, b.radius, 1.0) for corner, (x, y, _) in centres]
    return model, wheels


def full_state(model, wheels, t, root, root_v, root_a, arm=None, arm_v=None, arm_a=None):
    """The model's (q, v, a) from the root's motion (N, 3) and the wheels rolling with it."""
    rate, acc, angle = skid_wheel_states(wheels, t, root, root_v, root_a)
    n = len(t)
    q, v, a = np.zeros((n, model.nq)), np.zeros((n, model.nv)), np.zeros((n, model.nv))
    q[:, :3], v[:, :3], a[:, :3] = root, root_v, root_a
    for k, wheel in enumerate(wheels):
        joint = model.joints[model.getJointId(wheel.joint)]
        q[:, joint.idx_q], q[:, joint.idx_q + 1] = np.cos(angle[:, k]), np.sin(angle[:, k])
        v[:, joint.idx_v], a[:, joint.idx_v] = rate[:, k], acc[:, k]
    for k, name in enumerate(ARM_JOINTS if arm is not None else ()):
        joint = model.joints[model.getJointId(name)]
        q[:, joint.idx_q], v[:, joint.idx_v], a[:, joint.idx_v] = arm[:, k], arm_v[:, k], arm_a[:, k]
    return q, v, a, rate


def steady_turn(t, v_x, omega, x_icr):
    """A circle: F moves at v_x ahead and -x_icr omega sideways in the heading frame, turning at omega."""
    phi = omega * t
    v_y = -x_icr * omega
    c, s = np.cos(phi), np.sin(phi)
    root = np.stack([np.zeros_like(t), np.zeros_like(t), phi], -1)  # the position does not enter the dynamics
    root_v = np.stack([c * v_x - s * v_y, s * v_x + c * v_y, np.full_like(t, omega)], -1)
    root_a = np.stack([-omega * root_v[:, 1], omega * root_v[:, 0], np.zeros_like(t)], -1)
    return root, root_v, root_a


@pytest.mark.parametrize(("v_x", "omega", "x_icr"), [(0.5, 0.6, 0.0), (0.3, -1.1, 0.08), (0.0, 0.8, -0.05)])
def test_a_steady_turn_needs_the_side_torques_of_kozlowski_and_pazderski(v_x, omega, x_icr):
    b = Base(arm=False, body_com_x=0.04, radius=0.09, wheelbase=0.52, track=0.46)
    model, wheels = build(b)
    mass = b.body_mass + 4 * b.wheel_mass
    x_com = b.body_mass * b.body_com_x / mass  # the wheels sit symmetrically about x = 0
    r, c = b.radius, b.track / 2
    loads = np.array([[60.0, 55.0, 100.0, 90.0]])  # any loads: the closed form takes them as given
    t = np.array([0.0])
    q, v, a, _ = full_state(model, wheels, t, *steady_turn(t, v_x, omega, x_icr))
    sol = skid_solution(model, wheels, (), q, v, a, loads, F_R, MU, x_icr)

    # Kozlowski and Pazderski's closed form, in the frame at the centre of mass
    x_k = x_icr - x_com
    xs = np.array([w.x for w in wheels]) - x_com
    ys = np.array([w.y for w in wheels])
    n = loads[0]
    sgn = np.sign
    r_x = np.sum(F_R * n * sgn(v_x - omega * ys))
    f_y = np.sum(MU * n * sgn(-x_icr * omega + omega * (xs + x_com)))
    m_r = np.sum(xs * MU * n * sgn(omega * (xs - x_k)) - ys * F_R * n * sgn(v_x - omega * ys))
    lam = -(mass * omega * v_x + f_y)
    total = r * (mass * x_k * omega**2 + r_x)
    difference = r / c * (m_r + x_k * lam)
    tau_left, tau_right = (total - difference) / 2, (total + difference) / 2

    scale = max(abs(tau_left), abs(tau_right))
    assert sol.side_torques[0, 0] == pytest.approx(tau_left, abs=TOL * scale)
    assert sol.side_torques[0, 1] == pytest.approx(tau_right, abs=TOL * scale)
    assert sol.lateral_force[0] == pytest.approx(-lam, abs=TOL * abs(lam) + 1e-9)
    np.testing.assert_allclose(sol.tau[0, [0, 2]], tau_left / 2, rtol=TOL)  # a side's two wheels share equally
    assert abs(sol.icr_residual[0]) < 1e-12
    assert sol.fit_residual[0] < 1e-9 * mass * G


def test_loads_at_rest_follow_the_lever_rule():
    b = Base(arm=False, body_com_x=0.06)
    model, wheels = build(b)
    mass = b.body_mass + 4 * b.wheel_mass
    x_com = b.body_mass * b.body_com_x / mass
    contacts = np.array([[w.x, w.y] for w in wheels])
    t = np.array([0.0])
    q, v, a, _ = full_state(model, wheels, t, np.zeros((1, 3)), np.zeros((1, 3)), np.zeros((1, 3)))
    loads = ground_loads(model, q, v, a, contacts, 0.0)[0]
    front = mass * G * (0.5 + x_com / b.wheelbase) / 2  # moments about the rear axle
    np.testing.assert_allclose(loads, [front, front, mass * G / 2 - front, mass * G / 2 - front], rtol=TOL)


def test_a_straight_acceleration_moves_the_centre_of_pressure_h_a_over_g_back():
    b = Base(arm=False)
    model, wheels = build(b)
    mass = b.body_mass + 4 * b.wheel_mass
    z_com = (b.body_mass * b.body_com_z + 4 * b.wheel_mass * b.radius) / mass
    accel = 1.5
    contacts = np.array([[w.x, w.y] for w in wheels])
    t = np.array([0.0])
    root_a = np.array([[accel, 0.0, 0.0]])
    q, v, a, _ = full_state(model, wheels, t, np.zeros((1, 3)), np.array([[0.4, 0.0, 0.0]]), root_a)
    loads = ground_loads(model, q, v, a, contacts, 0.0)[0]
    # the wheels' spin-up takes I_w theta_ddot each: the ground's moment about the axle line grows by that
    spin = 4 * b.wheel_mass * b.radius**2 / 2 * accel / b.radius
    cop = -(z_com * mass * accel + spin) / (mass * G)
    front = mass * G * (0.5 + cop / b.wheelbase) / 2
    np.testing.assert_allclose(loads, [front, front, mass * G / 2 - front, mass * G / 2 - front], rtol=TOL)


def test_power_balance_along_a_turning_motion_with_the_arm_moving():
    b = Base(body_com_x=0.03)
    model, wheels = build(b)
    data = model.createData()
    x_icr = 0.02
    contacts = np.array([[w.x, w.y] for w in wheels])
    h = 1e-5

    def motion(t):
        """F's heading-frame speed v_x(t), turn rate omega(t), v_y = -x_icr omega; the arm's angles."""
        v_x, v_x_dot = 0.4 + 0.2 * np.sin(t), 0.2 * np.cos(t)
        w, w_dot = 0.7 * np.cos(1.3 * t) - 0.1, -0.7 * 1.3 * np.sin(1.3 * t)
        phi = 0.7 / 1.3 * np.sin(1.3 * t) - 0.1 * t
        v_y, v_y_dot = -x_icr * w, -x_icr * w_dot
        c, s = np.cos(phi), np.sin(phi)
        root_v = np.stack([c * v_x - s * v_y, s * v_x + c * v_y, w], -1)
        a_x, a_y = v_x_dot - w * v_y, v_y_dot + w * v_x  # heading-frame acceleration of F
        root_a = np.stack([c * a_x - s * a_y, s * a_x + c * a_y, w_dot], -1)
        root = np.stack([np.zeros_like(t), np.zeros_like(t), phi], -1)
        arm = np.stack([0.5 * np.sin(t), 0.3 + 0.4 * np.sin(0.8 * t), -0.2 * np.cos(t)], -1)
        arm_v = np.stack([0.5 * np.cos(t), 0.32 * np.cos(0.8 * t), 0.2 * np.sin(t)], -1)
        arm_a = np.stack([-0.5 * np.sin(t), -0.256 * np.sin(0.8 * t), 0.2 * np.cos(t)], -1)
        return root, root_v, root_a, arm, arm_v, arm_a

    def energy(t):
        q, v, _, _ = full_state(model, wheels, np.atleast_1d(t), *motion(np.atleast_1d(t)))
        kinetic = [pin.computeKineticEnergy(model, data, q[i], v[i]) for i in range(len(q))]
        return np.array(kinetic) + [pin.computePotentialEnergy(model, data, q[i]) for i in range(len(q))]

    t = np.linspace(0.0, 3.0, 31)
    q, v, a, rate = full_state(model, wheels, t, *motion(t))
    loads = ground_loads(model, q, v, a, contacts, 0.0)
    sol = skid_solution(model, wheels, ARM_JOINTS, q, v, a, loads, F_R, MU, x_icr)
    rates = np.hstack([rate, motion(t)[4]])
    power = np.sum(sol.tau * rates, axis=1)
    # the wheels' angles come from a running integral: the energy of a wheel does not depend on its angle
    d_energy = (energy(t + h) - energy(t - h)) / (2 * h)
    np.testing.assert_allclose(power, d_energy + sol.dissipated, atol=POWER_RTOL * np.max(np.abs(power)), rtol=0)
    assert np.all(sol.dissipated >= 0) and np.max(sol.dissipated) > 1.0  # friction takes energy, and much of it
    assert np.max(np.abs(sol.icr_residual)) < 1e-12


def test_torques_of_a_loaded_skid_steer_robot_in_a_steady_turn_are_those_of_the_rigid_body_model(tmp_path):
    """load_robot(base="skid_steer") -> torques(): the whole-robot path against mobman.dynamics.skid_steer's rigid
    body (the same published model, coded on its own), its arm held, the loads the robot path found."""
    from mobman import JointMotions, load_robot, sample_motion, time_grid, torques
    from mobman.dynamics.skid_base import SkidTorqueResult
    from mobman.dynamics.skid_steer import SkidSteerBase, skid_steer_torques
    from mobman.motion import Hold
    from mobman.trajectories import Unicycle
    from tests.support.urdfs import write

    b = Base(body_com_x=0.05)
    robot = load_robot(write(tmp_path, skid_steer_urdf(b)), base="skid_steer")
    v_x, omega = 0.4, 0.7
    t = time_grid(1.0, 0.1)
    platform = Unicycle([v_x], [omega], robot.reference_offset, (0.0, 1.0))
    result = torques(robot, sample_motion(platform, JointMotions([Hold(0.0) for _ in robot.arm_joints]), t))
    assert isinstance(result, SkidTorqueResult)
    mass = b.body_mass + 4 * b.wheel_mass + 5.0
    x_com = (b.body_mass * b.body_com_x + 2.0 * 0.2 + 1.0 * 0.55) / mass  # the arm's links at 0, 0.2, 0.55 m
    assert result.mass == pytest.approx(mass, rel=1e-12)
    assert result.x_icr == pytest.approx(0.0, abs=1e-12)  # the middle of the wheelbase: the root link's origin
    assert result.x_icr_com == pytest.approx(-x_com, rel=1e-9)
    wheels = tuple((x - x_com, y) for x, y, _ in b.wheel_centres().values())
    for i in (0, 5, 10):
        rigid = SkidSteerBase(mass, 1.0, b.radius, wheels, tuple(result.skid.loads[i]), 0.02, 0.5, x_icr=-x_com)
        expected = skid_steer_torques(rigid, [v_x], [omega], [0.0], [0.0])  # yaw inertia: no yaw acceleration
        side = result.skid.side_torques[i]
        assert side[0] == pytest.approx(expected.tau_left[0], rel=TOL)
        assert side[1] == pytest.approx(expected.tau_right[0], rel=TOL)
        assert result.lam[i] == pytest.approx(-expected.lateral_force[0], rel=TOL)
    assert np.max(np.abs(result.residual)) < 1e-12


def test_the_loads_are_the_contact_analysis_loads_of_the_same_motion(tmp_path):
    """The skid model's normal loads against mobman.analysis.contact's ground wrench, ZMP and minimum-norm rule
    (separate code), along an accelerating turn with the arm moving."""
    from mobman import JointMotions, load_robot, sample_motion, soft_motion, time_grid, torques
    from mobman.analysis.contact import ground_wrench, minimum_norm_loads, zero_moment_point
    from mobman.motion import Hold
    from mobman.trajectories import Unicycle
    from tests.support.urdfs import write

    b = Base(body_com_x=0.03)
    robot = load_robot(write(tmp_path, skid_steer_urdf(b)), base="skid_steer")
    t = time_grid(2.0, 0.05)
    platform = Unicycle([0.1, 0.3], [0.0, 0.4], robot.reference_offset, (0.0, 2.0))
    arm = [soft_motion(0.0, 0.8, jmax=2.0, amax=1.0, vmax=0.6), Hold(0.2), Hold(-0.3)]
    result = torques(robot, sample_motion(platform, JointMotions(arm), t))
    wrench = ground_wrench(robot, result)
    zmp = zero_moment_point(wrench, 0.0)
    phi = result.motion.q[:, 2]
    d = zmp - result.motion.q[:, :2]
    c, s = np.cos(phi), np.sin(phi)
    zmp_root = np.stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]], -1)
    points = np.array([[x, y] for x, y, _ in b.wheel_centres().values()])
    expected = minimum_norm_loads(points, wrench.force[:, 2], zmp_root)
    np.testing.assert_allclose(result.skid.loads, expected, rtol=TOL, atol=TOL * b.body_mass * G)
    assert np.ptp(result.skid.loads[:, 0]) > 1.0  # the loads move with the motion: not statics
