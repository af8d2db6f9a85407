"""Forward simulation: KKT = reduced, round trip of computed torques, no slip, energy, wheel angles, budgets."""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest

from constraints import (
    JointActuation,
    RollingWheelConstraint,
    kkt_forward_dynamics,
    partitioned_basis,
    reduced_forward_dynamics,
)
from mobman import load_robot, paper_torques, poly7, sample_motion, soft_motion, time_grid
from mobman.errors import MobmanError, SimulationError
from mobman.robot.paper_parameters import PaperParameters
from mobman.simulation.forward import MIN_RTOL, SimulationOptions, check_commutative, simulate
from mobman.trajectories import HeadingFromConstraint

T = 3.5
ROUND_TRIP_TOL = 1e-6  # [m, rad] over 3.5 s
RESIDUAL_TOL = 1e-9  # [m/s]


def _joints(kind: str):
    z, g = np.zeros(2), np.full(2, 0.5)
    if kind == "poly7":
        return poly7(0.0, T, (z, z, z, np.full(2, 0.5)), (g, z, z, np.full(2, 0.5)))
    return soft_motion(z, g, jmax=0.5, amax=0.75, vmax=1.0)


def _planned(robot, kind: str):
    # The feasible paper platform, integrated a little beyond [0, 3.5] s so torques can be asked near the ends.
    platform = HeadingFromConstraint([0.0, 0.1], [0.0, 0.1], robot.reference_offset, (-0.1, T + 0.1))
    joints = _joints(kind)

    def torque(t: float) -> np.ndarray:
        return paper_torques(robot, sample_motion(platform, joints, [t, t + 1e-6])).tau[0]

    planned = paper_torques(robot, sample_motion(platform, joints, time_grid(T, 0.01)))
    nu0 = np.concatenate([planned.wheel_rate[0], planned.motion.q_dot[0, 3:]])
    return planned, torque, nu0


def test_kkt_and_reduced_forward_dynamics_agree(robot, rng):
    for model_robot in (robot, load_robot(params=PaperParameters(wheel_mass=2.0))):
        model, data = model_robot.model, model_robot.model.createData()
        c = RollingWheelConstraint(model, model_robot.wheels)
        e = JointActuation(model, model_robot.actuators).matrix(np.zeros(model.nq))
        ind = np.array([model.joints[model.getJointId(n)].idx_v for n in model_robot.actuators])
        for _ in range(10):
            q = pin.randomConfiguration(model, -3 * np.ones(model.nq), 3 * np.ones(model.nq))
            s = partitioned_basis(c.matrix(q), ind)
            v = s @ rng.uniform(-2, 2, len(ind))
            force = e @ rng.uniform(-3, 3, len(ind))
            kkt = kkt_forward_dynamics(model, data, c, q, v, force)
            _, a = reduced_forward_dynamics(model, data, c, s, q, v, force)
            np.testing.assert_allclose(kkt.a, a, atol=1e-10)
            np.testing.assert_allclose(c.matrix(q) @ a + c.drift(q, v), 0.0, atol=1e-10)
            # The KKT multipliers close Eq. (14): M a + V = Q - A^T lambda.
            m = pin.crba(model, data, q)
            m = np.triu(m) + np.triu(m, 1).T
            lhs = m @ a + pin.rnea(model, data, q, v, np.zeros(model.nv))
            np.testing.assert_allclose(lhs, force - c.matrix(q).T @ kkt.lam, atol=1e-9)


@pytest.mark.parametrize("kind", ["poly7", "soft_motion"])
def test_round_trip_reproduces_the_planned_motion(robot, kind):
    planned, torque, nu0 = _planned(robot, kind)
    sim = simulate(robot, torque, planned.motion.t, planned.motion.q[0], nu0)
    deviation = np.abs(sim.q - planned.motion.q).max()
    assert deviation < ROUND_TRIP_TOL, f"{kind}: positions deviate by {deviation:.3g}"
    np.testing.assert_allclose(sim.wheel_rate, planned.wheel_rate, atol=1e-6)
    assert sim.residual.max() < RESIDUAL_TOL


def test_zero_torque_conserves_kinetic_energy(robot):
    nu0 = np.array([1.0, 2.0, 0.5, -0.8])  # turning while the arm swings
    t = np.linspace(0.0, 3.0, 61)
    sim = simulate(robot, lambda _t: np.zeros(4), t, np.zeros(5), nu0, options=SimulationOptions(rtol=1e-11))
    drift = np.abs(sim.kinetic_energy - sim.kinetic_energy[0]).max() / sim.kinetic_energy[0]
    assert drift < 1e-8, f"kinetic energy drifts by {drift:.3g} (relative)"
    assert sim.residual.max() < RESIDUAL_TOL
    assert np.ptp(sim.q[:, 2]) > 0.5  # it really moved


