"""Wheel types beyond the fixed standard wheel: Swedish (mecanum, omni), steered wheels, off-centred casters.

Each is checked against its closed form written here: the textbook inverse kinematics of a mecanum base
in the X arrangement, the bicycle model's steering angle, the off-centred caster's swivel rate
(Campion, Bastin and d'Andrea-Novel, 1996), Campion's degrees of mobility and steerability of the classic
bases, the drift against a finite difference of A(q(t)) v, and power balance along motions made from those
closed forms (not from the constraint itself), with the redundant wheels' minimum-norm torques.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from scipy.integrate import quad

from constraints import (
    JointActuation,
    ModelError,
    RollingWheelConstraint,
    Wheel,
    base_mobility,
    inverse_dynamics,
    orthogonal_complement,
    require_mobility,
)

R = 0.05  # wheel radius [m]
LX, LY = 0.25, 0.2  # mecanum wheel positions (+-LX, +-LY) [m]
ROW_TOL = 1e-12  # [m/s] rows of A(q) v on closed-form rates
DRIFT_TOL = 1e-6  # relative, central differences with h = 1e-6 s
POWER_RTOL = 1e-7  # relative to the largest power: 5-point derivatives of the motion, central dT/dt
QUAD = {"epsabs": 1e-13, "epsrel": 1e-12, "limit": 200}
ROOT_V = (0, 1, 2)


def planar_base(mass: float = 30.0) -> tuple[pin.Model, int]:
    """A model with a world-frame (x, y, phi) root joint carrying an off-centre box of ``mass`` [kg]."""
    model = pin.Model()
    root = pin.JointModelComposite()
    for joint in (pin.JointModelPX(), pin.JointModelPY(), pin.JointModelRZ()):
        root.addJoint(joint)
    jid = model.addJoint(0, root, pin.SE3.Identity(), "root")
    model.appendBodyToJoint(jid, pin.Inertia(mass, np.array([0.03, -0.02, 0.15]), np.diag([0.6, 0.9, 1.1])),
                            pin.SE3.Identity())  # fmt: skip
    return model, jid


def add_wheel(model: pin.Model, parent: int, name: str, xyz, yaw: float = 0.0) -> int:
    """A wheel spinning about its local y axis at ``xyz`` [m] of ``parent`` (axisymmetric, centre of mass on axis)."""
    placement = pin.SE3(pin.utils.rotate("z", yaw), np.asarray(xyz, dtype=float))
    jid = model.addJoint(parent, pin.JointModelRY(), placement, name)
    model.appendBodyToJoint(jid, pin.Inertia(1.2, np.zeros(3), np.diag([0.004, 0.007, 0.004])), pin.SE3.Identity())
    return jid


def add_steering(model: pin.Model, parent: int, name: str, xyz) -> int:
    jid = model.addJoint(parent, pin.JointModelRZ(), pin.SE3(np.eye(3), np.asarray(xyz, dtype=float)), name)
    model.appendBodyToJoint(jid, pin.Inertia(0.4, np.zeros(3), np.diag([0.001, 0.001, 0.002])), pin.SE3.Identity())
    return jid


MECANUM = (("fl", LX, LY, np.pi / 4), ("fr", LX, -LY, -np.pi / 4), ("rl", -LX, LY, -np.pi / 4),
           ("rr", -LX, -LY, np.pi / 4))  # fmt: skip


def mecanum_base():
    model, root = planar_base()
    for name, x, y, _ in MECANUM:
        add_wheel(model, root, name, (x, y, R))
    wheels = [Wheel(name, R, gamma) for name, _, _, gamma in MECANUM]
    return model, RollingWheelConstraint(model, wheels)


def mecanum_rates(vx: float, vy: float, omega: float) -> np.ndarray:
    """The textbook inverse kinematics of four mecanum wheels in the X arrangement [rad/s] (body-frame twist)."""
    k = LX + LY
    return np.array([vx - vy - k * omega, vx + vy + k * omega, vx + vy - k * omega, vx - vy + k * omega]) / R


def rotation(phi: float) -> np.ndarray:
    return np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])


def state(model: pin.Model, values: dict[str, float], rates: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """q and v of ``model`` from named joint positions and rates (the root as 'x', 'y', 'phi')."""
    q, v = pin.neutral(model), np.zeros(model.nv)
    for k, name in enumerate(("x", "y", "phi")):
        q[k], v[k] = values.get(name, 0.0), rates.get(name, 0.0)
    for name in (values.keys() | rates.keys()) - {"x", "y", "phi"}:
        joint = model.joints[model.getJointId(name)]
        q[joint.idx_q], v[joint.idx_v] = values.get(name, 0.0), rates.get(name, 0.0)
    return q, v


def test_mecanum_wheel_rates_are_the_textbook_inverse_kinematics(rng):
    model, constraint = mecanum_base()
    assert constraint.size == 4  # one row per Swedish wheel
    for _ in range(20):
        phi, (vx, vy, omega) = rng.uniform(-np.pi, np.pi), rng.uniform(-1, 1, 3)
        world = rotation(phi) @ [vx, vy]
        spins = mecanum_rates(vx, vy, omega)
        values = {"x": rng.uniform(-2, 2), "y": rng.uniform(-2, 2), "phi": phi}
        values.update({name: rng.uniform(-3, 3) for name, *_ in MECANUM})
        rates = {"x": world[0], "y": world[1], "phi": omega} | {n: s for (n, *_), s in zip(MECANUM, spins)}
        q, v = state(model, values, rates)
        assert np.max(np.abs(constraint.matrix(q) @ v)) < ROW_TOL
        wrong = v.copy()
        wrong[3] += 0.1  # one wheel 0.1 rad/s off the textbook rate slips
        assert np.max(np.abs(constraint.matrix(q) @ wrong)) > 1e-3
        assert orthogonal_complement(constraint.matrix(q)).shape[1] == 3  # any (vx, vy, omega): holonomic


def car_base(caster_offset: float = 0.0, wheelbase: float = 0.6, half_track: float = 0.25):
    """Two fixed rear wheels on the root's axle and one steered front wheel (a caster when offset)."""
    model, root = planar_base()
    add_wheel(model, root, "rear_left", (0.0, half_track, R))
    add_wheel(model, root, "rear_right", (0.0, -half_track, R))
    steer = add_steering(model, root, "steer", (wheelbase, 0.0, R))
    add_wheel(model, steer, "front", (-caster_offset, 0.0, 0.0))
    return model, RollingWheelConstraint(model, [Wheel("rear_left", R), Wheel("rear_right", R), Wheel("front", R)])


