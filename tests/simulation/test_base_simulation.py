"""Forward simulation of every ideal base (mobman.simulation.base_forward), checked against independent physics.

- Replays of the torques ``mobman torques`` computes reproduce the planned motion (the inverse and forward
  dynamics are separate codes: Eq. (14) by the RNEA and a least-squares fit; forward by CRBA, the projected
  Eq. (14) and an ODE integrator).
- Power balance at the simulated states: sum(tau q_dot) = dE/dt with E from Pinocchio's energies
  (:func:`mobman.dynamics.bases.energy_rate`, CRBA and finite differences of E, not the RNEA).
- The no-slip residual |A(q) v| of the simulated motion stays ~0.

Each fails on the code before this change, which refused every base but the differential drive in simulate.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from constraints import CoupledActuation
from mobman.dynamics.bases import energy_rate
from mobman.dynamics.inverse import torques
from mobman.errors import SimulationError
from mobman.files.output import write_directory
from mobman.files.results import layout, read_result, result_columns, result_files
from mobman.motion import Hold, JointMotions, sample_motion
from mobman.robot.robot import load_robot
from mobman.simulation.base_forward import BaseDynamics, simulate_base
from mobman.simulation.forward import SimulationOptions
from mobman.simulation.replay import replay
from mobman.trajectories.platform import HeadingFromConstraint, PolynomialPlatform
from tests.support import base_urdfs as bu
from tests.support.urdfs import write

DURATION = 2.0
EXACT_TOL = 1e-6
"""[m or rad] Mecanum, off-centred casters and PR2-like casters on a polynomial platform (its jerk gives the
steering accelerations exactly): the efforts are exact at the samples and smooth, so the replay's error is the
cubic spline's between samples (O(dt^4), about 1e-10 here) and the integrator's (rtol 1e-10), amplified by the
open-loop arm (measured at dt = 0.01 s: 2e-9 mecanum, 3e-9 PR2-like, 5e-6 the casters' arm)."""
STEERED_TOL = 1e-3
"""[m or rad] The car's platform (heading from its rear axle's constraint, integrated) has no jerk: its steering
accelerations are second-order finite differences (mobman.dynamics.bases), so the efforts are off by O(dt^2)
and so is the replay (measured 1.2e-4 rad at dt = 0.01 s); the test checks that order too."""
RESIDUAL_TOL = {"mecanum": 1e-12, "casters": 1e-12, "pr2": 1e-8, "car": 1e-4}
"""[m/s] The simulated motion's no-slip residual |A v|: zero by construction where every base joint follows
from the platform (mecanum, casters); where steered wheels must agree on one centre of rotation, the
integrator's error (PR2-like: 1.7e-10 m/s measured) or the car's O(dt^2) efforts (2.4e-5 m/s) turn them
slightly apart."""


def _load(folder: Path, text: str, **options):  # type: ignore[no-untyped-def]
    folder.mkdir(parents=True, exist_ok=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_robot(write(folder, text), **options)


def _platform(seed: int) -> PolynomialPlatform:
    """x, y and heading each a random cubic, moving ahead throughout (a steered wheel needs its point moving)."""
    coef = np.random.default_rng(seed).uniform(-0.1, 0.1, size=(3, 4))
    coef[:, 0] = 0.0
    coef[0, 1] = 0.4
    return PolynomialPlatform(*coef)


def _case(name: str, tmp_path: Path):  # type: ignore[no-untyped-def]
    """(robot, platform, tolerance) of one base."""
    folder = tmp_path / name
    if name == "mecanum":
        return _load(folder, bu.mecanum_urdf(), base="mecanum"), _platform(1), EXACT_TOL
    if name == "casters":
        return _load(folder, bu.offset_caster_urdf(bu.Base(caster_offset=0.03), powered=True)), _platform(2), EXACT_TOL
    if name == "pr2":
        return _load(folder, bu.caster_pr2_urdf()), _platform(3), EXACT_TOL
    b = bu.Base(arm=False)
    car = HeadingFromConstraint([0.0, 0.2, 0.1, -0.03], [0.0, 0.05, 0.06, -0.02], b.wheelbase / 2, (0.0, DURATION))
    return _load(folder, bu.car_urdf(b)), car, STEERED_TOL


def _result_file(robot, platform, tmp_path: Path, samples: int = 201):  # type: ignore[no-untyped-def]
    t = np.linspace(0.0, DURATION, samples)
    holds = [Hold(0.1 * (i + 1) * (-1) ** i) for i in range(len(robot.arm_joints))]
    result = torques(robot, sample_motion(platform, JointMotions(holds), t))
    out = tmp_path / f"run{samples}"
    write_directory(out, result_files("result", robot, result_columns(result, layout(robot))))
    return read_result(out / "result.csv")


@pytest.mark.parametrize("name", ["mecanum", "casters", "pr2", "car"])
def test_replay_of_the_computed_torques_follows_the_plan(name, tmp_path):
    robot, platform, tol = _case(name, tmp_path)
    done = replay(_result_file(robot, platform, tmp_path))
    value, where, at = done.largest_deviation()
    assert value <= tol, (name, value, where, at)
    assert done.verdict().startswith("the open-loop replay follows the plan"), done.verdict()
    assert float(np.max(done.simulation.residual)) <= RESIDUAL_TOL[name], name
    files = done.files()
    header = files["simulated.csv"].splitlines()[0].split(",")
    for joint in robot.base_joints:  # one column per wheel and steering joint
        assert joint in header and f"{joint}_dot" in header, joint
    assert "dev_" + robot.base_actuators[0] in header


def test_a_steered_replay_without_platform_jerk_errs_at_second_order_in_the_step(tmp_path):
    """The car's replay error comes from its finite-difference steering accelerations: halving the step divides
    it by about 4 (a modelling error in the simulator would not shrink with the step)."""
    robot, platform, _ = _case("car", tmp_path)
    coarse = replay(_result_file(robot, platform, tmp_path, 101)).largest_deviation()[0]
    fine = replay(_result_file(robot, platform, tmp_path, 201)).largest_deviation()[0]
    assert 2.5 <= coarse / fine <= 6.0, (coarse, fine)


def _states(robot, sim, dyn):  # type: ignore[no-untyped-def]
    """The simulated samples as the full model's (q, v, a), a from the simulator's right-hand side."""
    zeros = np.zeros_like(sim.q)
    still = np.zeros_like(sim.wheel_rate)
    qf, vf, _ = robot.full_state(sim.q, sim.q_dot, zeros, sim.wheel_angle, sim.wheel_rate, still)
    out = []
    for i in range(len(sim.t)):
        y = np.concatenate([pin.difference(robot.model, dyn.q_start, qf[i]), vf[i][dyn.kept], vf[i][dyn.arm_act_v]])
        q, v, a, _, (tau, _, _) = dyn.evaluate(float(sim.t[i]), y)
        out.append((q, v, a, tau))
    return out


def _power_and_energy_rate(robot, sim, effort):  # type: ignore[no-untyped-def]
    """sum(tau q_dot) [W] of ``effort`` at the simulated samples, and dE/dt there from Pinocchio's energies."""
    k = len(robot.base_joints)
    zeros, still = np.zeros((1, sim.q.shape[1])), np.zeros((1, k))
    q_start = robot.full_state(sim.q[:1], zeros, zeros, sim.wheel_angle[:1], still, still)[0][0]
    dyn = BaseDynamics(robot, q_start, sim.wheel_angle[0], sim.q[0, 3:], effort, None, SimulationOptions())
    joints = (*robot.base_actuators, *robot.driven_joints)
    e = CoupledActuation(robot.model, joints, robot.actuators, robot.coupling_matrix()).matrix(q_start)
    states = _states(robot, sim, dyn)
    q, v, a = (np.array([s[j] for s in states]) for j in range(3))
    power = np.einsum("ni,ni->n", np.array([e @ s[3] for s in states]), v)
    return power, energy_rate(robot, q, v, a)


@pytest.mark.parametrize("name", ["mecanum", "casters"])
def test_power_balance_along_a_simulation_under_arbitrary_efforts(name, tmp_path):
    """sum(tau q_dot) = dE/dt (Pinocchio's energies) at every simulated sample, for efforts that are not a plan's
    (sines on every motor); and the simulated motion rolls without slipping."""
    robot, _, _ = _case(name, tmp_path)
    m = len(robot.actuators)
    freq = np.random.default_rng(7).uniform(0.5, 2.0, m)
    amp = np.array([2.0 if a in robot.base_actuators else 0.5 for a in robot.actuators])

    def effort(time: float) -> np.ndarray:
        return amp * np.sin(freq * time + 0.3)

    t = np.linspace(0.0, 1.0, 21)
    k, n = len(robot.base_joints), 3 + len(robot.arm_joints)
    q0 = np.zeros(n)
    qd0 = np.zeros(n)
    qd0[0] = 0.3
    sim = simulate_base(robot, effort, t, q0, qd0, np.zeros(k), np.zeros(k), SimulationOptions(rtol=1e-10))
    assert float(np.max(sim.residual)) <= 1e-10
    power, rate = _power_and_energy_rate(robot, sim, effort)
    scale = max(1.0, float(np.abs(rate).max()))
    assert np.abs(power - rate).max() <= 1e-8 * scale, np.abs(power - rate).max()
    assert np.abs(rate).max() > 0.1  # the test moves something


def test_power_balance_of_a_steered_replay(tmp_path):
    """PR2-like casters: the replayed efforts' power equals dE/dt at the simulated states."""
    robot, platform, _ = _case("pr2", tmp_path)
    done = replay(_result_file(robot, platform, tmp_path, 101))
    sim = done.simulation

    def effort(time: float) -> np.ndarray:
        return sim.tau[int(np.argmin(np.abs(sim.t - time)))]

    power, rate = _power_and_energy_rate(robot, sim, effort)
    assert np.abs(power - rate).max() <= 1e-8 * max(1.0, float(np.abs(rate).max()))


def test_tracking_brings_a_disturbed_mecanum_replay_back_to_the_plan(tmp_path):
    """Wheel efforts 5 % too weak: the open-loop replay drifts off the plan, PD about the plan holds it (the
    wheels' PD error is 0.05 a / KP of the platform's acceleration a, about 4e-5 m here)."""
    robot, platform, _ = _case("mecanum", tmp_path)
    result = _result_file(robot, platform, tmp_path, 101)
    for name in result.layout.efforts[: len(robot.base_actuators)]:
        result.columns[name] = 0.95 * result.columns[name]
    loose = replay(result).largest_deviation()[0]
    tracked = replay(result, track=(400.0, 40.0))
    assert loose > 1e-3
    assert tracked.largest_deviation()[0] <= 0.1 * loose
    assert tracked.verdict().startswith("the tracked replay follows the plan"), tracked.verdict()
    assert np.abs(tracked.simulation.tau_feedback).max() > 0


def test_a_skid_steer_base_is_refused_with_the_reason(tmp_path):
    robot = _load(tmp_path / "skid", bu.skid_steer_urdf(), base="skid_steer")
    k = len(robot.base_joints)
    n = 3 + len(robot.arm_joints)
    with pytest.raises(SimulationError, match="skid_steer bases: their wheels slide sideways"):
        simulate_base(robot, lambda _t: np.zeros(len(robot.actuators)), np.linspace(0, 1, 3), np.zeros(n),
                      np.zeros(n), np.zeros(k), np.zeros(k))  # fmt: skip


def test_simulate_on_the_command_line_writes_every_base_joint_and_refuses_skid_steer(tmp_path, capsys):
    from mobman.cli import main

    robot, platform, _ = _case("mecanum", tmp_path)
    result = _result_file(robot, platform, tmp_path, 51)
    assert main(["simulate", str(result.path), "--out", str(tmp_path / "sim")]) == 0
    out = capsys.readouterr().out
    assert "the open-loop replay follows the plan" in out
    again = read_result(tmp_path / "sim" / "simulated.csv")  # the simulated motion is a result file of its own
    for joint in robot.base_joints:
        np.testing.assert_allclose(again.columns[f"{joint}_dot"], result.columns[f"{joint}_dot"], atol=1e-6)
    skid = _load(tmp_path / "skid", bu.skid_steer_urdf(), base="skid_steer")
    t = np.linspace(0.0, 1.0, 11)
    motion = sample_motion(PolynomialPlatform([0.0, 0.3], [0.0], [0.0, 0.0, 0.2]), JointMotions([Hold()] * 3), t)
    files = result_files("result", skid, result_columns(torques(skid, motion), layout(skid)))
    write_directory(tmp_path / "skid_run", files)
    code = main(["simulate", str(tmp_path / "skid_run" / "result.csv"), "--out", str(tmp_path / "skid_sim")])
    err = capsys.readouterr().err
    assert code == 2 and "simulate does not support skid_steer bases" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "skid_sim").exists()  # nothing half-written
