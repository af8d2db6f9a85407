"""Retiming: against toppra, closed forms and the inverse dynamics of the retimed motion itself."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from scipy.interpolate import BarycentricInterpolator

from benchmarks.toppra_reference import toppra_fixed_base, toppra_retime
from mobman import SimulationOptions, load_scenario, simulate
from mobman.cli import main
from mobman.dynamics.inverse import torques, wheel_solution
from mobman.retime import GeometricPath, RetimeError, path_coefficients, retime, solve_reachability, urdf_limits
from mobman.retime.optimal import AT_LIMIT, retimed_motion
from mobman.retime.report import run_retime, summary_text
from mobman.retime.scaling import scale_uniformly, scaled_motion
from mobman.robot.kinematics import wheel_accelerations, wheel_rates
from tests.support.arm_on_cart import ARM_SCENARIO, ARM_URDF
from tests.support.dissipation import dissipated_power

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
TOPPRA_RTOL = 5e-3
"""Duration against toppra's on the same path, limits and grid (the issue's 0.5 %)."""
GRID_RTOL = 1e-6
"""Duration of the grid problem alone (no checks between grid points) against toppra's: the same LP."""
LIMIT_RTOL = 1e-6
"""Efforts and speeds of the retimed motion within their limits x (1 + LIMIT_RTOL) at every dense sample."""
SLIP_TOL = 1e-12
"""No-slip residual of the retimed motion [m/s]."""
COEFF_TOL = 1e-9
"""a s'' + b s'^2 + c against the inverse dynamics of the same state [N m, relative to the largest effort]."""
FD_TOL = 1e-7
"""Central difference of the scaled positions against the scaled velocity [m/s, rad/s]."""
POWER_RTOL = 1e-6
"""Actuator power against the finite-difference rate of energy, relative to the peak power."""
REPLAY_TOL = 1e-9
"""Forward simulation of the retimed torques against the retimed motion at every grid time [m, rad, /s]."""
CLOSED_FORM_RTOL = 1e-12
"""Grid time law of a double integrator against its closed form."""


@pytest.fixture(scope="module")
def paper():
    return load_scenario(EXAMPLES / "paper.toml")


@pytest.fixture(scope="module")
def tiago():
    return load_scenario(EXAMPLES / "tiago_arc.toml")


@pytest.fixture(scope="module")
def arm(tmp_path_factory):
    folder = tmp_path_factory.mktemp("arm")
    (folder / "arm.urdf").write_text(ARM_URDF, encoding="utf-8")
    (folder / "arm.toml").write_text(ARM_SCENARIO, encoding="utf-8")
    return load_scenario(folder / "arm.toml")


@pytest.fixture(scope="module")
def paper_retimed(paper):
    return retime(paper.robot, GeometricPath.of_scenario(paper), grid=150)


@pytest.fixture(scope="module")
def tiago_retimed(tiago):
    return retime(tiago.robot, GeometricPath.of_scenario(tiago), grid=120)


def test_double_integrator_matches_closed_form():
    """Unit mass on a line, |force| <= A, |speed| <= V, rest to rest over L: L / V + V / A (or 2 sqrt(L / A))."""
    n, length, accel = 401, 2.0, 2.5  # the switches (s = 0.2, 1.0, 1.8) fall on grid points
    s = np.linspace(0.0, length, n)
    ones, zeros = np.ones((n, 1)), np.zeros((n, 1))
    bounds = np.full((n - 1, 1), accel)
    for vmax, expected in ((np.inf, 2 * np.sqrt(length / accel)), (1.0, length / 1.0 + 1.0 / accel)):
        sol = solve_reachability(np.diff(s), ones, zeros, zeros, -bounds, bounds, np.full(n, vmax**2), 0.0, 0.0)
        sd = np.sqrt(sol.x)
        duration = np.sum(2 * np.diff(s) / (sd[:-1] + sd[1:]))
        assert duration == pytest.approx(expected, rel=CLOSED_FORM_RTOL)


