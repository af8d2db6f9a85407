"""Ground contact: ZMP, support polygon, tip-over margin, loads and traction against closed forms."""

from __future__ import annotations

import io
import re
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pinocchio as pin
import pytest

from mobman import load_robot, load_scenario, sample_motion, soft_motion
from mobman.analysis.contact import (
    ContactError,
    GroundWrench,
    analyse_contact,
    contact_columns,
    contact_geometry,
    contact_summary,
    convex_hull,
    minimum_norm_loads,
    parse_ground,
    signed_distance,
    unilateral_loads,
    zero_moment_point,
)
from mobman.dynamics.inverse import torques
from mobman.motion import Motion
from mobman.report.contact_figures import contact_figure
from mobman.report.figures import figure_files
from mobman.robot.paper_description import JOINT_2_RISE, LINK_WIDTH, PLATFORM_BOTTOM, PLATFORM_HEIGHT, paper_urdf
from mobman.robot.paper_parameters import PAPER
from mobman.robot.robot import robot_from_urdf
from mobman.trajectories import Unicycle

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
G = 9.81  # [m/s^2], Pinocchio's default gravity
MASS = PAPER.m_0 + PAPER.m_1 + PAPER.m_2  # the paper robot's wheels are massless [kg]
FORCE_TOL = 1e-9  # [N], relative to m g below
POSITION_TOL = 1e-9  # [m]
ANGLE_TOL = 1e-9  # [N rad]
ARM = (0.7, -0.4)  # an arm configuration off the centre line [rad]


@pytest.fixture(scope="module")
def tiago():
    return load_robot("tiago_no_hand")


def paper_com(pose, arm=ARM):
    """Closed-form centre of mass of the paper robot (Tables 1, 2 and the description's heights) [m]."""
    x, y, phi = pose
    p = PAPER
    top = PLATFORM_BOTTOM + PLATFORM_HEIGHT
    a1, a12 = phi + arm[0], phi + arm[0] + arm[1]
    platform = np.array([x - p.l_G * np.cos(phi), y - p.l_G * np.sin(phi), PLATFORM_BOTTOM + PLATFORM_HEIGHT / 2])
    link1 = np.array([x + p.l_11 * np.cos(a1), y + p.l_11 * np.sin(a1), top + LINK_WIDTH / 4])
    elbow = np.array([x + p.l_1 * np.cos(a1), y + p.l_1 * np.sin(a1), top + LINK_WIDTH / 4 + JOINT_2_RISE])
    link2 = elbow + np.array([p.l_22 * np.cos(a12), p.l_22 * np.sin(a12), 0.0])
    return (p.m_0 * platform + p.m_1 * link1 + p.m_2 * link2) / MASS


def still(pose, arm, t):
    """The paper robot at rest (a Motion with zero rates)."""
    q = np.tile([*pose, *arm], (len(t), 1))
    return Motion(t, q, np.zeros_like(q), np.zeros_like(q), np.zeros((len(t), len(arm))))


def straight(pose, arm, accel, t):
    """Constant acceleration ``accel`` [m/s^2] along the heading, arm held: a rigid motion."""
    x0, y0, phi = pose
    c, s = np.cos(phi), np.sin(phi)
    q = np.column_stack([x0 + 0.5 * accel * c * t**2, y0 + 0.5 * accel * s * t**2, np.full_like(t, phi)])
    qd = np.column_stack([accel * c * t, accel * s * t, np.zeros_like(t)])
    qdd = np.column_stack([np.full_like(t, accel * c), np.full_like(t, accel * s), np.zeros_like(t)])
    n = len(t)
    arm_q = np.tile(arm, (n, 1))
    return Motion(t, np.hstack([q, arm_q]), np.hstack([qd, 0 * arm_q]), np.hstack([qdd, 0 * arm_q]), 0 * arm_q)


def test_at_rest_loads_sum_to_weight_and_zmp_is_the_com_projection(robot):
    pose = (0.3, -0.2, 0.9)
    res = analyse_contact(robot, torques(robot, still(pose, ARM, np.linspace(0, 1, 5))))
    np.testing.assert_allclose(res.normal.sum(axis=1), MASS * G, atol=FORCE_TOL * MASS * G)
    np.testing.assert_allclose(res.zmp, np.tile(paper_com(pose)[:2], (5, 1)), atol=POSITION_TOL)
    np.testing.assert_allclose(res.friction_usage, 0.0, atol=1e-12)
    assert not res.tips and not res.slides


