"""Arm joints as URDFs give them: continuous joints, <mimic> and scenario couplings, joint damping and friction,
missing limits, held joints inside their limits.

The robot is tests/data/joints_arm.urdf (written for these tests). Physics is checked against closed forms
(the followers' virtual work, a telescoping mast under gravity, the friction laws), an equivalent robot built
another way (a continuous joint as a wide revolute one, a follower as its own actuator), the power balance
with the dissipated power, and a forward simulation of the computed efforts.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from mobman import RobotError, load_robot, sample_motion
from mobman.analysis.limits import check_limits
from mobman.dynamics.inverse import torques
from mobman.files.results import read_result
from mobman.files.scenario import load_scenario
from mobman.motion import JointMotions, time_grid
from mobman.report.summary import scenario_summary
from mobman.robot.pinocchio_model import V_EPS
from mobman.simulation.forward import SimulationOptions, simulate
from mobman.trajectories import PolynomialPlatform, Unicycle, poly5
from tests.support.cli_run import run
from tests.support.dissipation import dissipated_power

URDF = Path(__file__).parents[1] / "data" / "joints_arm.urdf"
L_G = 0.2  # [m] F ahead of the axle
R, B = 0.1, 0.5  # [m] wheel radius and track of joints_arm.urdf
G = 9.81  # [m/s^2] Pinocchio's gravity
AGREE_TOL = 1e-9  # [N m or N] two ways to the same efforts
POWER_RTOL = 1e-6  # of the peak power: central differences of the energy with h = 1e-5 s
SIM_TOL = 2e-6  # [m or rad] forward simulation back to the planned motion (rtol 1e-10, splined efforts)
GOALS = {"mast_1_joint": 0.3, "mast_2_joint": 0.1, "pan_joint": 0.8, "lift_joint": -0.4, "roll_joint": 8.0,
         "wrist_joint": 0.5, "finger_l_joint": 0.035}  # fmt: skip
STARTS = {"finger_l_joint": 0.012}


@pytest.fixture(scope="module")
def arm():
    return load_robot(URDF, reference_offset=L_G)


@pytest.fixture(scope="module")
def arm_no_friction():
    return load_robot(URDF, reference_offset=L_G, joint_friction=False)


def _variant(tmp_path: Path, *changes: tuple[str, str]) -> Path:
    text = URDF.read_text()
    for old, new in changes:
        assert old in text
        text = text.replace(old, new)
    path = tmp_path / "variant.urdf"
    path.write_text(text)
    return path


def _motion(robot, duration=2.0, dt=0.01, t=None, goals=GOALS, extra=None):
    """A turning platform and every arm joint on a quintic from STARTS (else 0) to ``goals`` (else stays)."""
    names = robot.arm_joints
    start = np.array([STARTS.get(n, 0.0) for n in names])
    goal = np.array([goals.get(n, STARTS.get(n, 0.0)) for n in names])
    z = np.zeros(len(names))
    joints = poly5(0.0, duration, (start, z, z), (goal, z, z))
    if extra is not None:
        joints = JointMotions([joints, *extra])
    platform = Unicycle([0.0, 0.3, -0.1], [0.0, 0.4, -0.15], robot.reference_offset, (0.0, duration))
    return sample_motion(platform, joints, time_grid(duration, dt) if t is None else t, check=t is None)


def _wheel_rates(motion):
    """Closed form: rate = (u -+ (b/2) omega) / r, u the axle's forward speed, left wheel on the +y side."""
    phi = motion.q[:, 2]
    u = motion.q_dot[:, 0] * np.cos(phi) + motion.q_dot[:, 1] * np.sin(phi)
    omega = motion.q_dot[:, 2]
    return np.column_stack([(u - B / 2 * omega) / R, (u + B / 2 * omega) / R])