@pytest.mark.parametrize("which", ["paper", "tiago"])
def test_efforts_are_affine_in_s_ddot_and_quadratic_in_s_dot(which, paper, tiago, rng):
    """a u + b x + c equals the inverse dynamics of q(s) at q_s s', q_s s'' + q_ss s'^2 (formulations (a), (b))."""
    scenario = {"paper": paper, "tiago": tiago}[which]
    robot, path = scenario.robot, GeometricPath.of_scenario(scenario)
    s = np.sort(rng.uniform(0.05, path.length - 0.05, 12))
    co = path_coefficients(robot, path.sample(s))
    sd, sdd = rng.uniform(0.3, 2.0, 12), rng.uniform(-3.0, 3.0, 12)
    motion = retimed_motion(path, np.arange(12.0), s, sd, sdd)
    predicted = co.a * sdd[:, None] + co.b * sd[:, None] ** 2 + co.c
    if which == "paper":  # formulation (a): the whole torques() door, lambda included
        direct = torques(robot, motion)
        tau, lam = direct.tau, direct.lam
        np.testing.assert_allclose(predicted[:, -1], lam, atol=COEFF_TOL * np.max(np.abs(lam)))
    else:  # formulation (b), with the wheel angles of the coefficients (they enter the full model's q)
        r, b = robot.wheels[0].radius, robot.track
        rate = wheel_rates(motion.q[:, 2], motion.q_dot[:, :3], r=r, b=b)
        acc = wheel_accelerations(motion.q[:, 2], motion.q_dot[:, :3], motion.q_ddot[:, :3], r=r, b=b)
        tau = wheel_solution(robot, motion, (rate, acc, co.wheel_angle)).tau
    np.testing.assert_allclose(predicted[:, :-1], tau, atol=COEFF_TOL * np.max(np.abs(tau)))


def test_paper_robot_matches_toppra(paper):
    robot, path = paper.robot, GeometricPath.of_scenario(paper)
    ours = retime(robot, path, grid=150)
    reference, _ = toppra_retime(robot, path, ours.s)
    grid_only = retime(robot, path, grid=150, check_between=False)
    assert ours.duration == pytest.approx(reference, rel=TOPPRA_RTOL)
    assert grid_only.duration == pytest.approx(reference, rel=GRID_RTOL)
    assert ours.duration >= grid_only.duration


def test_paper_robot_with_lateral_bound_and_margin_matches_toppra(paper):
    robot, path = paper.robot, GeometricPath.of_scenario(paper)
    ours = retime(robot, path, grid=100, margin=0.8, lateral_force=40.0, check_between=False)
    reference, _ = toppra_retime(robot, path, ours.s, margin=0.8, lateral_force=40.0)
    assert ours.duration == pytest.approx(reference, rel=GRID_RTOL)
    assert np.max(np.abs(retime(robot, path, grid=100, margin=0.8, lateral_force=40.0).result.lam)) <= 40.0


def test_fixed_base_arm_matches_toppra_on_rnea(arm):
    """The platform held still: the arm's torques are those of the fixed-base arm (toppra on pin.rnea)."""
    robot, path = arm.robot, GeometricPath.of_scenario(arm)
    fixed = pin.buildModelFromXML(ARM_URDF)
    fixed = pin.buildReducedModel(fixed, [fixed.getJointId(w.joint) for w in robot.wheels], pin.neutral(fixed))
    limits = urdf_limits(robot)
    ours = retime(robot, path, grid=120, allow_unlimited=True)  # the platform stands still: its wheels need none
    reference = toppra_fixed_base(fixed, path, limits.effort[2:], limits.velocity[2:], ours.s)
    assert ours.duration == pytest.approx(reference, rel=TOPPRA_RTOL)
    grid_only = retime(robot, path, grid=120, check_between=False, allow_unlimited=True)
    assert grid_only.duration == pytest.approx(reference, rel=GRID_RTOL)
    assert {g.name for g in ours.segments} & {"joint_1", "joint_2", "joint_3"}


def _dense(robot, path, retimed, samples: int):
    t = np.linspace(0.0, retimed.duration, samples)
    motion = retimed_motion(path, t, *retimed.time_law(t))
    return torques(robot, motion)


@pytest.mark.parametrize("which", ["paper", "tiago"])
def test_retimed_motion_keeps_its_limits_between_grid_points(which, paper, tiago, paper_retimed, tiago_retimed):
    scenario, retimed = {"paper": (paper, paper_retimed), "tiago": (tiago, tiago_retimed)}[which]
    robot, path = scenario.robot, GeometricPath.of_scenario(scenario)
    res = _dense(robot, path, retimed, 6001)
    limits = urdf_limits(robot)
    speeds = np.hstack([res.wheel_rate, res.motion.q_dot[:, 3:]])
    assert np.all(np.abs(res.tau) <= limits.effort * (1 + LIMIT_RTOL))
    assert np.all(np.abs(speeds) <= limits.velocity * (1 + LIMIT_RTOL))
    assert np.max(np.abs(res.residual)) < SLIP_TOL
    assert np.max(np.abs(retimed.result.residual)) < SLIP_TOL
    assert retimed.motion.t[0] == 0.0 and retimed.motion.t[-1] == pytest.approx(retimed.duration, rel=1e-15)
    assert retimed.duration < retimed.path_duration


