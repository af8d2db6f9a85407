"""Retiming every ideal base: a mecanum path against toppra (the wheel rates written here from the textbook
formula), the affine form against torques() of the same states, the retimed motion's torques and ground
contact recomputed, a caster's swivel as a function of s alone, and the skid-steer refusal."""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest
import toppra
from toppra.constraint import DiscretizationType, JointVelocityConstraint, SecondOrderConstraint
from toppra.interpolator import AbstractGeometricPath

from constraints import JointActuation, RollingWheelConstraint, inverse_dynamics
from mobman.analysis.contact import analyse_contact
from mobman.cli import main
from mobman.dynamics.bases import base_kinematics
from mobman.dynamics.inverse import torques
from mobman.files.scenario import load_scenario
from mobman.retime import GeometricPath, RetimeError, path_coefficients, retime, urdf_limits
from mobman.retime.ground import GroundOptions
from mobman.retime.optimal import retimed_motion
from mobman.retime.report import run_retime
from mobman.robot.robot import load_robot
from tests.support import base_urdfs as bu
from tests.support.scenarios import EXAMPLES
from tests.support.urdfs import write

GRID = 80
TOPPRA_GRID_RTOL = 1e-6
"""Duration of the grid problem alone against toppra's on the same grid and limits (the same LP)."""
TOPPRA_RTOL = 1e-3
"""The same with mobman's checks between grid points."""
LIMIT_RTOL = 1e-6
"""Efforts, speeds, friction usage of the retimed motion, recomputed, against their limits."""
AFFINE_TOL = 1e-9
"""a s'' + b s'^2 + c against torques() of the same states, relative to the largest effort."""

MECANUM = """robot = "mecanum.urdf"
base = "mecanum"
[time]
duration = 3.0
dt = 0.02
[platform]
type = "holonomic"
x = { type = "poly5", start = [0.0], goal = [0.4] }
y = { type = "poly5", start = [0.0], goal = [0.6] }
phi = { type = "poly5", start = [0.0], goal = [0.8] }
[joints.arm_2_joint]
type = "poly5"
start = [0.0]
goal = [-0.6]
[outputs]
figures = false
animation = false
"""


@pytest.fixture(scope="module")
def mecanum(tmp_path_factory):
    folder = tmp_path_factory.mktemp("mecanum")
    write(folder, bu.mecanum_urdf(bu.Base()), "mecanum.urdf")
    (folder / "mecanum.toml").write_text(MECANUM)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the roller angles are the default X arrangement's
        return load_scenario(folder / "mecanum.toml")