def test_saturation_clips_at_the_effort_limits(robot):
    planned, torque, nu0 = _planned(robot, "poly7")
    scaled = lambda t: 100.0 * torque(t)  # noqa: E731 (peaks far above the URDF limits of 20 and 30 N m)
    # rtol 1e-6: what is checked are the efforts at the samples, not the path they drive
    sim = simulate(robot, scaled, planned.motion.t[:50], planned.motion.q[0], nu0,
                   options=SimulationOptions(saturate=True, rtol=1e-6))  # fmt: skip
    limits = np.array([robot.model.effortLimit[robot.model.joints[robot.model.getJointId(n)].idx_v]
                       for n in robot.actuators])  # fmt: skip
    assert np.all(np.abs(sim.tau) <= limits + 1e-12)
    assert np.any(np.isclose(np.abs(sim.tau), limits))
    # What was asked is kept beside what was applied: the 100x torques at the samples, unclipped.
    asked = np.array([scaled(float(s)) for s in sim.t])
    np.testing.assert_allclose(sim.tau_command, asked, rtol=1e-12)
    clipped = np.abs(asked) > limits
    assert clipped.any()
    np.testing.assert_allclose(np.abs(sim.tau[clipped]), np.broadcast_to(limits, asked.shape)[clipped], rtol=1e-12)


def test_bad_inputs_are_named(robot):
    t = np.linspace(0, 1, 5)
    with pytest.raises(MobmanError, match="initial state must be"):
        simulate(robot, lambda _t: np.zeros(4), t, np.zeros(3), np.zeros(4))
    with pytest.raises(MobmanError, match="NaN"):
        simulate(robot, lambda _t: np.zeros(4), t, np.full(5, np.nan), np.zeros(4))
    with pytest.raises(MobmanError, match="torque input must give 4 finite values"):
        simulate(robot, lambda _t: np.zeros(3), t, np.zeros(5), np.zeros(4))
    with pytest.raises(MobmanError, match="increase strictly"):
        simulate(robot, lambda _t: np.zeros(4), np.array([0.0, 0.2, 0.1]), np.zeros(5), np.zeros(4))


def test_progress_bar_only_when_asked_or_on_a_terminal(robot, capsys):
    t = np.linspace(0.0, 0.5, 6)
    simulate(robot, lambda _t: np.zeros(4), t, np.zeros(5), np.ones(4), options=SimulationOptions(progress=True))
    assert "simulating" in capsys.readouterr().err
    simulate(robot, lambda _t: np.zeros(4), t, np.zeros(5), np.ones(4))  # stderr is not a terminal under pytest
    assert "simulating" not in capsys.readouterr().err


WHEEL_ANGLE_TOL = 1e-9  # [rad]


def test_initial_wheel_angles_are_kept(robot):
    # No torque, arm at rest, both wheels at 2 rad/s: the platform rolls straight at constant speed (nothing
    # couples), so each wheel angle is angle0 + 2 t in closed form, from the given [1, 2] rad.
    t = np.linspace(0.0, 1.0, 11)
    nu0 = np.array([2.0, 2.0, 0.0, 0.0])
    sim = simulate(robot, lambda _t: np.zeros(4), t, np.zeros(5), nu0, wheel_angle0=np.array([1.0, 2.0]))
    expected = np.array([1.0, 2.0]) + 2.0 * t[:, None]
    np.testing.assert_allclose(sim.wheel_angle, expected, atol=WHEEL_ANGLE_TOL)
    np.testing.assert_allclose(sim.positions[:, :2], expected, atol=WHEEL_ANGLE_TOL)
    r = robot.wheels[0].radius
    np.testing.assert_allclose(sim.q[:, 0], 2.0 * r * t, atol=WHEEL_ANGLE_TOL)  # x_F = r w t along phi = 0


def test_positions_are_rebuilt_only_where_that_is_exact(robot):
    check_commutative(robot.model)  # root PX + PY + RZ, revolute arm, continuous wheels: R^n and SO(2)
    model = pin.Model()
    model.addJoint(0, pin.JointModelPlanar(), pin.SE3.Identity(), "planar")
    with pytest.raises(SimulationError, match="'planar'.*neither R\\^n nor SO\\(2\\)"):
        check_commutative(model)
    model = pin.Model()
    model.addJoint(0, pin.JointModelSpherical(), pin.SE3.Identity(), "ball")
    with pytest.raises(SimulationError, match="'ball'"):
        check_commutative(model)


