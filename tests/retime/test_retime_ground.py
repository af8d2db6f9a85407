"""Retiming on the ground: tip-over, friction and wheel loads as stage rows, held against the contact analysis
of the retimed motion itself (ten times the grid's density), against toppra given the same rows, and the
command line's verdicts; the jerk-bounded refinement's jerk by finite differences."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from matplotlib.figure import Figure

from benchmarks.toppra_reference import toppra_retime_ground
from mobman import load_scenario
from mobman.analysis.contact import analyse_contact
from mobman.analysis.verdicts import analyse
from mobman.cli import main
from mobman.dynamics.inverse import torques
from mobman.report.summary import motion_summary
from mobman.retime import GeometricPath, RetimeError, path_coefficients, retime, urdf_limits
from mobman.retime.ground import GroundOptions, ground_path
from mobman.retime.optimal import retimed_motion
from mobman.retime.report import phase_plane_figure, run_retime, summary_text
from tests.support.arm_on_cart import ARM_SCENARIO, ARM_URDF

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
TIP_MARGIN, FRICTION_MARGIN = 0.02, 0.1
"""The margins asked for [m, -]."""
KEPT_TOL = 1e-6
"""Tip margin [m] and friction usage [-] of the retimed motion at the dense samples against the asked ones."""
AFFINE_TOL = 1e-7
"""Ground quantities from the stage coefficients against the contact analysis of the same motion (relative)."""
TOPPRA_GRID_RTOL = 1e-6
"""Duration of the grid problem with the ground rows against toppra's with the same rows as a generic constraint."""
TOPPRA_RTOL = 5e-3
"""The same with mobman's checks between grid points (the issue's 0.5 %)."""
JERK_RTOL = 1e-2
"""Finite-difference jerk of the jerk-bounded motion against its limits (the differences' own error)."""
GENEROUS = 100.0
"""Wheel effort limit [N m] far beyond TIAGo's 6 N m: the ground, not the motors, must bind."""


def generous(robot, effort: float = GENEROUS):  # type: ignore[no-untyped-def]
    """``robot`` with its wheel motors' effort limit raised (a copy of its model)."""
    model = pin.Model(robot.model)
    for wheel in robot.wheels:
        model.effortLimit[model.joints[model.getJointId(wheel.joint)].idx_v] = effort
    return dataclasses.replace(robot, model=model)


def dense_contact(robot, path, retimed, mu: float):  # type: ignore[no-untyped-def]
    """The contact analysis of the retimed motion at ten samples per grid interval (its own torques)."""
    t = np.linspace(0.0, retimed.duration, 10 * len(retimed.s) + 1)
    res = torques(robot, retimed_motion(path, t, *retimed.time_law(t)))
    return analyse_contact(robot, res, mu), res


@pytest.fixture(scope="module")
def cases():
    out = {}
    for name in ("tiago_retime", "tiago_dash"):
        sc = load_scenario(EXAMPLES / f"{name}.toml")
        robot, path = generous(sc.robot), GeometricPath.of_scenario(sc)
        grounded = retime(robot, path, grid=150, ground=GroundOptions(sc.mu, TIP_MARGIN, FRICTION_MARGIN))
        free = retime(robot, path, grid=150)
        out[name] = (sc, robot, path, grounded, free)
    return out


def test_ground_rows_are_the_contact_analysis_of_the_motion(cases):
    """y = y_a s'' + y_b s'^2 + y_c against the centroidal dynamics of the retimed motion's own samples."""
    sc, robot, path, _, free = cases["tiago_retime"]
    t = np.linspace(0.0, free.duration, 401)
    s, sd, sdd = free.time_law(t)
    contact = analyse_contact(robot, torques(robot, retimed_motion(path, t, s, sd, sdd)), sc.mu)
    co = path_coefficients(robot, path.sample(s))
    g = ground_path(robot, co.path, co.wheel_angle, (co.a, co.b, co.c), GroundOptions(sc.mu))
    y = g.ya * sdd[:, None] + g.yb * (sd**2)[:, None] + g.yc
    scale = np.max(np.abs(contact.normal))
    np.testing.assert_allclose(g.loads(y), contact.normal, atol=AFFINE_TOL * scale)
    np.testing.assert_allclose(y[:, :3], contact.wrench.force, atol=AFFINE_TOL * scale)
    np.testing.assert_allclose((y[:, 6:8] - y[:, 8:10]) / g.radius, contact.longitudinal, atol=AFFINE_TOL * scale)
    edges = len(contact.geometry.polygon)
    inside = -g.exact_rows(y)[:, :edges] * g.weight / y[:, 2:3]  # the tip rows over F_z: distances to the edges
    standing = contact.tip_margin >= 0  # outside the polygon the margin is the distance to it, not to an edge line
    assert standing.sum() > 100 and (~standing).sum() > 10
    np.testing.assert_allclose(np.min(inside, axis=1)[standing], contact.tip_margin[standing], atol=1e-9)