def test_continuous_and_mimic_joints_load(arm):
    """Continuous arm joints are actuators without position limits; the <mimic> finger follows, not an actuator."""
    assert arm.joint_kind("roll_joint") == "continuous"
    assert "roll_joint" in arm.actuators
    lim = arm.actuator_limits("roll_joint")
    assert (lim.lower, lim.upper, lim.velocity, lim.effort) == (-np.inf, np.inf, 4.0, 20.0)
    assert arm.joint_kind("finger_r_joint") == "follower"
    assert "finger_r_joint" not in arm.actuators
    (c,) = arm.couplings
    assert (c.follower, c.leader, c.multiplier, c.offset, c.source) == (
        "finger_r_joint", "finger_l_joint", -1.0, 0.0, "URDF <mimic>")  # fmt: skip
    # the follower's limits bound the leader's: q_r = -q_l in [-0.03, 0] gives q_l <= 0.03; |v_r| <= 0.05
    finger = arm.actuator_limits("finger_l_joint")
    assert (finger.lower, finger.upper, finger.velocity, finger.effort) == (0.01, 0.03, 0.05, 20.0)


@pytest.mark.parametrize("formulation", ["a", "b"])
def test_continuous_joint_is_a_revolute_joint_without_limits(arm, tmp_path, formulation):
    """Turning the roll joint 8 rad (more than a turn) through (cos, sin) gives what a wide revolute joint gives."""
    wide = load_robot(_variant(tmp_path, ('name="roll_joint" type="continuous"', 'name="roll_joint" type="revolute"'),
                               ('<limit effort="20" velocity="4"/>', '<limit lower="-100" upper="100" effort="20" '
                                'velocity="4"/>')), reference_offset=L_G)  # fmt: skip
    assert arm.reduced_model.nq == wide.reduced_model.nq + 1  # the continuous joint stores (cos, sin)
    assert wide.joint_kind("roll_joint") == "revolute"
    m = _motion(arm)
    a, b = torques(arm, m, formulation), torques(wide, m, formulation)
    np.testing.assert_allclose(a.tau, b.tau, atol=AGREE_TOL, rtol=0)
    np.testing.assert_allclose(a.end_effector, b.end_effector, atol=1e-12, rtol=0)
    assert np.max(m.q[:, 3 + arm.arm_joints.index("roll_joint")]) == pytest.approx(8.0)
    check = check_limits(a)[arm.actuators.index("roll_joint")]
    assert (check.lower_limit, check.upper_limit) == (-np.inf, np.inf)  # no position limit, whatever the angle


def test_follower_effort_is_carried_by_its_leader(arm_no_friction, tmp_path):
    """tau_leader = tau_l + m tau_f (virtual work): the follower as its own actuator, driven to q_f = -q_l."""
    free = load_robot(_variant(tmp_path, ('<mimic joint="finger_l_joint" multiplier="-1" offset="0"/>', "")),
                      reference_offset=L_G, joint_friction=False)  # fmt: skip
    assert "finger_r_joint" in free.actuators
    coupled = _motion(arm_no_friction)
    k = arm_no_friction.arm_joints.index("finger_l_joint")
    arm_free = {n: i for i, n in enumerate(free.arm_joints)}
    q = np.zeros((len(coupled.t), 3 + len(free.arm_joints)))
    v, acc = np.zeros_like(q), np.zeros_like(q)
    for x, y in ((q, coupled.q), (v, coupled.q_dot), (acc, coupled.q_ddot)):
        x[:, :3] = y[:, :3]
        for i, name in enumerate(arm_no_friction.arm_joints):
            x[:, 3 + arm_free[name]] = y[:, 3 + i]
        x[:, 3 + arm_free["finger_r_joint"]] = -y[:, 3 + k]
    mirrored = type(coupled)(coupled.t, q, v, acc, np.zeros((len(coupled.t), len(free.arm_joints))))
    for formulation in ("a", "b"):
        one = torques(arm_no_friction, coupled, formulation)
        two = torques(free, mirrored, formulation)
        leader = one.tau[:, arm_no_friction.actuators.index("finger_l_joint")]
        tau_l, tau_r = (two.tau[:, free.actuators.index(n)] for n in ("finger_l_joint", "finger_r_joint"))
        expected = tau_l + (-1.0) * tau_r
        np.testing.assert_allclose(leader, expected, atol=AGREE_TOL, rtol=0)
        for name in arm_no_friction.actuators:
            if name != "finger_l_joint":
                np.testing.assert_allclose(one.tau[:, arm_no_friction.actuators.index(name)],
                                           two.tau[:, free.actuators.index(name)], atol=AGREE_TOL, rtol=0)