def test_tiago_at_rest_loads_sum_to_its_weight(tiago):
    n = len(tiago.arm_joints)
    t = np.linspace(0, 1, 3)
    motion = Motion(t, np.zeros((3, 3 + n)), np.zeros((3, 3 + n)), np.zeros((3, 3 + n)), np.zeros((3, n)))
    res = analyse_contact(tiago, torques(tiago, motion))
    weight = sum(inertia.mass for inertia in tiago.model.inertias) * G
    np.testing.assert_allclose(res.normal.sum(axis=1), weight, atol=FORCE_TOL * weight)
    data = tiago.reduced_model.createData()
    com = pin.centerOfMass(tiago.reduced_model, data, pin.neutral(tiago.reduced_model))
    np.testing.assert_allclose(res.zmp, np.tile(com[:2], (3, 1)), atol=POSITION_TOL)


@pytest.mark.parametrize("accel", [1.5, -2.0])
def test_constant_acceleration_shifts_the_zmp_by_h_a_over_g(robot, accel):
    motion = straight((0.1, 0.4, 0.6), ARM, accel, np.linspace(0, 1, 6))
    res = analyse_contact(robot, torques(robot, motion))
    com = np.array([paper_com(q[:3]) for q in motion.q])
    h = com[:, 2:]  # the ground is z = 0
    heading = np.array([np.cos(0.6), np.sin(0.6)])
    expected = com[:, :2] - h * accel / G * heading  # behind the centre of mass when speeding up
    np.testing.assert_allclose(res.zmp, expected, atol=POSITION_TOL)
    np.testing.assert_allclose(res.normal.sum(axis=1), MASS * G, atol=FORCE_TOL * MASS * G)
    np.testing.assert_allclose(res.longitudinal.sum(axis=1), MASS * accel, atol=FORCE_TOL * MASS * G)


def test_turning_robot_needs_lateral_force_m_v_omega(robot):
    """Arm straight ahead: the CoM is on the centre line, d ahead of the axle; v, omega constant."""
    v, omega = 0.4, 0.6
    arm = (0.0, 0.0)
    t = np.linspace(0.0, 2.0, 9)
    platform = Unicycle([v], [omega], robot.reference_offset, (0.0, 2.0))
    motion = sample_motion(platform, _Held(arm), t)
    res = analyse_contact(robot, torques(robot, motion))
    p = PAPER
    d = (p.m_1 * (p.l_G + p.l_11) + p.m_2 * (p.l_G + p.l_1 + p.l_22)) / MASS
    np.testing.assert_allclose(res.lateral.sum(axis=1), MASS * v * omega, atol=FORCE_TOL * MASS * G)
    np.testing.assert_allclose(res.longitudinal.sum(axis=1), -MASS * d * omega**2, atol=FORCE_TOL * MASS * G)
    phi = motion.q[:, 2]
    left = np.stack([-np.sin(phi), np.cos(phi)], -1)
    np.testing.assert_allclose(np.sum(res.wrench.force[:, :2] * left, 1), MASS * v * omega, atol=FORCE_TOL * MASS * G)


class _Held:
    def __init__(self, values):
        self.values = np.asarray(values, dtype=float)

    def at(self, t):
        n = len(np.atleast_1d(t))
        return (np.tile(self.values, (n, 1)), *(np.zeros((n, len(self.values))) for _ in range(3)))


def _three_contact_robot():
    """The paper robot without its rear caster's collision sphere: two wheels and the front caster."""
    text = paper_urdf()
    start = text.index('<link name="caster_rear">')
    end = text.index("</link>", start)
    link = re.sub(r"    <collision>.*?</collision>\n", "", text[start:end], flags=re.S)
    return robot_from_urdf(text[:start] + link + text[end:], "paper robot, one caster")