@pytest.mark.parametrize("name", ["tiago_retime", "tiago_dash"])
def test_generous_motors_tip_without_ground_rows_and_stay_on_their_wheels_with_them(cases, name):
    sc, robot, path, grounded, free = cases[name]
    contact, _ = dense_contact(robot, path, grounded, sc.mu)
    assert contact.min_tip_margin[0] >= TIP_MARGIN - KEPT_TOL
    assert contact.max_friction_usage[0] <= 1 - FRICTION_MARGIN + KEPT_TOL
    assert np.min(contact.normal[:, list(contact.geometry.drive)]) >= -KEPT_TOL
    assert grounded.violations == ()
    assert grounded.duration < grounded.path_duration  # still faster than the original timing
    free_contact, _ = dense_contact(robot, path, free, sc.mu)
    assert free_contact.min_tip_margin[0] < 0.0  # the motors alone tip the robot over
    assert free.duration < grounded.duration
    kinds = {g.kind for g in grounded.segments}
    assert kinds & {"tip-over", "friction", "normal load"}


@pytest.mark.parametrize("name", ["paper", "tiago_dash"])
def test_ground_rows_match_toppra_given_the_same_rows(name):
    sc = load_scenario(EXAMPLES / f"{name}.toml")
    path, options = GeometricPath.of_scenario(sc), GroundOptions(sc.mu, TIP_MARGIN, FRICTION_MARGIN)
    grid_only = retime(sc.robot, path, grid=80, ground=options, check_between=False)
    assert grid_only.duration == pytest.approx(
        toppra_retime_ground(sc.robot, path, grid_only.s, grid_only.ground_matrix), rel=TOPPRA_GRID_RTOL
    )
    checked = retime(sc.robot, path, grid=80, ground=options)
    assert checked.duration == pytest.approx(
        toppra_retime_ground(sc.robot, path, checked.s, checked.ground_matrix), rel=TOPPRA_RTOL
    )
    assert checked.duration > retime(sc.robot, path, grid=80).duration  # the ground binds somewhere


@pytest.mark.parametrize("grid", [3, 4, 6])
def test_coarse_grids_keep_the_limits_between_their_points(grid):
    """Issue 24: grid 3 peaked at 23.76 N m against 20 N m with exit 0."""
    sc = load_scenario(EXAMPLES / "paper.toml")
    path = GeometricPath.of_scenario(sc)
    r = retime(sc.robot, path, grid=grid)
    t = np.linspace(0.0, r.duration, 4001)
    res = torques(sc.robot, retimed_motion(path, t, *r.time_law(t)))
    assert r.violations == ()
    assert np.all(np.abs(res.tau) <= urdf_limits(sc.robot).effort * (1 + 1e-6))