def test_a_steered_wheel_at_the_bicycle_angle_rolls_without_slip(rng):
    wheelbase, half_track = 0.6, 0.25
    model, constraint = car_base(wheelbase=wheelbase, half_track=half_track)
    for _ in range(20):
        phi, speed, omega = rng.uniform(-np.pi, np.pi), rng.uniform(0.2, 1.0), rng.uniform(-1, 1)
        beta = np.arctan2(wheelbase * omega, speed)  # the bicycle model: tan(beta) = L omega / v
        world = rotation(phi) @ [speed, 0.0]
        rates = {"x": world[0], "y": world[1], "phi": omega, "steer": rng.uniform(-1, 1),
                 "rear_left": (speed - half_track * omega) / R, "rear_right": (speed + half_track * omega) / R,
                 "front": np.hypot(speed, wheelbase * omega) / R}  # fmt: skip
        q, v = state(model, {"phi": phi, "steer": beta, "front": 0.3}, rates)
        assert np.max(np.abs(constraint.matrix(q) @ v)) < ROW_TOL  # the steering rate is free for a centred wheel
        q_off, _ = state(model, {"phi": phi, "steer": beta + 0.05}, rates)
        assert np.max(np.abs(constraint.matrix(q_off) @ v)) > 1e-3  # steered 0.05 rad off, the wheel slides