@pytest.mark.parametrize("which", ["paper", "tiago"])
def test_time_law_is_bang_bang(which, paper, tiago, paper_retimed, tiago_retimed):
    """On every interval an actuator is at its limit (dense samples), but for single switching intervals."""
    scenario, retimed = {"paper": (paper, paper_retimed), "tiago": (tiago, tiago_retimed)}[which]
    robot, path = scenario.robot, GeometricPath.of_scenario(scenario)
    limits = urdf_limits(robot)
    per = 9
    t = np.concatenate([np.linspace(a, b, per) for a, b in zip(retimed.t[:-1], retimed.t[1:])])
    sdd = np.repeat(retimed.s_ddot, per)  # each interval's own s'' at both of its ends
    s, sd, _ = retimed.time_law(t)
    # Interval ends appear twice (each with its own interval's s''): times nudged by 1e-12 s to increase strictly.
    t_increasing = t + 1e-12 * np.arange(len(t))
    res = torques(robot, retimed_motion(path, t_increasing, np.minimum(s, path.length), sd, sdd))
    speeds = np.hstack([res.wheel_rate, res.motion.q_dot[:, 3:]])
    ratio = np.hstack([np.abs(res.tau) / limits.effort, np.abs(speeds) / limits.velocity])
    usage = np.max(ratio.reshape(len(retimed.s_ddot), per, -1), axis=(1, 2))
    free = np.flatnonzero(usage < 1 - 10 * AT_LIMIT)
    assert np.all(np.diff(free) > 1), "two intervals in a row below every limit"
    assert np.sum(np.diff(retimed.t)[free]) < 0.05 * retimed.duration


def test_forward_simulation_of_the_torques_replays_the_retimed_motion(paper):
    """The retimed torques, integrated through the constrained forward dynamics, give the retimed motion back.

    Interval by interval (the torques jump where s'' does): on each, the exact torques at 9 Chebyshev-Lobatto
    times, interpolated by their polynomial, drive mobman.simulate from the previous interval's end state.
    """
    robot, path = paper.robot, GeometricPath.of_scenario(paper)
    r = retime(robot, path, grid=40)
    k = 9
    nodes = 0.5 - 0.5 * np.cos(np.pi * np.arange(k) / (k - 1))
    times = r.t[:-1, None] + np.diff(r.t)[:, None] * nodes
    s, sd, _ = (x.reshape(-1, k) for x in r.time_law(times.ravel()))
    s[:, 0], s[:, -1] = r.s[:-1], r.s[1:]
    sd[:, 0], sd[:, -1] = np.sqrt(r.s_dot_squared[:-1]), np.sqrt(r.s_dot_squared[1:])
    sdd = np.repeat(r.s_ddot, k)  # each interval's own s'' at both of its ends
    res = torques(robot, retimed_motion(path, np.arange(s.size, dtype=float), s.ravel(), sd.ravel(), sdd))
    tau = res.tau.reshape(len(r.s_ddot), k, -1)
    planned = retimed_motion(path, r.t, r.s, np.sqrt(r.s_dot_squared), np.append(r.s_ddot, 0.0))
    q, angle = planned.q[0], np.zeros(2)
    nu = np.concatenate([res.wheel_rate[0], planned.q_dot[0, 3:]])
    options = SimulationOptions(rtol=1e-10, atol=1e-12, progress=False)
    worst = 0.0
    for i in range(len(r.s_ddot)):
        torque = BarycentricInterpolator(times[i], tau[i])
        sim = simulate(robot, torque, r.t[i : i + 2], q, nu, angle, options)
        q, angle = sim.q[-1], sim.wheel_angle[-1]
        nu = np.concatenate([sim.wheel_rate[-1], sim.q_dot[-1, 3:]])
        worst = max(worst, np.max(np.abs(q - planned.q[i + 1])), np.max(np.abs(sim.q_dot[-1] - planned.q_dot[i + 1])))
        assert np.max(sim.residual) < SLIP_TOL
    assert worst < REPLAY_TOL


