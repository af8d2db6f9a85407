"""A reference point anywhere: load_robot(..., reference_offset=d) puts F d ahead of the wheel axle (Eq. (1)'s l_G)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from mobman import RobotError, load_robot, sample_motion, soft_motion, time_grid
from mobman.dynamics.inverse import paper_torques, torques, wheel_torques
from mobman.errors import SingularKinematicsError
from mobman.robot.paper_description import DEFAULT_PATH
from mobman.trajectories import HeadingAlongPath, Unicycle, WaypointPath
from tests.support.rolling import largest_contact_speed

POSE_TOL = 1e-12  # [m] frames placed by the model against the geometry of the offset
TORQUE_TOL = 1e-9  # [N m or N] the same physical motion under two choices of F
RATE_TOL = 1e-9  # [rad/s] the same motion gives the same wheel rates
SLIP_TOL = 1e-9  # [m/s] contact-point velocity of a feasible motion
OFFSETS = (0.2, -0.15)  # [m] F ahead of and behind the axle


@pytest.fixture(scope="module")
def tiagos():
    return {d: load_robot("tiago_no_hand", reference_offset=d) for d in (None, *OFFSETS)}


def _axle_midpoint(robot, q):
    """World position of the wheel axle's midpoint: the mean of the two wheel joints' origins (full model)."""
    model = robot.model
    data = model.createData()
    qf, _, _ = robot.full_state(q[None], np.zeros((1, model.nv - 2)), np.zeros((1, model.nv - 2)),
                                np.zeros((1, 2)), np.zeros((1, 2)), np.zeros((1, 2)))  # fmt: skip
    pin.forwardKinematics(model, data, qf[0])
    return np.mean([data.oMi[model.getJointId(w.joint)].translation for w in robot.wheels], axis=0)


@pytest.mark.parametrize("d", OFFSETS)
def test_root_coordinates_are_those_of_f(tiagos, d):
    """q[0:3] = (x_F, y_F, phi): the axle midpoint lies exactly d behind (x, y) along the heading."""
    robot = tiagos[d]
    assert robot.reference_offset == d
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = np.concatenate([rng.uniform(-2, 2, 2), rng.uniform(-np.pi, np.pi, 1), np.zeros(len(robot.arm_joints))])
        heading = np.array([np.cos(q[2]), np.sin(q[2])])
        np.testing.assert_allclose(_axle_midpoint(robot, q)[:2], q[:2] - d * heading, atol=POSE_TOL)
    # The root link hangs where it did: its frame is the same world placement for the same physical pose.
    model, data = robot.reduced_model, robot.reduced_model.createData()
    pin.framesForwardKinematics(model, data, np.concatenate([[d, 0.0, 0.0], np.zeros(len(robot.arm_joints))]))
    np.testing.assert_allclose(data.oMf[model.getFrameId(robot.root_link)].translation[:2], [0.0, 0.0], atol=POSE_TOL)


def _arc(robot, duration=2.0):
    """One physical motion (axle midpoint from the origin, speed and turn rate), F wherever the robot puts it."""
    n = len(robot.arm_joints)
    arm = soft_motion(np.zeros(n), np.linspace(0.05, 0.3, n), jmax=2.0, amax=1.0, vmax=0.5)
    d = robot.reference_offset
    platform = Unicycle([0.05, 0.4, -0.1], [0.1, 0.3], d, (0.0, duration), (d, 0.0, 0.0))
    return sample_motion(platform, arm, time_grid(duration, 0.05))


def test_tiago_torques_do_not_depend_on_the_reference_point(tiagos):
    """Formulation (b) (TIAGo's wheels have inertia): the same wheel rates give the same torques for every d."""
    base = torques(tiagos[None], _arc(tiagos[None]))
    assert base.motion.q[0, 0] == 0.0  # TIAGo's own F is on its axle
    for d in OFFSETS:
        res = torques(tiagos[d], _arc(tiagos[d]))
        np.testing.assert_allclose(res.wheel_rate, base.wheel_rate, atol=RATE_TOL)
        np.testing.assert_allclose(res.tau, base.tau, atol=TORQUE_TOL)
        assert np.max(np.abs(res.residual)) < SLIP_TOL


def test_paper_urdf_torques_do_not_depend_on_the_reference_point():
    """Formulation (a) (massless wheels, A(q) of Eq. (11) with l_G = d) and (b) agree and do not depend on d."""
    own = load_robot(DEFAULT_PATH)  # F at the arm mount point, l_G = 0.5
    assert own.reference_offset == pytest.approx(0.5, abs=POSE_TOL)
    base = paper_torques(own, _arc(own))
    for d in (0.2, -0.3):
        robot = load_robot(DEFAULT_PATH, reference_offset=d)
        motion = _arc(robot)
        res = paper_torques(robot, motion)
        np.testing.assert_allclose(res.tau, base.tau, atol=TORQUE_TOL)
        np.testing.assert_allclose(wheel_torques(robot, motion).tau, res.tau, atol=TORQUE_TOL)


def test_viewer_geometry_follows_the_reference_point():
    """The URDF text the viewer builds its geometry from carries the same frames: same pose, same placements."""
    placements = []
    for d in (None, 0.2):
        robot = load_robot(DEFAULT_PATH, reference_offset=d)
        geom = pin.buildGeomFromUrdfString(robot.model, robot.urdf, pin.GeometryType.VISUAL)
        data, gdata = robot.model.createData(), geom.createData()
        q = pin.neutral(robot.model)
        q[:3] = [robot.reference_offset, 0.0, 0.0]  # the axle midpoint at the origin, heading +x
        pin.updateGeometryPlacements(robot.model, data, geom, gdata, q)
        placements.append({g.name: m.homogeneous for g, m in zip(geom.geometryObjects, gdata.oMg)})
    assert placements[0].keys() == placements[1].keys()
    for name, pose in placements[0].items():
        np.testing.assert_allclose(placements[1][name], pose, atol=POSE_TOL)


def test_tiago_follows_waypoints_without_slip(tiagos):
    """F 0.2 m ahead of the axle through waypoints: heading from Eq. (1), zero slip at every wheel contact."""
    robot = tiagos[0.2]
    path = WaypointPath([[0.0, 0.0, 0.0], [2.0, 0.6, 0.3], [4.0, 1.0, 1.0]])
    platform = HeadingAlongPath(path, robot.reference_offset, (0.0, 4.0))
    n = len(robot.arm_joints)
    arm = soft_motion(np.zeros(n), np.full(n, 0.1), jmax=1.0, amax=1.0, vmax=0.5)
    motion = sample_motion(platform, arm, time_grid(4.0, 0.1))
    res = torques(robot, motion)
    assert np.max(np.abs(res.residual)) < SLIP_TOL
    assert np.ptp(motion.q[:, 2]) > 0.5  # it turns
    assert largest_contact_speed(robot, motion, res) < SLIP_TOL
    with pytest.raises(SingularKinematicsError, match="l_G=0"):
        HeadingAlongPath(path, tiagos[None].reference_offset, (0.0, 4.0))


def test_reference_offset_is_refused_where_it_does_not_apply():
    with pytest.raises(RobotError, match=r"reference_offset does not apply to the paper's robot.*PaperParameters\(l_G"):
        load_robot(reference_offset=0.5)
    with pytest.raises(RobotError, match="reference_offset must be a finite number of metres, got nan"):
        load_robot("tiago_no_hand", reference_offset=float("nan"))


def test_info_says_where_f_is(capsys):
    from mobman.robot.robot import robot_info

    text = robot_info(load_robot("tiago_no_hand", reference_offset=0.2))
    assert "reference point F: 0.2000 m ahead of the wheel axle's midpoint" in text
    assert "'mobman_reference_point' added by reference_offset" in text and "singular" not in text