def test_an_off_centred_caster_swivels_at_campions_rate(rng):
    offset, xc = 0.07, 0.5
    model, root = planar_base()
    swivel = add_steering(model, root, "swivel", (xc, 0.1, R))
    add_wheel(model, swivel, "caster", (-offset, 0.0, 0.0))
    constraint = RollingWheelConstraint(model, [Wheel("caster", R)])
    for _ in range(20):
        phi, beta, (vx, vy, omega) = rng.uniform(-np.pi, np.pi), rng.uniform(-np.pi, np.pi), rng.uniform(-1, 1, 3)
        v_swivel = np.array([vx - omega * 0.1, vy + omega * xc])  # the swivel axis's velocity, body frame
        e1, e2 = np.array([np.cos(beta), np.sin(beta)]), np.array([-np.sin(beta), np.cos(beta)])
        beta_dot = v_swivel @ e2 / offset - omega  # no sideways slip of a wheel trailing by the offset
        spin = v_swivel @ e1 / R  # rolling along the wheel plane
        world = rotation(phi) @ [vx, vy]
        rates = {"x": world[0], "y": world[1], "phi": omega, "swivel": beta_dot, "caster": spin}
        q, v = state(model, {"phi": phi, "swivel": beta}, rates)
        assert np.max(np.abs(constraint.matrix(q) @ v)) < ROW_TOL


def three_fixed_wheels():
    model, root = planar_base()
    for name, xyz, yaw in (("a", (0.3, 0.0, R), 0.0), ("b", (-0.2, 0.3, R), 2.0), ("c", (-0.2, -0.3, R), -2.0)):
        add_wheel(model, root, name, xyz, yaw)
    return model, RollingWheelConstraint(model, [Wheel(n, R) for n in "abc"])


def test_campions_degrees_of_the_classic_bases():
    diff_model, root = planar_base()
    add_wheel(diff_model, root, "left", (0.0, 0.25, R))
    add_wheel(diff_model, root, "right", (0.0, -0.25, R))
    diff = RollingWheelConstraint(diff_model, [Wheel("left", R), Wheel("right", R)])
    assert base_mobility(diff, pin.neutral(diff_model), ROOT_V).campion_type == (2, 0)

    car_model, car = car_base()
    q, _ = state(car_model, {"steer": 0.4}, {})
    assert base_mobility(car, q, ROOT_V, steered=[2]).campion_type == (1, 1)

    mecanum_model, mecanum = mecanum_base()
    assert base_mobility(mecanum, pin.neutral(mecanum_model), ROOT_V).campion_type == (3, 0)

    caster_model, _ = car_base(caster_offset=0.05)  # the front wheel trails its swivel: a caster
    casters = RollingWheelConstraint(caster_model, [Wheel("front", R)])
    assert base_mobility(casters, pin.neutral(caster_model), ROOT_V).mobility == 3

    skid_model, root = planar_base()
    for name, x, y in (("fl", 0.3, 0.25), ("fr", 0.3, -0.25), ("rl", -0.3, 0.25), ("rr", -0.3, -0.25)):
        add_wheel(skid_model, root, name, (x, y, R))
    skid = RollingWheelConstraint(skid_model, [Wheel(n, R) for n in ("fl", "fr", "rl", "rr")])
    assert base_mobility(skid, pin.neutral(skid_model), ROOT_V).campion_type == (1, 0)  # straight only: it must skid

    model, stuck = three_fixed_wheels()
    mobility = base_mobility(stuck, pin.neutral(model), ROOT_V)
    assert mobility.mobility == 0
    with pytest.raises(ModelError, match="cannot all roll.*degree of mobility 0"):
        require_mobility(mobility, ("a", "b", "c"))
    require_mobility(base_mobility(diff, pin.neutral(diff_model), ROOT_V), ("left", "right"))


def test_a_roller_angle_of_zero_is_refused():
    model, root = planar_base()
    add_wheel(model, root, "w", (0.0, 0.0, R))
    with pytest.raises(ModelError, match="roller angle 0.0 rad"):
        RollingWheelConstraint(model, [Wheel("w", R, 0.0)])