def test_options_the_integrator_cannot_honour_are_refused():
    with pytest.raises(SimulationError, match="rtol=1e-300 is outside"):
        SimulationOptions(rtol=1e-300)
    SimulationOptions(rtol=MIN_RTOL)  # the smallest it honours
    with pytest.raises(SimulationError, match="atol=0 must be positive"):
        SimulationOptions(atol=0.0)
    with pytest.raises(SimulationError, match="method 'Euler' is not one of"):
        SimulationOptions(method="Euler")
    with pytest.raises(SimulationError, match="max_evaluations=0"):
        SimulationOptions(max_evaluations=0)
    with pytest.raises(SimulationError, match="max_seconds=-1"):
        SimulationOptions(max_seconds=-1.0)


def test_work_is_bounded(robot):
    t = np.array([0.0, 1e5])
    nu0 = np.array([1.0, 2.0, 0.5, -0.8])
    with pytest.raises(SimulationError, match="after 300 right-hand-side evaluations.*--max-evaluations") as caught:
        simulate(robot, lambda _t: np.zeros(4), t, np.zeros(5), nu0, options=SimulationOptions(max_evaluations=300))
    assert (caught.value.option, caught.value.limit) == ("max_evaluations", 300) and 0 < caught.value.time < 1e5
    # A pace that cannot finish stops early, long before the budget is spent: here at 1024 of 20000.
    with pytest.raises(SimulationError, match="after 1024 .* would need about .* 10 times the limit of 20000"):
        simulate(robot, lambda _t: np.zeros(4), t, np.zeros(5), nu0, options=SimulationOptions(max_evaluations=20000))
    huge = lambda _t: np.full(4, 1e9)  # noqa: E731
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no numpy RuntimeWarning leaks out of the failing integration
        with pytest.raises(SimulationError, match="simulation failed at t=.*Required step size"):
            simulate(robot, huge, np.array([0.0, 10.0]), np.zeros(5), nu0, options=SimulationOptions(atol=1e-300))
    with pytest.raises(SimulationError, match="wall-clock time.*--max-seconds"):
        simulate(robot, huge, np.array([0.0, 10.0]), np.zeros(5), nu0, options=SimulationOptions(max_seconds=0.05))


def test_feedback_is_added_and_reported(robot):
    # A pure spring on joint 1 about 0 (kp = 5 N m/rad) from theta_1 = 0.1 rad at rest, nothing else moving:
    # the feedback reported is -5 theta_1 at every sample, and the applied effort is that feedback.
    kp = np.array([0.0, 0.0, 5.0, 0.0])
    t = np.linspace(0.0, 0.5, 6)
    sim = simulate(robot, lambda _t: np.zeros(4), t, np.array([0, 0, 0, 0.1, 0]), np.zeros(4),
                   feedback=lambda _t, p, v: -kp * p)  # fmt: skip
    np.testing.assert_allclose(sim.tau_feedback[:, 2], -5.0 * sim.q[:, 3], rtol=1e-12)
    np.testing.assert_allclose(sim.tau, sim.tau_feedback, rtol=1e-12)
    assert sim.q[-1, 3] < 0.1 - 1e-3  # the spring pulled it back


REFERENCE_TOL = 1e-12  # [rad, rad/s]


def test_tracking_reference_is_exact_for_cubic_motions(robot):
    # Wheel rates 1 + t^2 and an arm joint at t^3: the Hermite pieces through the file's derivatives are exact
    # for them, and the wheel angle is the closed-form integral 0.5 + t + t^3 / 3 from the file's first angle.
    from mobman.files.results import layout
    from mobman.simulation.tracking import Reference

    t = np.linspace(0.0, 2.0, 9)
    cols = {"t": t, "theta_l_dot": 1 + t**2, "theta_r_dot": 2 * (1 + t**2), "theta_l_ddot": 2 * t,
            "theta_r_ddot": 4 * t, "theta_l": np.full_like(t, 0.5), "theta_r": np.zeros_like(t),
            "theta_1": t**3, "theta_1_dot": 3 * t**2, "theta_1_ddot": 6 * t,
            "theta_2": np.zeros_like(t), "theta_2_dot": np.zeros_like(t), "theta_2_ddot": np.zeros_like(t)}  # fmt: skip
    reference = Reference(cols, layout(robot))
    for s in (0.0, 0.13, 0.77, 1.5, 2.0):
        positions, rates = reference.at(s)
        np.testing.assert_allclose(positions, [0.5 + s + s**3 / 3, 2 * (s + s**3 / 3), s**3, 0.0],
                                   atol=REFERENCE_TOL)  # fmt: skip
        np.testing.assert_allclose(rates, [1 + s**2, 2 * (1 + s**2), 3 * s**2, 0.0], atol=REFERENCE_TOL)
    np.testing.assert_allclose(reference.at(5.0)[0], reference.at(2.0)[0], atol=0)  # held after the file's end