def test_an_actuator_without_limits_is_refused_unless_allowed(tmp_path, capsys):
    (tmp_path / "arm.urdf").write_text(ARM_URDF)  # its wheels give effort="0" velocity="0": no limits
    moving = ARM_SCENARIO + '[platform]\ntype = "unicycle"\nspeed = [0.0, 0.3, -0.15]\nturn_rate = [0.0]\n'
    (tmp_path / "arm.toml").write_text(moving)
    sc = load_scenario(tmp_path / "arm.toml")
    with pytest.raises(RetimeError, match=r"wheel_left_joint, wheel_right_joint have no effort or velocity limit"):
        retime(sc.robot, GeometricPath.of_scenario(sc), grid=40)
    out = tmp_path / "out"
    assert main(["retime", str(tmp_path / "arm.toml"), "--out", str(out), "--grid", "40"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "wheel_left_joint" in err[0] and "--allow-unlimited" in err[0]
    assert "name passive" not in err[0]  # a wheel's motor drives the base: it cannot be named passive
    assert not out.exists()


def test_a_violating_motion_is_an_error_unless_kept(tmp_path, capsys, monkeypatch):
    import mobman.retime.optimal as optimal

    monkeypatch.setattr(optimal, "ROUNDS", 1)  # no tightening: a coarse grid's law breaks a limit between points
    out = tmp_path / "out"
    argv = ["retime", str(EXAMPLES / "paper.toml"), "--out", str(out), "--grid", "3", "--no-ground"]
    assert main(argv) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "breaks a limit" in err[0] and "joint_1" in err[0]
    assert not out.exists()
    assert main([*argv, "--keep-violating"]) == 0
    assert "!! BREAKS" in (out / "summary.txt").read_text()


def test_a_lifted_wheel_is_named_not_a_non_finite_usage(cases):
    sc, robot, _, _, free = cases["tiago_retime"]
    summary = motion_summary(analyse(free.result, slip_tolerance=sc.slip_tolerance, mu=sc.mu), "retimed")
    text = summary.text
    assert "not finite" not in text
    assert "LIFTS" in text


def test_summary_and_phase_plane_name_what_binds(tmp_path):
    run = run_retime(load_scenario(EXAMPLES / "tiago_dash.toml"), grid=80, tip_margin=TIP_MARGIN)
    text = summary_text(run)
    assert "tip-over: edge caster_front_right_2_link-caster_front_left_2_link" in text
    fig = phase_plane_figure(run)
    assert isinstance(fig, Figure)
    labels = {t.get_text() for t in fig.axes[0].get_legend().get_texts()}
    assert {"tip-over limits alone", "friction limits alone", "effort limits alone", "speed limits alone"} <= labels
    assert "law where tip-over binds" in labels


def _fd_jerks(robot, motion):  # type: ignore[no-untyped-def]
    """(N - 1, m) jerks of the wheels and the arm joints by finite differences of the motion's accelerations."""
    res = torques(robot, motion)
    acc = np.hstack([res.wheel_acc, motion.q_ddot[:, 3:]])
    return np.diff(acc, axis=0) / np.diff(motion.t)[:, None]


@pytest.mark.parametrize(("name", "scale"), [("tiago_retime", 27.0), ("paper", 1.0)])
def test_jerk_bounded_law_keeps_its_jerk_and_lies_between_the_optimum_and_the_uniform_scaling(name, scale):
    sc = load_scenario(EXAMPLES / f"{name}.toml")
    run = run_retime(sc, grid=120, jerk_bounded=True, jerk_scale=scale)
    jb, uniform, optimum = run.jerk, run.scaling, run.optimal_same_ends
    assert jb is not None and uniform is not None and optimum is not None
    assert jb.violations == ()
    assert optimum.duration <= jb.duration <= uniform.duration * (1 + 1e-9)
    # jerk at dense samples: the law's motion 20 times finer than its output, its accelerations differenced in time
    t = np.linspace(0.0, jb.duration, 20 * len(jb.motion.t))
    jerks = np.max(np.abs(_fd_jerks(sc.robot, jb.motion_at(GeometricPath.of_scenario(sc), t))), axis=0)
    finite = np.isfinite(jb.jerk_limits)
    assert np.all(jerks[finite] <= jb.jerk_limits[finite] * (1 + JERK_RTOL))
    if scale > 1:
        assert jb.duration < 0.97 * uniform.duration  # a measured gain where the efforts, not the jerks, bind


def test_a_robot_with_unlimited_wheels_is_refused_without_limits_and_accepted_with_them(tmp_path):
    (tmp_path / "arm.urdf").write_text(ARM_URDF)  # its wheels give effort="0" velocity="0": no limits
    moving = ARM_SCENARIO + '[platform]\ntype = "unicycle"\nspeed = [0.0, 0.3, -0.15]\nturn_rate = [0.0]\n'
    (tmp_path / "bare.toml").write_text(moving)
    given = "".join(f"[limits.{w}]\neffort = 20.0\nvelocity = 8.0\n" for w in ("wheel_left_joint", "wheel_right_joint"))
    (tmp_path / "given.toml").write_text(moving + given)
    with pytest.raises(RetimeError, match=r"wheel_left_joint, wheel_right_joint have no effort or velocity limit"):
        run_retime(load_scenario(tmp_path / "bare.toml"), grid=40)
    run = run_retime(load_scenario(tmp_path / "given.toml"), grid=40)
    t = np.linspace(0.0, run.optimal.duration, 801)
    res = torques(run.scenario.robot, retimed_motion(GeometricPath.of_scenario(run.scenario), t,
                                                     *run.optimal.time_law(t)))  # fmt: skip
    assert np.max(np.abs(res.wheel_rate)) <= 8.0 * (1 + 1e-6) and np.max(np.abs(res.tau[:, :2])) <= 20.0 * (1 + 1e-6)
    assert run.optimal.violations == ()


def test_the_strong_dash_example_stays_on_its_wheels_only_with_the_ground_rows():
    sc = load_scenario(EXAMPLES / "tiago_dash_strong.toml")  # [limits]: 100 N m wheel motors
    assert sc.robot.actuator_limits("wheel_left_joint").effort == GENEROUS
    grounded = run_retime(sc, grid=60, tip_margin=TIP_MARGIN, friction_margin=FRICTION_MARGIN).optimal
    free = run_retime(sc, grid=60, ground=False).optimal
    path = GeometricPath.of_scenario(sc)
    assert dense_contact(sc.robot, path, grounded, sc.mu)[0].min_tip_margin[0] >= TIP_MARGIN - KEPT_TOL
    assert dense_contact(sc.robot, path, free, sc.mu)[0].min_tip_margin[0] < 0.0
    assert free.duration < grounded.duration < grounded.path_duration