@pytest.mark.parametrize("accel", [0.0, 1.2])
def test_three_contacts_carry_the_statics_solution(accel):
    robot = _three_contact_robot()
    pose = (0.0, 0.0, 0.4)
    res = analyse_contact(robot, torques(robot, straight(pose, ARM, accel, np.linspace(0, 1, 4))))
    assert res.geometry.names == ("wheel_left_joint", "wheel_right_joint", "caster_front")
    # Statics in the root frame: moments about the axle give the caster, moments about the centre line the wheels.
    com = paper_com(pose)
    c, s = np.cos(pose[2]), np.sin(pose[2])
    local = np.array([[c, s], [-s, c]]) @ com[:2]
    zmp = local - np.array([com[2] * accel / G, 0.0])
    weight = MASS * G
    x_wheels, x_caster = -PAPER.l_G, -PAPER.l_G + 0.8 * PAPER.l_G
    caster = weight * (zmp[0] - x_wheels) / (x_caster - x_wheels)
    left = (weight - caster) / 2 + weight * zmp[1] / PAPER.b
    right = (weight - caster) / 2 - weight * zmp[1] / PAPER.b
    np.testing.assert_allclose(res.normal, np.tile([left, right, caster], (4, 1)), atol=FORCE_TOL * weight)


def test_straight_acceleration_friction_usage_with_three_contacts():
    """Arm straight ahead, symmetric: each wheel pushes m a / 2 and carries half of what the caster leaves."""
    robot = _three_contact_robot()
    accel, mu = 1.2, 0.5
    res = analyse_contact(robot, torques(robot, straight((0, 0, 0), (0.0, 0.0), accel, np.linspace(0, 1, 3))), mu)
    com = paper_com((0, 0, 0), (0.0, 0.0))
    weight = MASS * G
    x_wheels, x_caster = -PAPER.l_G, -PAPER.l_G + 0.8 * PAPER.l_G
    caster = weight * (com[0] - com[2] * accel / G - x_wheels) / (x_caster - x_wheels)
    usage = (MASS * accel / 2) / (mu * (weight - caster) / 2)
    np.testing.assert_allclose(res.friction_usage, usage, rtol=1e-12)


@pytest.mark.parametrize("accel", [1.2, -1.2])
def test_wheel_joint_damping_and_friction_push_nothing_on_the_ground(accel):
    """URDF damping and friction act inside the wheel joint (between wheel and chassis): the motors spend them,
    the ground does not see them. Each wheel still pushes m a / 2 (a closed form), so the friction usage is the
    robot's without them. Braking (a < 0) while rolling ahead, the old traction tau / r took the damping for a
    forward push; with the Stretch's wheels (d 21.75, f 10.48) it read a usage of 474 at 0.3 m/s."""
    text = _three_contact_robot().urdf
    for joint in ("wheel_left_joint", "wheel_right_joint"):
        start = text.index(f'<joint name="{joint}"')
        end = text.index("</joint>", start)
        text = text[:end] + '<dynamics damping="3.0" friction="1.5"/>' + text[end:]
    robot = robot_from_urdf(text, "paper robot, one caster, damped wheels")
    assert robot.dissipation()[0][:2].tolist() == [3.0, 3.0]
    t = np.linspace(0, 1, 3)
    motion = straight((0, 0, 0), (0.0, 0.0), accel, t)
    if accel < 0:  # rolling ahead at 1 m/s while it brakes
        ahead = np.outer(t, [1.0, 0, 0, 0, 0])
        motion = Motion(t, motion.q + ahead, motion.q_dot + ahead / t[-1], motion.q_ddot, motion.joint_jerk)
    mu = 0.5
    res = analyse_contact(robot, torques(robot, motion), mu)
    np.testing.assert_allclose(res.longitudinal, MASS * accel / 2, rtol=1e-9)
    com = paper_com((0, 0, 0), (0.0, 0.0))
    weight = MASS * G
    x_wheels, x_caster = -PAPER.l_G, -PAPER.l_G + 0.8 * PAPER.l_G
    caster = weight * (com[0] - com[2] * accel / G - x_wheels) / (x_caster - x_wheels)
    np.testing.assert_allclose(res.friction_usage, abs(MASS * accel / 2) / (mu * (weight - caster) / 2), rtol=1e-9)


