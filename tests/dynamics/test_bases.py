"""Every ideal base through one assembly (mobman.dynamics.bases), against closed forms written here.

The URDFs are our own (tests/support/base_urdfs.py). Each test fails on the code before issue 19, which refused
every one of these bases at load time (and had no general assembly for the differential drive).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from constraints import JointActuation, RollingWheelConstraint
from mobman.dynamics.bases import base_kinematics, base_solution, energy_rate
from mobman.dynamics.inverse import torques
from mobman.motion import Hold, JointMotions, sample_motion
from mobman.robot.robot import load_robot
from mobman.trajectories.platform import HeadingFromConstraint, PolynomialPlatform, feasible_paper_platform
from tests.support import base_urdfs as bu
from tests.support.urdfs import write

T = np.linspace(0.0, 2.0, 161)


def _load(tmp_path, text: str, **options):  # type: ignore[no-untyped-def]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_robot(write(tmp_path, text), **options)


def _random_platform(seed: int) -> PolynomialPlatform:
    """A smooth platform motion in x, y and heading independently: cubics with random coefficients, moving ahead
    throughout (a steered wheel's direction is undefined where its steering axis stands still)."""
    rng = np.random.default_rng(seed)
    coef = rng.uniform(-0.1, 0.1, size=(3, 4))
    coef[:, 0] = 0.0
    coef[0, 1] = 0.4
    return PolynomialPlatform(*coef)


def _motion(robot, platform):  # type: ignore[no-untyped-def]
    holds = [Hold(0.2 * (i + 1) * (-1) ** i) for i in range(len(robot.arm_joints))]
    return sample_motion(platform, JointMotions(holds), T)


def _body_velocity(motion):  # type: ignore[no-untyped-def]
    phi = motion.q[:, 2]
    c, s = np.cos(phi), np.sin(phi)
    xd, yd = motion.q_dot[:, 0], motion.q_dot[:, 1]
    return c * xd + s * yd, -s * xd + c * yd, motion.q_dot[:, 2]


def test_mecanum_wheel_rates_are_the_textbook_formula(tmp_path):
    """Lynch and Park, Modern Robotics, Eq. (13.10): r w_i = v_x -+ v_y -+ (l + w) omega in the X arrangement."""
    b = bu.Base()
    robot = _load(tmp_path, bu.mecanum_urdf(b), base="mecanum")
    motion = _motion(robot, _random_platform(1))
    kin = base_kinematics(robot, motion)
    vx, vy, w = _body_velocity(motion)
    lw = b.wheelbase / 2 + b.track / 2
    expected = {
        "wheel_front_left_joint": vx - vy - lw * w,
        "wheel_front_right_joint": vx + vy + lw * w,
        "wheel_rear_left_joint": vx + vy - lw * w,
        "wheel_rear_right_joint": vx - vy + lw * w,
    }
    for name, value in expected.items():
        np.testing.assert_allclose(kin.rate[:, kin.joints.index(name)], value / b.radius, rtol=0, atol=1e-12)
    np.testing.assert_allclose(kin.residual, 0.0, atol=1e-12)


def test_roller_angles_given_per_wheel_change_the_formula(tmp_path):
    """Rollers at +45 degrees on every wheel: r w_i = v_x - v_y - (x_i + y_i) omega for each (x_i, y_i)."""
    b = bu.Base()
    angles = {f"wheel_{c}_joint": 45.0 for c in ("front_left", "front_right", "rear_left", "rear_right")}
    robot = _load(tmp_path, bu.mecanum_urdf(b), base="mecanum", roller_angles=angles)
    motion = _motion(robot, _random_platform(2))
    kin = base_kinematics(robot, motion)
    vx, vy, w = _body_velocity(motion)
    for corner, (x, y, _) in b.wheel_centres().items():
        rate = kin.rate[:, kin.joints.index(f"wheel_{corner}_joint")]
        np.testing.assert_allclose(rate * b.radius, vx - vy - (x + y) * w, rtol=0, atol=1e-12)


def _bases(tmp_path):  # type: ignore[no-untyped-def]
    """(name, robot, platform) of every ideal base built here; the car's motion satisfies its rear axle's Eq. (1)."""
    out = []
    for name, text, options in (
        ("mecanum", bu.mecanum_urdf(bu.Base()), {"base": "mecanum"}),
        ("pr2 casters", bu.caster_pr2_urdf(), {}),
        ("off-centred casters", bu.offset_caster_urdf(bu.Base(caster_offset=0.03), powered=True), {}),
    ):
        folder = tmp_path / name.replace(" ", "_")
        folder.mkdir()
        out.append((name, _load(folder, text, **options), _random_platform(len(out) + 3)))
    folder = tmp_path / "car"
    folder.mkdir()
    b = bu.Base(arm=False)
    car = _load(folder, bu.car_urdf(b))
    out.append(("car", car, HeadingFromConstraint([0.0, 0.2, 0.1, -0.03], [0.0, 0.05, 0.06, -0.02], b.wheelbase / 2,
                                                  (0.0, 2.0))))  # fmt: skip
    paper = load_robot("paper")
    out.append(("differential (paper)", paper, feasible_paper_platform(paper.reference_offset, (0.0, 2.0))))
    return out


def test_power_balance_of_every_ideal_base_along_random_smooth_motions(tmp_path):
    """sum(tau q_dot) = dE/dt (E from Pinocchio's energies, not the RNEA) to 1e-9 of the peak power, no slip."""
    for name, robot, platform in _bases(tmp_path):
        motion = _motion(robot, platform)
        sol = base_solution(robot, motion)
        kin = sol.kinematics
        q, v, a = robot.full_state(motion.q, motion.q_dot, motion.q_ddot, kin.angle, kin.rate, kin.acc)
        efforts = sol.tau @ JointActuation(robot.model, sol.joints).matrix(q[0]).T
        power = np.einsum("ni,ni->n", efforts, v)
        rate = energy_rate(robot, q, v, a)
        scale = max(1.0, float(np.abs(rate).max()))
        assert np.abs(power - rate).max() <= 1e-9 * scale, name
        assert kin.residual.max() <= 1e-12, name


def test_minimum_norm_torques_are_orthogonal_to_the_internal_torques(tmp_path):
    for name, robot, platform in _bases(tmp_path)[:3]:  # the redundant ones: 4 mecanum wheels, 12 and 8 casters
        motion = _motion(robot, platform)
        sol = base_solution(robot, motion)
        assert sol.internal.shape[2] == robot.base.redundancy > 0, name
        np.testing.assert_allclose(np.einsum("nj,njr->nr", sol.tau, sol.internal), 0.0, atol=1e-9)
        # the internal torques move nothing: added to tau, Eq. (14) is still solved with the same motion
        constraint = RollingWheelConstraint(robot.model, list(robot.wheels))
        kin = sol.kinematics
        q, _, _ = robot.full_state(motion.q, motion.q_dot, motion.q_ddot, kin.angle, kin.rate, kin.acc)
        e = JointActuation(robot.model, sol.joints).matrix(q[0])
        for i in (0, len(q) // 2, len(q) - 1):
            s = constraint.null_spaces(q[i : i + 1])[0]
            np.testing.assert_allclose(s.T @ e @ sol.internal[i], 0.0, atol=1e-9)


def _pivot_velocity(motion, x: float, y: float):  # type: ignore[no-untyped-def]
    vx, vy, w = _body_velocity(motion)
    return vx - w * y, vy + w * x


def test_steered_wheel_axles_are_perpendicular_to_their_pivot_velocity_and_every_row_vanishes(tmp_path):
    """A steered wheel rolls without sliding when its axle is perpendicular to the velocity of its steering axis."""
    for name, robot, platform in _bases(tmp_path):
        if name not in ("pr2 casters", "car"):
            continue
        motion = _motion(robot, platform)
        kin = base_kinematics(robot, motion)
        for wheel in robot.base.wheels:
            if wheel.role != "steered":
                continue
            beta = kin.angle[:, kin.joints.index(wheel.steering)]
            axle = math.atan2(wheel.axis[1], wheel.axis[0]) + wheel.steering_sign * beta
            px, py = _pivot_velocity(motion, *wheel.pivot)
            np.testing.assert_allclose(np.cos(axle) * px + np.sin(axle) * py, 0.0, atol=1e-12)
            rate = kin.rate[:, kin.joints.index(wheel.steering)]  # the exact rate: the angle's derivative
            np.testing.assert_allclose(np.gradient(beta, T)[2:-2], rate[2:-2], atol=2e-3 * max(1, np.abs(rate).max()))
        q, v, _ = robot.full_state(motion.q, motion.q_dot, motion.q_ddot, kin.angle, kin.rate, kin.acc)
        rows = RollingWheelConstraint(robot.model, list(robot.wheels)).matrices(q)
        np.testing.assert_allclose(np.einsum("nkv,nv->nk", rows, v), 0.0, atol=1e-12)


def test_caster_swivels_follow_their_ode_and_every_row_vanishes(tmp_path):
    """s beta_dot = a(beta) . v_P / d - phi_dot: the caster's sideways row, d its trail."""
    name, robot, platform = _bases(tmp_path)[2]
    motion = _motion(robot, platform)
    kin = base_kinematics(robot, motion)
    casters = [w for w in robot.base.wheels if w.role == "caster"]
    assert len(casters) == 4 and all(abs(w.trail - 0.03) < 1e-12 for w in casters)
    for wheel in casters:
        beta = kin.angle[:, kin.joints.index(wheel.steering)]
        assert beta[0] == 0.0  # from the URDF's angle
        axle = math.atan2(wheel.axis[1], wheel.axis[0]) + wheel.steering_sign * beta
        px, py = _pivot_velocity(motion, *wheel.pivot)
        expected = wheel.steering_sign * ((np.cos(axle) * px + np.sin(axle) * py) / wheel.trail - motion.q_dot[:, 2])
        rate = kin.rate[:, kin.joints.index(wheel.steering)]
        np.testing.assert_allclose(rate, expected, atol=1e-9)
        np.testing.assert_allclose(np.gradient(rate, T)[2:-2], kin.acc[2:-2, kin.joints.index(wheel.steering)],
                                   atol=5e-3 * max(1.0, np.abs(kin.acc).max()))  # fmt: skip
    q, v, _ = robot.full_state(motion.q, motion.q_dot, motion.q_ddot, kin.angle, kin.rate, kin.acc)
    rows = RollingWheelConstraint(robot.model, list(robot.wheels)).matrices(q)
    np.testing.assert_allclose(np.einsum("nkv,nv->nk", rows, v), 0.0, atol=1e-12)


@pytest.mark.parametrize("source", ["paper", "tiago"])
def test_the_differential_drive_through_the_general_assembly_equals_todays_result(source):
    robot = load_robot(source)
    platform = PolynomialPlatform([0.0, 0.1, 0.05, -0.01], [0.0, 0.1, 0.03, 0.02], [0.0, 0.3, -0.1, 0.02])
    motion = sample_motion(platform, JointMotions([Hold(0.1 * i) for i in range(len(robot.arm_joints))]), T,
                           check=False)  # fmt: skip
    today, general = torques(robot, motion, "b"), torques(robot, motion, "general")
    for field in ("tau", "lam", "residual", "wheel_rate", "wheel_angle", "wheel_acc"):
        x, y = getattr(today, field), getattr(general, field)
        assert np.abs(x - y).max() <= 1e-12 * max(1.0, np.abs(x).max()), field
    assert np.abs(general.fit_residual).max() <= 1e-12 * max(1.0, np.abs(today.tau).max())


def test_a_motion_no_motor_can_drive_is_refused(tmp_path):
    """Rollers at +45 degrees on every wheel: r w_i = v_x - v_y - (x_i + y_i) omega leaves (v_x, v_y) = (1, 1)
    turning no wheel, so no motor pushes that way. Accelerating along it gave 3e15 N m with exit 0 (least squares
    on an unbalanced Eq. (14)); the X arrangement drives the same motion with Eq. (14) balanced."""
    from mobman.errors import DynamicsError

    b = bu.Base(arm=False)
    diagonal = PolynomialPlatform([0.0, 0.0, 0.1], [0.0, 0.0, 0.1], [0.0])
    angles = {f"wheel_{c}_joint": 45.0 for c in ("front_left", "front_right", "rear_left", "rear_right")}
    alike = _load(tmp_path, bu.mecanum_urdf(b), base="mecanum", roller_angles=angles)
    with pytest.raises(DynamicsError, match="motors cannot produce this motion: Eq. \\(14\\) stays unbalanced"):
        torques(alike, _motion(alike, diagonal))
    x_arrangement = _load(tmp_path, bu.mecanum_urdf(b), base="mecanum")
    assert np.max(torques(x_arrangement, _motion(x_arrangement, diagonal)).fit_residual) < 1e-9


def test_a_steered_wheel_a_rounded_angle_puts_off_its_axis_is_put_on_it(tmp_path):
    """Neobotix MPO-700 turns its right wheels by rpy 3.14, not pi: their contacts lie 0.045 sin(0.0016) = 72 um
    off their steering axes, within the 1 mm taken as on them. The steered kinematics assume them on it, so the
    rows slipped by 1e-4 m/s and Eq. (14) stayed unbalanced (torques refused, blaming the roller angles and the
    transmissions); at q = 0 the skewed axles did not meet and the base was refused as over-constrained. The
    wheels are put on their axes (said), and the torques are those of the exact description to the offset."""
    folder = tmp_path / "rounded"
    folder.mkdir()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        rounded = load_robot(write(folder, bu.steered_beside_urdf(right_yaw=3.14)))
    exact = _load(tmp_path, bu.steered_beside_urdf(right_yaw=math.pi))
    platform = _random_platform(5)
    one, two = (torques(r, _motion(r, platform), "general") for r in (rounded, exact))
    np.testing.assert_allclose(one.residual, 0.0, atol=1e-12)  # was 1.5e-4 m/s
    scale = np.abs(two.tau).max()
    np.testing.assert_allclose(one.tau, two.tau, atol=1e-3 * scale)  # the skew and offset of 72 um
    trail = 0.045 * math.sin(math.pi - 3.14)
    assert [name for name, _, _ in rounded.base.moved] == ["wheel_front_right_joint", "wheel_rear_right_joint"]
    assert [abs(d) for _, _, d in rounded.base.moved] == pytest.approx([trail, trail], rel=1e-6)
    assert any("put on it: wheel_front_right_joint by 71.7 um" in str(w.message) for w in caught)
    assert exact.base.moved == ()