def test_power_of_the_retimed_efforts_is_the_rate_of_energy(tiago, tiago_retimed):
    """TIAGo (wheel inertia, gravity on the arm): sum tau * speed = d/dt (kinetic + potential energy) + the power its
    URDF joint damping and friction take."""
    robot, path, r = tiago.robot, GeometricPath.of_scenario(tiago), tiago_retimed
    mids = 0.5 * (r.t[:-1] + r.t[1:])[::7]
    h = 1e-5 * np.min(np.diff(r.t))  # inside each interval: one s'' on both sides
    data = robot.model.createData()

    def at(times):
        return torques(robot, retimed_motion(path, times, *r.time_law(times)))

    def energy(res):
        m = res.motion
        q, v, _ = robot.full_state(m.q, m.q_dot, m.q_ddot, res.wheel_angle, res.wheel_rate, res.wheel_acc)
        return np.array(
            [pin.computeKineticEnergy(robot.model, data, a, b) + pin.computePotentialEnergy(robot.model, data, a)
             for a, b in zip(q, v)]
        )  # fmt: skip

    res = at(mids)
    speeds = np.hstack([res.wheel_rate, res.motion.q_dot[:, 3:]])
    power = np.sum(res.tau * speeds, axis=1)
    rate = (energy(at(mids + h)) - energy(at(mids - h))) / (2 * h)
    lost = dissipated_power(robot, robot.actuators, speeds)
    np.testing.assert_allclose(power, rate + lost, atol=POWER_RTOL * np.max(np.abs(power)))


def test_tiago_segments_name_the_limiting_actuators(tiago_retimed):
    named = {(g.name, g.kind) for g in tiago_retimed.segments if g.kind != "switch"}
    assert ("wheel_right_joint", "effort") in named
    assert tiago_retimed.segments[0].t_start == 0.0
    assert tiago_retimed.segments[-1].t_end == pytest.approx(tiago_retimed.duration)


@pytest.mark.parametrize("which", ["paper", "tiago"])
def test_uniform_scaling_stops_at_the_first_limit(which, paper, tiago, paper_retimed, tiago_retimed):
    scenario = {"paper": paper, "tiago": tiago}[which]
    robot, path = scenario.robot, GeometricPath.of_scenario(scenario)
    sc = scale_uniformly(robot, path, grid=150)
    limits = urdf_limits(robot)

    def worst(k: float, t: np.ndarray) -> float:
        res = torques(robot, scaled_motion(path, k, t))
        speeds = np.hstack([res.wheel_rate, res.motion.q_dot[:, 3:]])
        return float(np.max(np.hstack([np.abs(res.tau) / limits.effort, np.abs(speeds) / limits.velocity])))

    dense = np.linspace(0.0, sc.duration, 4001)
    assert worst(sc.k, np.unique(np.append(dense, sc.at_t))) <= 1.0
    faster = sc.k * (1 + 1e-9)
    assert worst(faster, np.array([0.0, sc.at_s / faster])) > 1.0
    same = retime(robot, path, grid=150, start_speed=sc.k, end_speed=sc.k)
    assert same.duration < sc.duration
    # q_k(t) = q(k t): its velocity is the time derivative of its positions (central differences)
    m, h = sc.motion, 1e-6
    mid = m.t[len(m.t) // 2]
    q_minus, q_plus = scaled_motion(path, sc.k, np.array([mid - h, mid + h])).q
    np.testing.assert_allclose((q_plus - q_minus) / (2 * h), m.q_dot[len(m.t) // 2], atol=FD_TOL)


def test_gravity_beyond_an_effort_limit_is_named(tiago):
    with pytest.raises(RetimeError, match=r"arm_2_joint needs .* N m at rest at s=0 s .* beyond its limit"):
        retime(tiago.robot, GeometricPath.of_scenario(tiago), grid=20, margin=0.1)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"grid": 2}, "at least 3 points"),
        ({"margin": 0.0}, "margin must be a positive"),
        ({"start_speed": -1.0}, "start speed"),
        ({"lateral_force": -5.0}, "lateral force bound"),
        ({"dt": 0.0}, "time step"),
    ],
)
def test_bad_arguments(paper, kwargs, match):
    with pytest.raises(RetimeError, match=match):
        retime(paper.robot, GeometricPath.of_scenario(paper), **kwargs)