def test_gripper_closed_form(arm_no_friction):
    """Platform at rest, arm level: the fingers slide along world y, so tau = (m_l + (-1)^2 m_r) a = 0.25 a."""
    robot = arm_no_friction
    names = robot.arm_joints
    k = names.index("finger_l_joint")
    start, goal, z = np.zeros(len(names)), np.zeros(len(names)), np.zeros(len(names))
    start[k], goal[k] = 0.012, 0.03
    t = time_grid(1.0, 0.01)
    m = sample_motion(PolynomialPlatform([0.0], [0.0], [0.0]), poly5(0.0, 1.0, (start, z, z),
                      (goal, z, z)), t)  # fmt: skip
    res = torques(robot, m)
    np.testing.assert_allclose(res.tau[:, robot.actuators.index("finger_l_joint")], 0.25 * m.q_ddot[:, 3 + k],
                               atol=1e-12, rtol=0)  # fmt: skip


def _scenario(tmp_path: Path, extra: str, joints: str) -> Path:
    path = tmp_path / "scenario.toml"
    path.write_text(f'robot = "{URDF}"\nreference_offset = {L_G}\n{extra}\n[time]\nduration = 2.0\ndt = 0.01\n'
                    f'[platform]\ntype = "polynomial"\nx = [0.0]\ny = [0.0]\nphi = [0.0]\n{joints}\n'
                    "[outputs]\nfigures = false\nanimation = false\n")  # fmt: skip
    return path


MAST = '[joints.mast_1_joint]\ntype = "poly5"\nstart = [0.0, 0.0, 0.0]\ngoal = [0.3, 0.0, 0.0]\n'
COUPLED = '[couplings]\nmast_2_joint = { leader = "mast_1_joint", multiplier = 1.0, offset = 0.05 }\n'


def test_scenario_couples_a_telescoping_mast(tmp_path):
    """Stage 2 rides stage 1 and extends as much: F_2 = m_2 (g + 2a), F_1 = m_1 (g + a) + F_2, tau = F_1 + F_2."""
    scenario = load_scenario(_scenario(tmp_path, COUPLED, MAST))
    robot = scenario.robot
    assert "mast_2_joint" not in robot.actuators and robot.joint_kind("mast_2_joint") == "follower"
    m = scenario.motion()
    res = torques(robot, m)
    a = m.q_ddot[:, 3 + robot.arm_joints.index("mast_1_joint")]
    f2 = 2.0 * (G + 2 * a)
    f1 = 3.0 * (G + a) + f2
    np.testing.assert_allclose(res.tau[:, robot.actuators.index("mast_1_joint")], f1 + f2, atol=1e-9, rtol=0)
    # the follower holds mast_2 = mast_1 + 0.05: its configuration carries the offset
    q = robot.reduced_configurations(m.q)
    jm = robot.reduced_model.joints[robot.reduced_model.getJointId("mast_2_joint")]
    np.testing.assert_allclose(q[:, jm.idx_q], m.q[:, 3 + robot.arm_joints.index("mast_1_joint")] + 0.05, atol=0)


def test_scenario_coupling_through_the_command_line(capsys, tmp_path):
    """torques writes no column for the follower; the sidecar reloads the coupling; view and simulate run."""
    out = tmp_path / "out"
    done = run(capsys, "torques", str(_scenario(tmp_path, COUPLED, MAST)), "--out", str(out))
    assert done.returncode == 0, done.stderr
    header = (out / "result.csv").read_text().splitlines()[0].split(",")
    assert "tau_mast_1_joint" in header and not any("mast_2" in h for h in header)
    assert "mast_2_joint follows mast_1_joint (couplings)" in done.stdout
    doc = json.loads((out / "result.json").read_text())
    assert doc["robot"]["options"]["couplings"] == [["mast_2_joint", "mast_1_joint", 1.0, 0.05]]
    assert read_result(out / "result.csv").robot.couplings == load_scenario(tmp_path / "scenario.toml").robot.couplings
    assert run(capsys, "view", str(out / "result.csv"), "--out", str(tmp_path / "v.html")).returncode == 0
    sim = run(capsys, "simulate", str(out / "result.csv"), "--out", str(tmp_path / "sim"))
    assert sim.returncode == 0, sim.stderr