def test_minimum_norm_loads_are_an_equal_stiffness_suspension(tiago):
    """Equal springs under a rigid chassis deflect in a plane: loads are affine in the contact positions."""
    geom = contact_geometry(tiago)
    rng = np.random.default_rng(7)
    cop = rng.uniform(-0.1, 0.1, (20, 2))
    vertical = rng.uniform(300, 700, 20)
    loads = minimum_norm_loads(geom.points[:, :2], vertical, cop)
    basis = np.column_stack([np.ones(len(geom.points)), geom.points[:, :2]])
    coef, *_ = np.linalg.lstsq(basis, loads.T, rcond=None)
    np.testing.assert_allclose(basis @ coef, loads.T, atol=FORCE_TOL * 700)
    np.testing.assert_allclose(loads.sum(axis=1), vertical, atol=FORCE_TOL * 700)
    np.testing.assert_allclose(loads @ geom.points[:, :2], vertical[:, None] * cop, atol=FORCE_TOL * 700)


def _tiago_arc(tiago):
    n = len(tiago.arm_joints)
    arm = soft_motion(np.zeros(n), np.linspace(0.05, 0.4, n), jmax=2.0, amax=1.0, vmax=0.5)
    platform = Unicycle([0.0, 0.3, -0.05], [0.0, 0.2], tiago.reference_offset, (0.0, 3.0))
    return torques(tiago, sample_motion(platform, arm, np.linspace(0.1, 2.9, 15)))


def test_ground_wrench_equals_free_floating_rnea(tiago):
    """The same URDF on a free-flyer root: RNEA's root wrench is what the ground must apply, and the ZMP
    is the ground point about which that wrench has no horizontal moment."""
    result = _tiago_arc(tiago)
    res = analyse_contact(tiago, result)
    model = pin.buildModelFromXML(tiago.urdf, pin.JointModelFreeFlyer())
    data = model.createData()
    m = result.motion
    q, v, a = tiago.full_state(m.q, m.q_dot, m.q_ddot, result.wheel_angle, result.wheel_rate, result.wheel_acc)
    for i in range(len(m.t)):
        phi, phid, phidd = q[i, 2], v[i, 2], a[i, 2]
        rot = pin.utils.rpyToMatrix(0.0, 0.0, phi)
        qf = np.concatenate([[q[i, 0], q[i, 1], 0.0], pin.Quaternion(rot).coeffs(), q[i, 3:]])
        lin = rot.T @ np.array([v[i, 0], v[i, 1], 0.0])  # body-frame velocity of the root origin
        omega = np.array([0.0, 0.0, phid])
        lin_acc = rot.T @ np.array([a[i, 0], a[i, 1], 0.0]) - np.cross(omega, lin)
        vf = np.concatenate([lin, omega, v[i, 3:]])
        af = np.concatenate([lin_acc, [0.0, 0.0, phidd], a[i, 3:]])
        wrench = pin.rnea(model, data, qf, vf, af)[:6]  # at the root origin, root frame
        force = rot @ wrench[:3]
        moment_origin = rot @ wrench[3:]
        moment_com = moment_origin - np.cross(res.wrench.com[i] - np.array([q[i, 0], q[i, 1], 0.0]), force)
        np.testing.assert_allclose(res.wrench.force[i], force, atol=FORCE_TOL * 700)
        np.testing.assert_allclose(res.wrench.moment[i], moment_com, atol=FORCE_TOL * 700)
        # The ZMP: the ground wrench has no horizontal moment about it.
        zmp = np.array([*res.zmp[i], 0.0])
        moment_zmp = moment_origin + np.cross(np.array([q[i, 0], q[i, 1], 0.0]) - zmp, force)
        np.testing.assert_allclose(moment_zmp[:2], 0.0, atol=FORCE_TOL * 700)