class MecanumPath(AbstractGeometricPath):
    """q(s) plus the four wheel angles, their rates from Lynch and Park's Eq. (13.10) in the X arrangement:
    r theta_dot_i = v_x -+ v_y -+ (l + w) omega (front-left -, -; front-right +, +; rear-left +, -; rear-right
    -, +), with (v_x, v_y) the body velocity of the wheels' centre."""

    SIGNS = {"wheel_front_left_joint": (-1, -1), "wheel_front_right_joint": (1, 1),
             "wheel_rear_left_joint": (1, -1), "wheel_rear_right_joint": (-1, 1)}  # fmt: skip

    def __init__(self, robot, path: GeometricPath, b: bu.Base) -> None:  # type: ignore[no-untyped-def]
        self.robot, self.path, self.b = robot, path, b
        self.n = 3 + len(robot.arm_joints)
        self.signs = np.array([self.SIGNS[w.joint] for w in robot.base.wheels], dtype=float)

    def _map(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """(N, 4) r theta_s of the wheels for platform poses q and rates v (N, 3)."""
        c, s = np.cos(q[:, 2]), np.sin(q[:, 2])
        vx, vy = c * v[:, 0] + s * v[:, 1], -s * v[:, 0] + c * v[:, 1]
        lw = self.b.wheelbase / 2 + self.b.track / 2
        return vx[:, None] + self.signs[:, 0] * vy[:, None] + self.signs[:, 1] * lw * v[:, 2:3]

    def __call__(self, s, order: int = 0):  # type: ignore[no-untyped-def]
        ss = np.atleast_1d(np.asarray(s, dtype=float))
        m = self.path.sample(ss)
        r = self.b.radius
        rate = self._map(m.q, m.q_dot) / r
        if order == 0:
            step = np.diff(ss)[:, None]
            angle = np.vstack([np.zeros((1, 4)), np.cumsum(0.5 * (rate[1:] + rate[:-1]) * step, 0)])
            out = np.hstack([m.q, angle])
        elif order == 1:
            out = np.hstack([m.q_dot, rate])
        else:  # d/ds of the body velocity: R^T q_ss + phi_s (v_y, -v_x)
            c, sn = np.cos(m.q[:, 2]), np.sin(m.q[:, 2])
            vx, vy = c * m.q_dot[:, 0] + sn * m.q_dot[:, 1], -sn * m.q_dot[:, 0] + c * m.q_dot[:, 1]
            ps = m.q_dot[:, 2]
            turned = np.stack([c * (ps * vy) - sn * (-ps * vx), sn * (ps * vy) + c * (-ps * vx), np.zeros_like(ps)], -1)
            out = np.hstack([m.q_ddot, (self._map(m.q, m.q_ddot[:, :3]) + self._map(m.q, turned)) / r])
        return out[0] if np.ndim(s) == 0 else out

    @property
    def dof(self) -> int:
        return self.n + 4

    @property
    def path_interval(self):  # type: ignore[no-untyped-def]
        return np.array([0.0, self.path.length])


def toppra_duration(robot, path: GeometricPath, b: bu.Base, s: np.ndarray) -> float:  # type: ignore[no-untyped-def]
    """toppra on the augmented path: speeds of the wheels and arm joints, efforts from Eq. (14) on the full model."""
    geo = MecanumPath(robot, path, b)
    limits = urdf_limits(robot)
    constraint = RollingWheelConstraint(robot.model, list(robot.wheels))
    actuation = JointActuation(robot.model, (*robot.base_actuators, *robot.driven_joints))
    n = geo.n
    order = [robot.base_joints.index(w.joint) for w in robot.base.wheels]

    def efforts(q, v, a):  # type: ignore[no-untyped-def]
        states = robot.full_state(q[None, :n], v[None, :n], a[None, :n], *(x[None, n:][:, order] for x in (q, v, a)))
        return (inverse_dynamics(robot.model, constraint, actuation, *states).tau @ robot.coupling_matrix())[0]

    m = len(limits.names)
    f = np.vstack([np.eye(m), -np.eye(m)])
    g = np.concatenate([limits.effort, limits.effort])
    dynamics = SecondOrderConstraint(efforts, lambda q: f, lambda q: g, geo.dof,
                                     discretization_scheme=DiscretizationType.Interpolation)  # fmt: skip
    vmax = np.full(geo.dof, 1e9)
    vmax[3:n] = limits.velocity[4:]
    vmax[n:] = limits.velocity[:4]
    speeds = JointVelocityConstraint(np.stack([-vmax, vmax], -1))
    algo = toppra.algorithm.TOPPRA([speeds, dynamics], geo, gridpoints=s, solver_wrapper="seidel")
    _, sd, _, _ = algo.compute_parameterization(0.0, 0.0, return_data=True)
    return float(np.sum(2.0 * np.diff(s) / (sd[:-1] + sd[1:])))


def test_a_mecanum_path_retimes_as_toppra_does(mecanum):
    robot, path = mecanum.robot, GeometricPath.of_scenario(mecanum)
    assert robot.base_kind == "mecanum"
    ours = retime(robot, path, grid=GRID)
    grid_only = retime(robot, path, grid=GRID, check_between=False)
    reference = toppra_duration(robot, path, bu.Base(), ours.s)
    assert grid_only.duration == pytest.approx(reference, rel=TOPPRA_GRID_RTOL)
    assert ours.duration == pytest.approx(reference, rel=TOPPRA_RTOL)
    assert ours.duration < 0.9 * path.length  # the motors allow faster than the scenario
    result = torques(robot, ours.motion)  # recomputed from the retimed motion alone
    limits = urdf_limits(robot)
    assert np.all(np.abs(result.tau) <= limits.effort * (1 + LIMIT_RTOL))
    motors = result.wheel_rate[:, [robot.base_joints.index(m) for m in robot.base_actuators]]
    speeds = np.hstack([motors, result.motion.q_dot[:, 3:]])
    assert np.all(np.abs(speeds) <= limits.velocity * (1 + LIMIT_RTOL))
    assert np.max(np.abs(result.tau) / limits.effort) > 0.99  # a motor binds


def test_the_efforts_are_affine_in_s_ddot_and_s_dot_squared_on_a_mecanum_base(mecanum):
    robot, path = mecanum.robot, GeometricPath.of_scenario(mecanum)
    rng = np.random.default_rng(4)
    s = np.sort(rng.uniform(0.1, path.length - 0.1, 10))
    co = path_coefficients(robot, path.sample(s))
    sd, sdd = rng.uniform(0.3, 2.0, 10), rng.uniform(-3.0, 3.0, 10)
    direct = torques(robot, retimed_motion(path, np.arange(10.0), s, sd, sdd))
    predicted = co.a * sdd[:, None] + co.b * sd[:, None] ** 2 + co.c
    scale = np.max(np.abs(direct.tau))
    np.testing.assert_allclose(predicted[:, :-1], direct.tau, atol=AFFINE_TOL * scale)
    np.testing.assert_allclose(predicted[:, -1], direct.lam, atol=AFFINE_TOL * np.max(np.abs(direct.lam)))
    assert co.lam is not None
    lam = co.lam[0] * sdd[:, None] + co.lam[1] * sd[:, None] ** 2 + co.lam[2]
    np.testing.assert_allclose(lam, direct.multipliers, atol=AFFINE_TOL * np.max(np.abs(direct.multipliers)))


def test_the_retimed_mecanum_motion_keeps_its_wheels_on_the_ground_recomputed(mecanum):
    """With mu = 0.05 friction, not the motors, binds: the retimed motion's own contact analysis (ten samples per
    grid interval, forces from its multipliers) keeps every wheel's usage <= 1 and the ZMP inside."""
    robot, path = mecanum.robot, GeometricPath.of_scenario(mecanum)
    mu = 0.05
    ours = retime(robot, path, grid=GRID, ground=GroundOptions(mu))
    free = retime(robot, path, grid=GRID)
    assert ours.duration > 1.05 * free.duration  # the ground binds
    t = np.linspace(0.0, ours.duration, 10 * GRID + 1)
    contact = analyse_contact(robot, torques(robot, retimed_motion(path, t, *ours.time_law(t))), mu)
    assert contact.max_friction_usage[0] <= 1 + LIMIT_RTOL
    assert contact.max_friction_usage[0] > 0.95
    assert contact.min_tip_margin[0] > 0


def test_a_casters_swivel_is_a_function_of_s_alone(tmp_path):
    """The swivels integrated in time along the retimed motion (torques()) equal those integrated in s along the
    path at the same s: d beta / dt = s' d beta / ds (Campion et al.'s caster row is homogeneous in v)."""
    b = bu.Base(caster_offset=0.03, arm=False)
    write(tmp_path, bu.offset_caster_urdf(b, powered=True), "casters.urdf")
    text = MECANUM.replace('robot = "mecanum.urdf"\nbase = "mecanum"', 'robot = "casters.urdf"')
    text = text[: text.index("[joints.arm_2_joint]")] + "[outputs]\nfigures = false\nanimation = false\n"
    (tmp_path / "casters.toml").write_text(text)
    scenario = load_scenario(tmp_path / "casters.toml")
    robot, path = scenario.robot, GeometricPath.of_scenario(scenario)
    assert robot.base_kind == "caster"
    ours = retime(robot, path, grid=GRID, ground=GroundOptions(0.8))
    t = np.linspace(0.0, ours.duration, 1201)  # dense: both integrations interpolate their samples
    law = ours.time_law(t)
    in_time = torques(robot, retimed_motion(path, t, *law)).wheel_angle
    in_s = base_kinematics(robot, path.sample(law[0])).angle
    swivels = [robot.base_joints.index(j) for j in robot.base.steering_joints]
    # the two differ by their interpolants' error, second order in the step (the law's s'' jumps at grid
    # points): 1.5e-4 rad on the 95 output samples, 1.4e-6 rad on these 1201
    np.testing.assert_allclose(in_time[:, swivels], in_s[:, swivels], atol=1e-5)
    assert np.ptp(in_s[:, swivels]) > 0.5  # they turn
    # the retimed motion's own swivels (at its 10 ms samples) are those of the dense integration in time: its
    # base angles are the path's at s(t); integrated on its own samples they were 1.5e-4 rad off
    dense = np.union1d(t, ours.motion.t)
    fine = torques(robot, retimed_motion(path, dense, *ours.time_law(dense))).wheel_angle
    written = ours.result.wheel_angle
    np.testing.assert_allclose(written[:, swivels], fine[np.searchsorted(dense, ours.motion.t)][:, swivels], atol=1e-5)


def test_a_retimed_steered_wheel_points_along_its_motion_at_rest_too(tmp_path):
    """At the retimed motion's first and last samples (rest) each steered wheel's axle, from Pinocchio's
    kinematics of the written angles, is across the direction its steering point leaves (or reaches) rest in:
    the path's velocity at P just inside its ends, the platform's rates with phi_s z x (P - F). They were held
    from the neighbouring samples: cosines 1.5e-4 to 3.9e-4 off; now 4e-5 at most (the dense grid's last step)."""
    scenario = load_scenario(EXAMPLES / "pr2_casters.toml")
    robot, path = scenario.robot, GeometricPath.of_scenario(scenario)
    res = retime(robot, path, grid=GRID, ground=None, dt=0.02).result  # the scenario's step, as mobman retime's
    worst = 0.0
    model = robot.model
    data = model.createData()
    for row, s in ((0, 1e-6 * path.length), (len(res.motion.t) - 1, (1 - 1e-6) * path.length)):
        at = path.sample(np.array([s, s + 1e-9]))
        q, zero = res.motion.q[row : row + 1], np.zeros((1, res.motion.q.shape[1]))
        angle, still = res.wheel_angle[row : row + 1], np.zeros((1, len(robot.base_joints)))
        full = robot.full_state(q, zero, zero, angle, still, still)[0][0]
        pin.forwardKinematics(model, data, full)
        pin.computeJointJacobians(model, data, full)
        for wheel in robot.base.wheels:
            spin = model.getJointId(wheel.joint)
            axle = pin.getJointJacobian(model, data, spin, pin.LOCAL_WORLD_ALIGNED)[3:5, model.joints[spin].idx_v]
            arm = data.oMi[model.getJointId(wheel.steering)].translation[:2] - q[0, :2]
            v_p = at.q_dot[0, :2] + at.q_dot[0, 2] * np.array([-arm[1], arm[0]])
            worst = max(worst, abs(axle @ v_p) / (np.linalg.norm(axle) * np.linalg.norm(v_p)))
    assert worst < 1e-4


def test_skid_steer_is_refused_before_any_work(tmp_path, capsys):
    write(tmp_path, bu.skid_steer_urdf(bu.Base(arm=False)), "skid.urdf")
    text = MECANUM.replace('robot = "mecanum.urdf"\nbase = "mecanum"', 'robot = "skid.urdf"\nbase = "skid_steer"')
    text = text[: text.index("[platform]")] + (
        '[platform]\ntype = "polynomial"\nx = [0.0, 0.1]\ny = [0.0]\nphi = [0.0, 0.0, 0.05]\n'
        "[outputs]\nfigures = false\n"
    )
    (tmp_path / "skid.toml").write_text(text)
    assert main(["retime", str(tmp_path / "skid.toml"), "--out", str(tmp_path / "out")]) != 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "does not support skid_steer bases" in err[0] and "not affine" in err[0]
    assert not (tmp_path / "out").exists()
    with pytest.raises(RetimeError, match="not affine"):
        run_retime(load_scenario(tmp_path / "skid.toml"))


def test_least_peak_redundancy_is_refused(mecanum, tmp_path):
    """The least-peak torques are a linear programme per state, not affine in (s'', s'^2)."""
    robot = load_robot(mecanum.robot.source, base="mecanum", redundancy="minimum_peak")
    with pytest.raises(RetimeError, match="minimum_peak"):
        retime(robot, GeometricPath.of_scenario(mecanum), grid=GRID)


MPO_LIKE = """robot = "steered.urdf"
[time]
duration = 4.0
dt = 0.02
[platform]
type = "holonomic"
x = { type = "soft_motion", start = 0.0, goal = 0.3, jmax = 1.0, amax = 0.3, vmax = 0.25 }
y = { type = "soft_motion", start = 0.0, goal = 0.5, jmax = 1.0, amax = 0.3, vmax = 0.3 }
phi = { type = "poly5", start = [0.0], goal = [0.6] }
[outputs]
figures = false
animation = false
"""


def test_the_tightening_between_grid_points_converges_where_a_row_peaks_between_them(tmp_path):
    """Four powered wheel pairs in MPO-700's layout (0.48 m by 0.36 m, wheels 0.045 m beside their axes, as PR2's)
    slide sideways while turning, mu = 0.6, grid 380: a friction row near the start peaks between two grid
    points, its excess halving with each solve, and a speed elsewhere peaks where its ends had slack. The
    tightening took all 16 solves (on MPO-700's own description at grid 200 it ended still broken, and retime
    refused its own law); it now follows each row's ends and its observed gain: 7. The retimed motion's own
    contact analysis (torques and ground forces recomputed at 10 samples per interval) keeps every wheel's
    friction usage within mu."""
    from mobman.retime.optimal import ROUNDS

    b = bu.Base(wheelbase=0.48, track=0.36, radius=0.09, wheel_width=0.04, wheel_mass=1.0, caster_mass=2.0,
                wheel_offset_y=0.045)  # fmt: skip
    write(tmp_path, bu.caster_pr2_urdf(b), "steered.urdf")
    (tmp_path / "mpo.toml").write_text(MPO_LIKE)
    scenario = load_scenario(tmp_path / "mpo.toml")
    robot, path = scenario.robot, GeometricPath.of_scenario(scenario)
    assert robot.base_kind == "caster"  # PR2's kind: wheel pairs beside their powered rotation axes
    ours = retime(robot, path, grid=380, ground=GroundOptions(0.6))
    assert ours.violations == () and ours.rounds <= ROUNDS // 2, ours.rounds
    t = np.linspace(0.0, ours.duration, 10 * 380 + 1)
    contact = analyse_contact(robot, torques(robot, retimed_motion(path, t, *ours.time_law(t))), 0.6)
    assert contact.max_friction_usage[0] <= 1 + LIMIT_RTOL