@pytest.mark.parametrize("text, message", [
    ('[couplings]\nmast_2_joint = { leader = "mast_9_joint" }\n', "coupling leader 'mast_9_joint' is not a moving"),
    ('[couplings]\nmast_2_joint = { leader = "wheel_l_joint" }\n', "only an arm actuator can lead"),
    ('[couplings]\nmast_2_joint = { leader = "mast_1_joint", gain = 2 }\n', "unknown key couplings.mast_2_joint."),
    ("joint_friction = 1\n", "joint_friction must be true or false"),
])  # fmt: skip
def test_bad_couplings_are_refused(capsys, tmp_path, text, message):
    done = run(capsys, "torques", str(_scenario(tmp_path, text, MAST)), "--out", str(tmp_path / "out"))
    assert done.returncode == 2
    assert done.stderr.startswith("mobman: error: ") and message in done.stderr, done.stderr
    assert not (tmp_path / "out").exists()


def test_a_follower_is_not_moved_by_the_scenario(tmp_path):
    path = _scenario(tmp_path, "", '[joints.finger_r_joint]\ntype = "hold"\nvalue = 0.0\n')
    with pytest.raises(Exception, match="it follows 'finger_l_joint'"):
        load_scenario(path)


@pytest.mark.parametrize("formulation", ["a", "b"])
def test_joint_friction_closed_form(arm, arm_no_friction, formulation):
    """With minus without: each joint adds d v + f tanh(v / V_EPS); a follower's, times its multiplier, its leader."""
    m = _motion(arm)
    on, off = torques(arm, m, formulation), torques(arm_no_friction, m, formulation)
    diff = on.tau - off.tau
    rates = _wheel_rates(m)
    np.testing.assert_allclose(diff[:, 0], 0.3 * rates[:, 0] + 0.8 * np.tanh(rates[:, 0] / V_EPS), atol=1e-9, rtol=0)
    np.testing.assert_allclose(diff[:, 1], 0.0, atol=1e-9)
    roll = m.q_dot[:, 3 + arm.arm_joints.index("roll_joint")]
    np.testing.assert_allclose(diff[:, arm.actuators.index("roll_joint")],
                               0.2 * roll + 0.1 * np.tanh(roll / V_EPS), atol=1e-9, rtol=0)  # fmt: skip
    finger = m.q_dot[:, 3 + arm.arm_joints.index("finger_l_joint")]
    np.testing.assert_allclose(diff[:, arm.actuators.index("finger_l_joint")],
                               -1.0 * 0.5 * np.tanh(-finger / V_EPS), atol=1e-9, rtol=0)  # fmt: skip
    others = [k for k, n in enumerate(arm.actuators) if n not in ("wheel_l_joint", "roll_joint", "finger_l_joint")]
    np.testing.assert_allclose(diff[:, others], 0.0, atol=1e-9)
    np.testing.assert_allclose(on.lam, off.lam, atol=1e-9, rtol=0)  # friction along the joints: no ground force
    assert np.max(np.abs(diff[:, 0])) > 0.5  # the friction is really there


def test_power_balance_with_dissipation(arm):
    """sum tau v = d/dt (kinetic + potential) + sum_j (d_j v_j^2 + f_j v_j tanh(v_j / V_EPS)), follower included."""
    t = np.linspace(0.1, 1.9, 37)
    h = 1e-5

    def energy(times):
        m = _motion(arm, t=times)
        r = torques(arm, m)
        q, v, _ = arm.full_state(m.q, m.q_dot, m.q_ddot, r.wheel_angle, r.wheel_rate, r.wheel_acc)
        data = arm.model.createData()
        return np.array([pin.computeKineticEnergy(arm.model, data, a, b) + pin.computePotentialEnergy(arm.model,
                         data, a) for a, b in zip(q, v)])  # fmt: skip

    m = _motion(arm, t=t)
    res = torques(arm, m)
    rates = np.hstack([_wheel_rates(m), m.q_dot[:, 3:]])
    power = np.sum(res.tau * rates, axis=1)
    finger = m.q_dot[:, 3 + arm.arm_joints.index("finger_l_joint")]
    lost = dissipated_power(arm, arm.actuators, rates) + dissipated_power(arm, ["finger_r_joint"], -finger[:, None])
    d_energy = (energy(t + h) - energy(t - h)) / (2 * h)
    assert np.max(lost) > 0.05 * np.max(np.abs(power))
    np.testing.assert_allclose(power, d_energy + lost, atol=POWER_RTOL * np.max(np.abs(power)))