def test_wheel_traction_carries_the_whole_horizontal_ground_force(tiago):
    """Torques and lambda (constraint inverse dynamics) against the centroidal momentum rate: two routes."""
    result = _tiago_arc(tiago)
    res = analyse_contact(tiago, result)
    phi = result.motion.q[:, 2]
    ahead = np.stack([np.cos(phi), np.sin(phi)], -1)
    left = np.stack([-np.sin(phi), np.cos(phi)], -1)
    wheels = res.longitudinal.sum(1)[:, None] * ahead + res.lateral.sum(1)[:, None] * left
    np.testing.assert_allclose(wheels, res.wrench.force[:, :2], atol=FORCE_TOL * 700)
    # ... and their moment about the vertical through the centre of mass is the ground's yaw moment.
    at = res.to_world(res.geometry.points[:2, :2]) - res.wrench.com[:, None, :2]  # (N, 2 wheels, 2)
    forces = res.longitudinal[..., None] * ahead[:, None, :] + res.lateral[..., None] * left[:, None, :]
    yaw = np.sum(at[..., 0] * forces[..., 1] - at[..., 1] * forces[..., 0], axis=1)
    np.testing.assert_allclose(yaw, res.wrench.moment[:, 2], atol=FORCE_TOL * 700)
    share = res.lateral / res.lateral.sum(axis=1, keepdims=True)
    drive = res.normal[:, :2] / res.normal[:, :2].sum(axis=1, keepdims=True)
    np.testing.assert_allclose(share, drive, rtol=1e-12)  # the sideways force goes with the wheel loads


def _cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def test_force_angle_at_rest_is_the_weight_times_the_smallest_tip_angle(robot):
    pose = (0.0, 0.0, 0.0)
    res = analyse_contact(robot, torques(robot, still(pose, ARM, np.linspace(0, 1, 2))))
    com = paper_com(pose)
    diamond = np.array([[-0.9, 0.0], [-0.5, -0.3], [-0.1, 0.0], [-0.5, 0.3]])  # rear, right, front, left
    np.testing.assert_allclose(res.geometry.polygon, diamond, atol=1e-12)
    dist = signed_distance(com[None, :2], diamond)[0]
    edges = [_cross(diamond[(k + 1) % 4] - diamond[k], com[:2] - diamond[k]) / 0.5 for k in range(4)]  # |edge| 0.5
    assert dist == pytest.approx(min(edges), abs=POSITION_TOL)
    expected = MASS * G * min(np.arctan2(e, com[2]) for e in edges)
    np.testing.assert_allclose(res.force_angle, expected, atol=ANGLE_TOL)
    np.testing.assert_allclose(res.tip_margin, dist, atol=POSITION_TOL)


def test_hard_braking_tips_tiago_and_the_slowed_motion_does_not():
    results = {}
    for name in ("tiago_brake_hard", "tiago_brake_slow"):
        scenario = load_scenario(EXAMPLES / f"{name}.toml")
        results[name] = analyse_contact(scenario.robot, torques(scenario.robot, scenario.motion()))
    hard, slow = results["tiago_brake_hard"], results["tiago_brake_slow"]
    assert hard.tips and hard.min_tip_margin[0] < -0.03
    assert hard.min_tip_margin[1] == pytest.approx(0.25, abs=1e-9)  # at the peak deceleration
    assert not slow.tips and slow.min_tip_margin[0] > 0.05 and not slow.slides
    assert "!! TIPS" in contact_summary(hard)[0]
    assert not any("!!" in line for line in contact_summary(slow)) and slow.violations() == []
    assert (
        hard.violations()[0]
        == f"the robot tips: its ZMP leaves the support polygon by {-hard.min_tip_margin[0]:.4g} m at t=0.25 s"
    )
    # The force-angle measure changes sign where the ZMP crosses the polygon's edge.
    clear = np.abs(hard.tip_margin) > 1e-6
    np.testing.assert_array_equal(np.sign(hard.force_angle[clear]), np.sign(hard.tip_margin[clear]))


def test_signed_distance_and_hull_of_a_square():
    square = convex_hull(np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5], [0.5, 0.0]], dtype=float))
    np.testing.assert_array_equal(square, [[0, 0], [1, 0], [1, 1], [0, 1]])  # counter-clockwise, no extras
    points = np.array([[0.5, 0.5], [0.2, 0.6], [1.5, 0.5], [2.0, 2.0], [1.0, 0.3]])
    np.testing.assert_allclose(signed_distance(points, square), [0.5, 0.2, -0.5, -np.sqrt(2), 0.0], atol=1e-15)