@pytest.mark.parametrize("base", ["mecanum", "car", "caster"])
def test_the_drift_is_the_time_derivative_of_the_rows(rng, base):
    """drift(q, v) = d/dt [A(q(t)) v] at t = 0 along q(t) = integrate(q, v t), v constant (zero acceleration)."""
    if base == "mecanum":
        model, constraint = mecanum_base()
    else:
        model, constraint = car_base(caster_offset=0.0 if base == "car" else 0.06)
    h = 1e-6
    for _ in range(5):
        q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
        s = orthogonal_complement(constraint.matrix(q))
        v = s @ rng.uniform(-1, 1, s.shape[1])
        ahead, behind = pin.integrate(model, q, v * h), pin.integrate(model, q, -v * h)
        expected = (constraint.matrix(ahead) @ v - constraint.matrix(behind) @ v) / (2 * h)
        scale = 1.0 + np.max(np.abs(expected))
        np.testing.assert_allclose(constraint.drift(q, v), expected, atol=DRIFT_TOL * scale, rtol=0)


def derivative(f, t: float, h: float = 1e-3):
    """The 5-point central derivative of f at t (error O(h^4))."""
    return (f(t - 2 * h) - 8 * f(t - h) + 8 * f(t + h) - f(t + 2 * h)) / (12 * h)


def mecanum_motion(t: float):
    """A holonomic motion: world pose polynomials, wheel rates from the textbook inverse kinematics."""
    x, y, phi = 0.3 * t**2 - 0.1 * t**3, 0.2 * t - 0.15 * t**2, 0.4 * t - 0.3 * t**2 + 0.05 * t**3
    xd, yd, phid = 0.6 * t - 0.3 * t**2, 0.2 - 0.3 * t, 0.4 - 0.6 * t + 0.15 * t**2
    vx, vy = rotation(phi).T @ [xd, yd]
    return np.array([x, y, phi]), np.array([xd, yd, phid]), mecanum_rates(vx, vy, phid)


def test_power_balance_of_a_mecanum_base_with_minimum_norm_torques():
    """sum tau_i theta_dot_i = dT/dt along the closed-form motion; the four torques are the minimum-norm split."""
    model, constraint = mecanum_base()
    data = model.createData()
    actuation = JointActuation(model, [name for name, *_ in MECANUM])
    wheel_v = [model.joints[model.getJointId(name)].idx_v for name, *_ in MECANUM]

    def configuration(t: float):
        pose, pose_rate, spins = mecanum_motion(t)
        angles = [quad(lambda s, i=i: mecanum_motion(s)[2][i], 0.0, t, **QUAD)[0] for i in range(4)]
        q, v = pin.neutral(model), np.zeros(model.nv)
        q[:3], v[:3] = pose, pose_rate
        for i, idx in enumerate(wheel_v):
            q[3 + i], v[idx] = angles[i], spins[i]  # one q per RY wheel, in the order added
        return q, v

    def kinetic(t: float) -> float:
        q, v = configuration(t)
        return pin.computeKineticEnergy(model, data, q, v)

    times = np.linspace(0.1, 1.9, 7)
    qs, vs, accs = [], [], []
    for t in times:
        q, v = configuration(t)
        qs.append(q), vs.append(v), accs.append(derivative(lambda s: configuration(s)[1], t))
    qs, vs, accs = np.array(qs), np.array(vs), np.array(accs)
    sol = inverse_dynamics(model, constraint, actuation, qs, vs, accs)
    assert np.max(sol.constraint_residual) < ROW_TOL and np.max(sol.fit_residual) < 1e-8
    power = np.sum(sol.tau * vs[:, wheel_v], axis=1)
    d_kinetic = np.array([derivative(kinetic, t, 1e-3) for t in times])
    np.testing.assert_allclose(power, d_kinetic, atol=POWER_RTOL * np.max(np.abs(power)), rtol=0)
    # four motors for three free motions: the torques that move nothing form a line; the minimum-norm
    # torques are orthogonal to it (the wheels do not fight each other)
    s = np.array([orthogonal_complement(constraint.matrix(q)) for q in qs])
    projected = np.swapaxes(s, 1, 2) @ actuation.matrices(qs)  # S^T E, (N, 3, 4)
    for p, tau in zip(projected, sol.tau):
        internal = orthogonal_complement(p)
        assert internal.shape == (4, 1)
        assert abs(internal[:, 0] @ tau) < 1e-9 * (1 + np.linalg.norm(tau))
