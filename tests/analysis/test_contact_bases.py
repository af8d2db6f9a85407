"""Ground contact on every base against closed forms: statics on four wheels, a steady turn's centripetal force
shared by the wheels, tipping at a known sideways acceleration, a caster's contact moving with its swivel."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from mobman.analysis.contact import analyse_contact, convex_hull, signed_distance
from mobman.analysis.verdicts import analyse
from mobman.dynamics.inverse import torques
from mobman.motion import Motion
from mobman.robot.robot import load_robot
from tests.support import base_urdfs as bu
from tests.support.urdfs import write

G = 9.81


def _load(tmp_path, text: str, **options):  # type: ignore[no-untyped-def]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_robot(write(tmp_path, text), **options)


def _platform_motion(t, x, xd, xdd):  # type: ignore[no-untyped-def]
    """A Motion of the platform alone (no arm): (N, 3) pose, rates and accelerations."""
    return Motion(t, np.asarray(x, float), np.asarray(xd, float), np.asarray(xdd, float), np.zeros((len(t), 0)))


def _mass(b: bu.Base, wheels: int = 4) -> float:
    return b.body_mass + wheels * b.wheel_mass


def test_a_static_robot_on_four_mecanum_wheels_carries_the_loads_of_statics(tmp_path):
    """At rest, centre of mass x_c ahead of the wheels' centre: the front pair carries W (1/2 + x_c / L) (lever
    rule), shared equally left and right (symmetry), and no wheel transmits a tangential force."""
    b = bu.Base(arm=False, body_com_x=0.06)
    robot = _load(tmp_path, bu.mecanum_urdf(b), base="mecanum")
    t = np.linspace(0.0, 1.0, 5)
    zero = np.zeros((5, 3))
    contact = analyse_contact(robot, torques(robot, _platform_motion(t, zero, zero, zero)))
    weight = _mass(b) * G
    x_c = b.body_mass * b.body_com_x / _mass(b)
    front = weight * (0.5 + x_c / b.wheelbase) / 2
    rear = weight * (0.5 - x_c / b.wheelbase) / 2
    expected = {"front": front, "rear": rear}
    assert len(contact.geometry.drive) == 4
    for k, name in enumerate(contact.geometry.names[:4]):
        np.testing.assert_allclose(contact.normal[:, k], expected[name.split("_")[1]], rtol=1e-9)
    np.testing.assert_allclose(contact.friction_usage, 0.0, atol=1e-9)
    np.testing.assert_allclose(contact.tip_margin, b.wheelbase / 2 - x_c, rtol=1e-9)  # the front edge is nearest


def _circle(radius: float, omega: float, t):  # type: ignore[no-untyped-def]
    """F on a circle of ``radius`` about (0, radius), heading along it: x = R sin(w t), y = R (1 - cos(w t))."""
    a = omega * t
    q = np.stack([radius * np.sin(a), radius * (1 - np.cos(a)), a], -1)
    qd = np.stack([radius * omega * np.cos(a), radius * omega * np.sin(a), np.full_like(a, omega)], -1)
    qdd = np.stack([-radius * omega**2 * np.sin(a), radius * omega**2 * np.cos(a), np.zeros_like(a)], -1)
    return _platform_motion(t, q, qd, qdd)


def test_a_steady_turn_shares_the_centripetal_force_over_the_mecanum_wheels(tmp_path):
    """A steady turn at rate w on radius R: in the heading frame the wheels' forces add up to M w^2 (-x_c, R)
    (the centre of mass x_c ahead of F goes round the centre at (0, R)). Each wheel's rolling-direction force
    equals its torque / r (constant spin: the wheel's own body takes nothing), and a 45-degree roller pushes
    as much along the axle as along the rolling direction (the force lies along the roller's axis)."""
    b = bu.Base(arm=False, body_com_x=0.05)
    robot = _load(tmp_path, bu.mecanum_urdf(b), base="mecanum")
    radius, omega = 1.5, 0.8
    t = np.linspace(0.0, 2.0, 41)
    result = torques(robot, _circle(radius, omega, t))
    contact = analyse_contact(robot, result)
    mass = _mass(b)
    x_c = b.body_mass * b.body_com_x / mass
    np.testing.assert_allclose(contact.longitudinal.sum(1), -mass * omega**2 * x_c, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(contact.lateral.sum(1), mass * omega**2 * radius, rtol=1e-9)
    wheels = [robot.actuators.index(w.joint) for w in robot.base.wheels]
    np.testing.assert_allclose(contact.longitudinal, result.tau[:, wheels] / b.radius, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(np.abs(contact.lateral), np.abs(contact.longitudinal), rtol=1e-9)
    usage = np.hypot(contact.longitudinal, contact.lateral) / (contact.mu * contact.normal[:, :4])
    np.testing.assert_allclose(contact.friction_usage, usage, rtol=1e-12)


def _sideways(acc: float, t):  # type: ignore[no-untyped-def]
    """F accelerating straight to the left at ``acc``, heading fixed: y = acc t^2 / 2."""
    n = len(t)
    q = np.stack([np.zeros(n), acc * t**2 / 2, np.zeros(n)], -1)
    qd = np.stack([np.zeros(n), acc * t, np.zeros(n)], -1)
    qdd = np.stack([np.zeros(n), np.full(n, acc), np.zeros(n)], -1)
    return _platform_motion(t, q, qd, qdd)


@pytest.mark.parametrize("acc", [2.0, 6.0])
def test_a_tall_mecanum_robot_tips_at_the_acceleration_statics_gives(tmp_path, acc):
    """Accelerating sideways at a, the ZMP lies h a / g to the right of the centre of mass (h its height): the
    margin to the right edge (the wheels' contacts at y = -track / 2) is track / 2 - h a / g, negative beyond
    a = g track / (2 h) = 4.0 m/s^2 here, and the verdict says the robot tips."""
    b = bu.Base(arm=False, body_com_z=0.6, wheel_mass=0.5)
    robot = _load(tmp_path, bu.mecanum_urdf(b), base="mecanum")
    result = torques(robot, _sideways(acc, np.linspace(0.0, 0.5, 11)))
    contact = analyse_contact(robot, result)
    height = (b.body_mass * b.body_com_z + 4 * b.wheel_mass * b.radius) / _mass(b)
    np.testing.assert_allclose(contact.zmp_root[:, 1], -height * acc / G, rtol=1e-9)
    np.testing.assert_allclose(contact.tip_margin, b.track / 2 - height * acc / G, rtol=1e-9)
    verdict = analyse(result, mu=0.8)
    tips = acc > G * b.track / (2 * height)
    assert contact.tips is tips and verdict.ok is not tips
    assert any("the robot tips" in str(e) for e in verdict.problems()) is tips


def test_a_casters_contact_trails_its_swivel_and_moves_the_support_polygon(tmp_path):
    """Four powered off-centred casters (trail d = 0.03 m) start at swivel 0 (contacts d behind their axes along
    x) and the base drives to the left: each contact stays d from its swivel axis, and the casters turn until
    they trail behind the motion, at (x_i, y_i - d). The tip margin is the ZMP's distance to that sample's
    polygon, not to the swivel-0 one."""
    d = 0.03
    b = bu.Base(arm=False, caster_offset=d)
    robot = _load(tmp_path, bu.offset_caster_urdf(b, powered=True))
    assert robot.base_kind == "caster"
    result = _drive_left(robot, 3.0)
    n = len(result.motion.t)
    contact = analyse_contact(robot, result)
    assert contact.points is not None
    pivots = {w.joint: np.array(w.pivot) for w in robot.base.wheels}
    for k, name in enumerate(contact.geometry.names[:4]):
        offset = contact.points[:, k] - pivots[name]
        np.testing.assert_allclose(np.linalg.norm(offset, axis=1), d, rtol=1e-9)
        np.testing.assert_allclose(offset[0], [-d, 0.0], atol=1e-12)  # swivel 0: behind along x
        np.testing.assert_allclose(offset[-1], [0.0, -d], atol=1e-6)  # trailing the motion to the left
    corners = np.array([[sx * b.wheelbase / 2, sy * b.track / 2 - d] for sx in (1, -1) for sy in (1, -1)])
    last = contact.zmp_root[-1:]
    np.testing.assert_allclose(contact.tip_margin[-1], signed_distance(last, convex_hull(corners))[0], atol=1e-6)
    at_zero = signed_distance(last, contact.geometry.polygon)[0]
    assert abs(contact.tip_margin[-1] - at_zero) > 0.01  # the swivel-0 polygon would say otherwise
    assert contact.polygon_world().shape == (n, 4, 2)
    assert math.isfinite(contact.max_friction_usage[0])


def _drive_left(robot, duration: float, speed: float = 0.2):
    """torques() of the base driving to its left at ``speed`` [m/s] for ``duration`` [s] (100 samples a second),
    its heading held at 0."""
    t = np.linspace(0.0, duration, round(100 * duration) + 1)
    n = len(t)
    q = np.stack([np.zeros(n), speed * t, np.zeros(n)], -1)
    qd = np.tile([0.0, speed, 0.0], (n, 1))
    return torques(robot, _platform_motion(t, q, qd, np.zeros((n, 3))))


def test_casters_on_a_turntable_turn_with_it(tmp_path):
    """HSR's base: the driven wheels and two ball casters ride on one powered turntable, the wheels d = 0.11 m
    behind its axis. The balls are contacts (without them the wheels alone span no polygon), and as the base
    drives to the left the turntable turns to trail (beta -> pi/2): each ball's contact is its angle-0 point
    turned by beta about the axis, and the tip margin is the ZMP's distance to that sample's polygon."""
    b = bu.Base(radius=0.04, track=0.266, caster_offset=0.11, arm=False, body_com_x=0.08)  # the mass ahead
    robot = _load(tmp_path, bu.turntable_urdf(b))
    assert robot.base_kind == "caster"
    result = _drive_left(robot, 6.0)
    contact = analyse_contact(robot, result)
    names = contact.geometry.names
    assert names[2:] == ("ball_left_z_link", "ball_right_z_link")
    assert contact.geometry.carriers == (None, None, "turntable_joint", "turntable_joint")
    beta = result.wheel_angle[:, robot.base_joints.index("turntable_joint")]
    assert beta[-1] == pytest.approx(math.pi / 2, abs=1e-3)
    c, s = np.cos(beta)[:, None], np.sin(beta)[:, None]
    for k, sy in ((2, 1), (3, -1)):
        x0, y0 = bu.BALL_AHEAD[0], sy * bu.BALL_AHEAD[1]
        np.testing.assert_allclose(contact.points[:, k], np.hstack([c * x0 - s * y0, s * x0 + c * y0]), atol=1e-12)
    corners = contact.points[-1]
    last = contact.zmp_root[-1:]
    np.testing.assert_allclose(contact.tip_margin[-1], signed_distance(last, convex_hull(corners))[0], atol=1e-12)
    assert abs(contact.tip_margin[-1] - signed_distance(last, contact.geometry.polygon)[0]) > 0.01
    np.testing.assert_allclose(contact.normal.sum(1), (_mass(b, wheels=2) + b.caster_mass + 6 * 0.1) * G, rtol=1e-9)


def test_least_peak_torques_move_the_wheels_ground_forces_with_them(tmp_path):
    """redundancy = 'minimum_peak' adds internal torques (the wheels pushing against each other): each wheel's
    rolling-direction force still equals its torque / r, and the forces still add up to the centripetal one."""
    b = bu.Base(arm=False, body_com_x=0.05)
    robot = _load(tmp_path, bu.mecanum_urdf(b), base="mecanum", redundancy="minimum_peak")
    radius, omega = 1.5, 0.8
    result = torques(robot, _circle(radius, omega, np.linspace(0.0, 2.0, 21)))
    contact = analyse_contact(robot, result)
    wheels = [robot.actuators.index(w.joint) for w in robot.base.wheels]
    plain = torques(_load(tmp_path / "..", bu.mecanum_urdf(b), base="mecanum"), result.motion)
    assert np.max(np.abs(result.tau[:, wheels] - plain.tau[:, wheels])) > 1e-3  # the internal torques moved them
    np.testing.assert_allclose(contact.longitudinal, result.tau[:, wheels] / b.radius, rtol=1e-9, atol=1e-9)
    mass = _mass(b)
    np.testing.assert_allclose(contact.lateral.sum(1), mass * omega**2 * radius, rtol=1e-9)


@pytest.mark.parametrize("offset", [0.03, 0.0])
def test_passive_casters_of_a_differential_drive_trailing_their_swivel_are_said(tmp_path, offset):
    """A differential drive's passive casters are taken at swivel 0: where a caster's wheel trails its swivel
    axis (by the URDF's offset: 30 mm), the summary says that its contact, and so the margin, may lie that far
    elsewhere; centred casters say nothing."""
    from mobman import Unicycle, poly7, sample_motion
    from mobman.analysis.contact import contact_summary
    from mobman.analysis.contact.geometry import TRAIL_TOL, contact_geometry

    robot = _load(tmp_path, bu.offset_caster_urdf(bu.Base(caster_offset=offset)))
    geom = contact_geometry(robot)
    np.testing.assert_allclose(geom.trails, [0.0, 0.0, offset, offset], atol=1e-12)
    z = np.zeros(len(robot.arm_joints))
    motion = sample_motion(Unicycle([0.2], [0.3], robot.reference_offset, (0.0, 1.0)),
                           poly7(0.0, 1.0, (z, z, z, z), (z, z, z, z)), np.linspace(0.0, 1.0, 11))  # fmt: skip
    lines = contact_summary(analyse_contact(robot, torques(robot, motion), mu=0.8))
    said = [line for line in lines if line.startswith("casters taken at swivel 0")]
    if offset > TRAIL_TOL:
        assert len(said) == 1 and "caster_front_wheel_link 30 mm" in said[0] and "up to 0.03 m" in said[0]
    else:
        assert said == []