def test_lift_off_gives_no_zmp():
    wrench = GroundWrench(np.array([[1.0, 0.0, -5.0], [0.0, 0.0, 10.0]]), np.zeros((2, 3)), np.zeros((2, 3)), 1.0)
    zmp = zero_moment_point(wrench, 0.0)
    assert np.all(np.isnan(zmp[0])) and np.all(zmp[1] == 0.0)


def test_columns_units_and_figure(robot):
    res = analyse_contact(robot, torques(robot, straight((0, 0, 0), ARM, 1.0, np.linspace(0, 1, 11))))
    cols, units = contact_columns(res)
    assert list(cols) == ["zmp_x", "zmp_y", "tip_margin", "force_angle", "normal_wheel_left_joint",
                          "normal_wheel_right_joint", "normal_caster_front", "normal_caster_rear",
                          "friction_usage_l", "friction_usage_r"]  # fmt: skip
    assert units["zmp_x"] == "m" and units["normal_caster_rear"] == "N" and units["friction_usage_l"] == "-"
    assert all(len(v) == 11 for v in cols.values()) and set(units) == set(cols)
    shifted = res.geometry.polygon[None, :, :] + res.pose[:, None, :2]  # the heading stays 0
    np.testing.assert_allclose(res.polygon_world(), shifted, atol=1e-15)
    png = figure_files(contact_figure(res, "paper robot"))["png"]
    pixels = mpimg.imread(io.BytesIO(png), format="png")[..., :3]
    assert len(png) > 10_000 and np.mean(np.any(pixels < 0.9, axis=-1)) > 0.01


def test_errors_name_the_problem(robot):
    text = re.sub(r'(<link name="caster_\w+">.*?)    <collision>.*?</collision>\n', r"\1", paper_urdf(), flags=re.S)
    bare = robot_from_urdf(text, "paper robot without casters")
    with pytest.raises(ContactError, match="2 collinear points"):
        contact_geometry(bare)
    result = torques(robot, still((0, 0, 0), ARM, np.linspace(0, 1, 2)))
    for bad in (0.0, -1.0, float("nan"), "0.8", True):
        with pytest.raises(ContactError, match="positive friction coefficient"):
            analyse_contact(robot, result, mu=bad)
    assert parse_ground(None) == 0.8 and parse_ground({"mu": 0.5}) == 0.5 and parse_ground({}) == 0.8
    with pytest.raises(ContactError, match=r"ground\.mu must be a positive friction coefficient, got -0\.2"):
        parse_ground({"mu": -0.2})
    with pytest.raises(ContactError, match=r"unknown key ground\.'muu'"):
        parse_ground({"muu": 0.5})
    with pytest.raises(ContactError, match="ground must be a table"):
        parse_ground(0.8)


def test_unilateral_loads_push_only_and_balance(tiago):
    """Springs that cannot pull: non-negative, in equilibrium, a plane where touching, below it where lifted."""
    geom = contact_geometry(tiago)
    pts = geom.points[:, :2]
    rng = np.random.default_rng(11)
    cop = np.column_stack([rng.uniform(-0.17, 0.14, 200), rng.uniform(-0.09, 0.09, 200)])
    cop = cop[signed_distance(cop, geom.polygon) > 1e-3]
    vertical = np.full(len(cop), 600.0)
    linear = minimum_norm_loads(pts, vertical, cop)
    loads = unilateral_loads(pts, vertical, cop)
    assert np.any(linear < 0) and np.all(loads >= 0.0)  # the cases include lift-off
    np.testing.assert_allclose(loads.sum(axis=1), vertical, atol=FORCE_TOL * 600)
    np.testing.assert_allclose(loads @ pts, vertical[:, None] * cop, atol=FORCE_TOL * 600)
    basis = np.column_stack([np.ones(len(pts)), pts])
    for row in loads:
        touching = row > 0
        plane, *_ = np.linalg.lstsq(basis[touching], row[touching], rcond=None)
        np.testing.assert_allclose(basis[touching] @ plane, row[touching], atol=FORCE_TOL * 600)
        assert np.all(basis[~touching] @ plane <= FORCE_TOL * 600)  # lifted: the deflection would be a pull
    keep = np.all(linear >= 0, axis=1)
    np.testing.assert_allclose(loads[keep], linear[keep], atol=0.0)