def test_forward_simulation_follows_the_motion(arm):
    """The efforts (friction, follower, the roll joint turning 4 rad) simulated from the first state give the motion.

    The efforts enter as a cubic spline through samples 0.5 ms apart (about 3e-7 rad of the error).
    """
    from scipy.interpolate import CubicSpline

    m = _motion(arm, duration=1.0, dt=5e-4, goals={**GOALS, "roll_joint": 4.0})
    res = torques(arm, m)
    nu0 = np.concatenate([res.wheel_rate[0], m.q_dot[0, 3:]])
    every = 200  # compare every 0.1 s
    sim = simulate(arm, CubicSpline(m.t, res.tau), m.t[::every], m.q[0], nu0, options=SimulationOptions(progress=False))
    np.testing.assert_allclose(sim.q, m.q[::every], atol=SIM_TOL, rtol=0)
    assert sim.q[-1, 3 + arm.arm_joints.index("roll_joint")] == pytest.approx(4.0, abs=SIM_TOL)
    assert np.max(sim.residual) < 1e-9


def test_unnamed_joints_hold_inside_their_limits_and_are_listed(tmp_path):
    """finger_l_joint's limits [0.01, 0.03] exclude 0: it holds 0.01, within its limits, and the summary says so."""
    scenario = load_scenario(_scenario(tmp_path, "", MAST))
    held = dict(scenario.held)
    assert held["finger_l_joint"] == 0.01 and held["roll_joint"] == 0.0 and "mast_1_joint" not in held
    result = torques(scenario.robot, scenario.motion())
    assert not any(c.exceeded for c in check_limits(result))
    text = scenario_summary(scenario, result, scenario.warnings).text
    assert re.search(r"hold still at: .*finger_l_joint 0\.01", text)


def test_actuators_without_limits_are_named(capsys, tmp_path):
    """The wheels have no effort or velocity limits: one warning names them, in the summary and on stderr."""
    done = run(capsys, "torques", str(_scenario(tmp_path, "", MAST)), "--out", str(tmp_path / "out"))
    assert done.returncode == 0
    line = "no effort limit: wheel_l_joint, wheel_r_joint; no velocity limit: wheel_l_joint, wheel_r_joint"
    assert line in done.stdout and line in done.stderr
    assert "joint friction from the URDF's <dynamics> is in the efforts" in done.stdout
    assert "wheel_l_joint 0.3" in done.stdout and "wheel_l_joint 0.8" in done.stdout


def test_joint_friction_can_be_turned_off(tmp_path):
    scenario = load_scenario(_scenario(tmp_path, "joint_friction = false\n", MAST))
    assert not scenario.robot.joint_friction
    damping, friction = scenario.robot.dissipation()
    assert not damping.any() and not friction.any()
    result = torques(scenario.robot, scenario.motion())
    assert "turned off" in scenario_summary(scenario, result, ()).text


def test_a_mimic_of_a_wheel_is_refused(tmp_path):
    path = _variant(tmp_path, ('<mimic joint="finger_l_joint" multiplier="-1" offset="0"/>',
                               '<mimic joint="wheel_l_joint" multiplier="1"/>'))  # fmt: skip
    with pytest.raises(RobotError, match="only an arm actuator can lead"):
        load_robot(path, reference_offset=L_G)


def test_retime_coefficients_carry_the_couplings_and_the_continuous_joint(arm_no_friction):
    """tau = a s'' + b s'^2 + c of the path, at the time law s = k t, is torques() of the motion q(k t)."""
    from mobman.motion import Motion
    from mobman.retime.path import path_coefficients

    robot, k = arm_no_friction, 1.7
    path = _motion(robot, t=np.linspace(0.0, 2.0, 41))  # its time is s
    co = path_coefficients(robot, path)
    timed = Motion(path.t / k, path.q, k * path.q_dot, k * k * path.q_ddot, k**3 * path.joint_jerk)
    res = torques(robot, timed)
    np.testing.assert_allclose(co.b[:, :-1] * k * k + co.c[:, :-1], res.tau, atol=AGREE_TOL, rtol=0)
    np.testing.assert_allclose(co.w * k, np.hstack([res.wheel_rate, timed.q_dot[:, 3:]]), atol=1e-12, rtol=0)