def test_a_path_at_rest_is_refused(tmp_path):
    scenario = tmp_path / "dwell.toml"
    scenario.write_text(
        'robot = "paper"\n[time]\nduration = 2.0\n[joints.joint_1]\ntype = "poly5"\ngoal = [0.5]\ntf = 1.0\n'
    )
    path = GeometricPath.of_scenario(load_scenario(scenario))
    with pytest.raises(RetimeError, match=r"does not move between s=1 s and s=2 s"):
        retime(load_scenario(scenario).robot, path, grid=50)


def test_start_speed_beyond_the_controllable_set(paper):
    with pytest.raises(RetimeError, match="start speed"):
        retime(paper.robot, GeometricPath.of_scenario(paper), grid=50, start_speed=100.0)


def _header(path: Path) -> list[str]:
    with path.open(encoding="utf-8") as fh:
        return next(csv.reader(fh))


def test_cli_writes_the_torques_columns_and_figures(tmp_path, capsys):
    scenario = tmp_path / "quick.toml"
    scenario.write_text(
        (EXAMPLES / "paper.toml").read_text(encoding="utf-8") + "\n[outputs]\nfigures = false\nanimation = false\n"
    )
    assert main(["torques", str(scenario), "--out", str(tmp_path / "torques")]) == 0
    assert main(["retime", str(scenario), "--out", str(tmp_path / "fast"), "--grid", "80", "--margin", "0.9"]) == 0
    assert _header(tmp_path / "fast" / "result.csv") == _header(tmp_path / "torques" / "result.csv")
    summary = (tmp_path / "fast" / "summary.txt").read_text(encoding="utf-8")
    assert "original duration 3.5000 s" in summary and "effort: joint_1" in summary
    assert "!! EXCEEDS" not in summary
    out = tmp_path / "full"
    assert main(["retime", str(EXAMPLES / "paper.toml"), "--out", str(out), "--grid", "60", "--jerk-bounded"]) == 0
    for name in ("result.csv", "summary.txt", "phase_plane.png", "torque_limits.png", "animation.html"):
        assert (out / name).stat().st_size > 1000, name
    text = (out / "summary.txt").read_text(encoding="utf-8")
    assert "jerk-bounded: every actuator's jerk within 1 x" in text and "written: the jerk-bounded refined law" in text
    capsys.readouterr()


def test_retiming_example_is_governed_by_the_wheels():
    run = run_retime(load_scenario(EXAMPLES / "tiago_retime.toml"), grid=80, margin=0.9, jerk_bounded=True)
    assert run.optimal.duration < run.scaling.duration and run.optimal_same_ends.duration < run.scaling.duration
    assert {g.name for g in run.optimal.segments} >= {"wheel_left_joint", "wheel_right_joint"}
    assert "effort: wheel_right_joint" in summary_text(run)


def test_cli_infeasible_path_is_one_line(tiago, capsys):
    code = main(["retime", str(EXAMPLES / "tiago_arc.toml"), "--out", "/nonexistent/x", "--margin", "0.1"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and err.count("\n") == 0
    assert "arm_2_joint" in err and "at rest at s=" in err


def test_a_path_moving_at_its_ends_is_said_to_start_and_end_elsewhere(paper, tmp_path):
    """The time-optimal law goes rest to rest; TIAGo braking from 0.9 m/s (tiago_brake_hard) was retimed into a
    motion that starts at rest, 1.435 times the original's duration, and the summary said only 'rest to rest'.
    The paper's platform moves at 0.1 sqrt(2) m/s at both ends (x_F = y_F = 0.1 t), turning at 0.2 rad/s at its
    start; a scenario that starts and ends at rest gets no such line."""
    run = run_retime(paper, grid=40)
    assert ("note: the scenario's motion is not at rest at its ends (at its start F at 0.1414 m/s, phi at 0.2 rad/s; "
            "at its end F at 0.1414 m/s, phi at") in summary_text(run)  # fmt: skip
    assert run.optimal.motion.q_dot[0].tolist() == [0.0] * paper.motion().q_dot.shape[1]  # it starts at rest
    scenario = tmp_path / "arm.toml"
    scenario.write_text('robot = "paper"\n[time]\nduration = 1.0\n[joints.joint_1]\ntype = "poly5"\ngoal = [0.5]\n')
    assert "not at rest" not in summary_text(run_retime(load_scenario(scenario), grid=40))
