"""Scenario files and mobman torques: the examples, limits, --strict, clean errors, a fuzz test."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mobman.analysis.limits import check_limits
from mobman.cli import main
from mobman.dynamics.inverse import torques
from mobman.errors import MobmanError
from mobman.files.results import read_csv
from mobman.files.scenario import ScenarioError, load_scenario
from mobman.paper.study import run_paper_study
from tests.support.cli_run import run, run_process
from tests.support.dissipation import dissipated_power

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
POWER_RTOL = 1e-6


def test_paper_scenario_gives_the_paper_numbers():
    scenario = load_scenario(EXAMPLES / "paper.toml")
    result = torques(scenario.robot, scenario.motion())
    study = run_paper_study(dt=0.01, platform="feasible")
    np.testing.assert_allclose(result.tau, study.results["soft_motion"].tau, atol=1e-12)


@pytest.mark.parametrize("example", ["tiago_arc.toml", "paper.toml"])
def test_examples_balance_power_and_do_not_slip(example):
    """Power = d/dt (kinetic + potential energy): gravity does work on TIAGo's arm, none in the paper's plane."""
    scenario = load_scenario(EXAMPLES / example)
    robot = scenario.robot
    t = scenario.t[5:-5:4]
    h = 1e-5

    def sample(times):
        return torques(robot, scenario.motion(times))

    def energy(times):
        r = sample(times)
        q, v, _ = robot.full_state(r.motion.q, r.motion.q_dot, r.motion.q_ddot, r.wheel_angle, r.wheel_rate,
                                   r.wheel_acc)  # fmt: skip
        data = robot.model.createData()
        return np.array([pin.computeKineticEnergy(robot.model, data, a, b) + pin.computePotentialEnergy(robot.model,
                         data, a) for a, b in zip(q, v)])  # fmt: skip

    res = sample(t)
    rates = np.hstack([res.wheel_rate, res.motion.q_dot[:, 3:]])
    power = np.sum(res.tau * rates, axis=1)
    d_energy = (energy(t + h) - energy(t - h)) / (2 * h)
    lost = dissipated_power(robot, robot.actuators, rates)  # TIAGo's URDF damping and friction
    np.testing.assert_allclose(power, d_energy + lost, atol=POWER_RTOL * np.max(np.abs(power)))
    assert np.max(np.abs(res.residual)) < 1e-12
    assert not any(c.exceeded for c in check_limits(torques(robot, scenario.motion())))


def test_torques_command_writes_the_result_with_urdf_joint_names(tmp_path, capsys):
    assert main(["torques", str(EXAMPLES / "tiago_arc.toml"), "--out", str(tmp_path), "--strict"]) == 0
    cols = read_csv(tmp_path / "result.csv", ("t", "x_F", "arm_1_joint", "arm_1_joint_dot", "tau_arm_1_joint",
                                              "tau_l", "tau_r", "lambda", "residual"))  # fmt: skip
    assert cols["arm_1_joint"][-1] == pytest.approx(0.8, abs=1e-12)
    assert "peak |effort|" in capsys.readouterr().out
    for name in ("joint_motion", "torques", "platform_path", "constraint_residual"):
        assert (tmp_path / f"{name}.png").stat().st_size > 10_000
    assert (tmp_path / "animation.html").stat().st_size > 1_000_000  # TIAGo's STL meshes are inlined


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "s.toml"
    path.write_text(text)
    return path


GOOD = """robot = "paper"
[time]
duration = 1.0
dt = 0.1
[platform]
type = "path"
x = [0.0, 0.1]
y = [0.0, 0.1]
"""


def test_limits_are_marked_and_strict_refuses(tmp_path, capsys):
    fast = GOOD + '[joints.joint_1]\ntype = "poly5"\ngoal = [3.0]\n'  # 3 rad in 1 s: beyond 2 rad/s
    path = _write(tmp_path, fast)
    assert main(["torques", str(path), "--out", str(tmp_path / "out")]) == 0
    assert "!! EXCEEDS" in capsys.readouterr().out
    assert main(["torques", str(path), "--out", str(tmp_path / "strict"), "--strict"]) == 2
    err = capsys.readouterr().err
    assert "joint_1 exceeds its URDF limit: effort 39.57 > 20 N m at t=0.80 s" in err
    assert not (tmp_path / "strict").exists()


def test_strict_refuses_a_slipping_motion(tmp_path, capsys):
    slipping = GOOD.replace('type = "path"', 'type = "polynomial"\nphi = [0.0, 0.0, 0.15]')
    path = _write(tmp_path, slipping)
    assert main(["torques", str(path), "--out", str(tmp_path / "o"), "--strict"]) == 2
    assert "violates the no-slip constraint by" in capsys.readouterr().err


@pytest.mark.parametrize(
    "text, message",
    [
        (GOOD.replace("[time]", "[tiem]"), "unknown key 'tiem'; did you mean 'time'?"),
        (GOOD.replace("dt = 0.1", "dtt = 0.1"), "unknown key time.'dtt'; did you mean 'dt'?"),
        (GOOD.replace("dt = 0.1", 'dt = "fast"'), "time.dt must be a number, got str 'fast'"),
        (GOOD.replace("dt = 0.1", "dt = -0.1"), "time.dt must be positive, got -0.1"),
        (GOOD.replace("duration = 1.0", "duration = nan"), "time.duration must be finite, got nan"),
        (GOOD.replace("duration = 1.0\n", ""), "time.duration is missing"),
        (GOOD.replace('type = "path"', 'type = "pth"'), "did you mean 'path'?"),
        (GOOD + '[joints.joint_3]\ntype = "hold"\n', "has no actuated joint 'joint_3'; did you mean 'joint_2'?"),
        (
            GOOD + '[joints.joint_1]\ntype = "soft_motion"\ngoal = 1.0\njmax = 0\namax = 1\nvmax = 1\n',
            "joints.joint_1.jmax must be positive, got 0",
        ),
        (
            GOOD + '[joints.joint_1]\ntype = "soft_motion"\ngoal = 1.0\namax = 1\nvmax = 1\n',
            "joints.joint_1.jmax is missing",
        ),
        (GOOD + '[joints.joint_1]\ntype = "poly7"\nstart = [0, 0, 0, 0, 0]\n', "poly7 takes at most 4"),
        (GOOD.replace('robot = "paper"', 'robot = "nobody"'), "cannot read robot 'nobody'"),
        (GOOD.replace('robot = "paper"', "robot = 3"), "robot must be a string"),
        (
            GOOD + '[joints.joint_1]\ntype = "soft_motion"\ngoal = 1.0\njmax = 1\namax = 1\nvmax = 1\nv0 = 2\n',
            "v0=2 is outside the limit vmax=1",
        ),
        (GOOD.replace("dt = 0.1", 'dt = "10 ms"'), "time.dt must be a number, got str '10 ms'"),
        ("robot = \n", "is not valid TOML"),
        (GOOD.replace("x = [0.0, 0.1]", "x = \"__import__('os')\""), "platform.x must be a non-empty list of numbers"),
    ],
)
def test_bad_scenarios_are_one_clean_line(tmp_path, text, message, capsys):
    path = _write(tmp_path, text)
    proc = run(capsys, "torques", str(path), "--out", str(tmp_path / "out"))  # in-process: an exception fails the test
    assert proc.returncode == 2, proc.stdout
    assert message in proc.stderr and proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert not (tmp_path / "out").exists()


def test_smoke_torques_in_a_fresh_process(tmp_path):
    """The one subprocess run of torques: a small scenario, then a bad one (one line, no traceback)."""
    path = _write(tmp_path, GOOD + "[outputs]\nfigures = false\nanimation = false\n")
    proc = run_process(["torques", str(path), "--out", str(tmp_path / "out")])
    assert proc.returncode == 0, proc.stderr
    assert "peak |effort|" in proc.stdout and proc.stderr == ""
    assert len(read_csv(tmp_path / "out" / "result.csv", ("t", "tau_l"))["t"]) == 11
    bad = _write(tmp_path, GOOD.replace("[time]", "[tiem]"))
    proc = run_process(["torques", str(bad), "--out", str(tmp_path / "bad")])
    assert proc.returncode == 2
    assert proc.stderr.startswith("mobman: error: ") and proc.stderr.count("\n") == 1
    assert "did you mean 'time'?" in proc.stderr and not (tmp_path / "bad").exists()


def test_singular_reference_point_is_refused(tmp_path):
    text = 'robot = "tiago_no_hand"\n[time]\nduration = 1.0\n[platform]\ntype = "path"\nx = [0.0, 0.1]\n'
    with pytest.raises(MobmanError, match="l_G=0.0 m puts F on the wheel axle"):
        load_scenario(_write(tmp_path, text))


def test_unwritable_output(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["torques", str(_write(tmp_path, GOOD)), "--out", str(blocker / "o")]) == 2
    assert "cannot write" in capsys.readouterr().err


KEYS = [
    "robot",
    "time",
    "duration",
    "dt",
    "platform",
    "type",
    "x",
    "y",
    "phi",
    "speed",
    "turn_rate",
    "joints",
    "joint_1",
    "goal",
    "jmax",
    "amax",
    "vmax",
    "check",
    "slip_tolerance",
    "start",
    "phi0",
    "value",
    "bogus",
]
values = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(-5, 5), st.floats(allow_nan=True, allow_infinity=True),
              st.text(max_size=8), st.sampled_from(["paper", "path", "unicycle", "poly7", "soft_motion", "hold"])),
    lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(st.sampled_from(KEYS), inner, max_size=4)),
    max_leaves=12,
)  # fmt: skip


def _toml(value, depth=0) -> str:
    """Render a random structure as TOML text (None becomes a missing key)."""

    def scalar(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, float):
            return "nan" if math.isnan(v) else ("inf" if v == math.inf else ("-inf" if v == -math.inf else repr(v)))
        if isinstance(v, int):
            return str(v)
        if isinstance(v, str):
            return '"' + v.replace("\\\\", "").replace('"', "").replace("\\n", "") + '"'
        if isinstance(v, list):
            return "[" + ", ".join(scalar(x) for x in v if x is not None and not isinstance(x, dict)) + "]"
        if isinstance(v, dict):
            return "{" + ", ".join(f"{k} = {scalar(x)}" for k, x in v.items() if x is not None) + "}"
        return '""'

    if not isinstance(value, dict):
        return f"robot = {scalar(value)}\n"
    return "".join(f"{k} = {scalar(v)}\n" for k, v in value.items() if v is not None)


@settings(max_examples=150, deadline=None)
@given(st.dictionaries(st.sampled_from(KEYS), values, max_size=6))
def test_fuzz_malformed_scenarios_fail_cleanly(tmp_path_factory, data):
    path = tmp_path_factory.mktemp("fuzz") / "s.toml"
    path.write_text(_toml(data))
    try:
        scenario = load_scenario(path)
        torques(scenario.robot, scenario.motion())
    except MobmanError as exc:
        assert str(exc) and "\n" not in str(exc)


def test_scenario_errors_are_scenario_errors(tmp_path):
    with pytest.raises(ScenarioError, match="did you mean 'time'"):
        load_scenario(_write(tmp_path, GOOD.replace("[time]", "[tim]")))
    with pytest.raises(ScenarioError, match="cannot read scenario"):
        load_scenario(tmp_path / "missing.toml")


def _samples_csv(path: Path, t: np.ndarray, values: np.ndarray, name: str = "joint_1") -> None:
    path.write_text("t," + name + "\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(t, values)))


def test_csv_joint_reproduces_a_smooth_motion_and_its_torques(tmp_path):
    """Samples of 0.3 sin(2t) every 0.01 s: the spline's derivatives and the torques match the exact motion."""
    t = np.arange(0, 2.0 + 1e-9, 0.01)
    _samples_csv(tmp_path / "log.csv", t, 0.3 * np.sin(2 * t))
    text = GOOD.replace("duration = 1.0", "duration = 2.0") + '[joints.joint_1]\ntype = "csv"\nfile = "log.csv"\n'
    scenario = load_scenario(_write(tmp_path, text))
    m = scenario.motion()
    inner = (m.t > 0.1) & (m.t < 1.9)  # away from the not-a-knot ends
    np.testing.assert_allclose(m.q_dot[inner, 3], 0.6 * np.cos(2 * m.t[inner]), atol=1e-8)
    np.testing.assert_allclose(m.q_ddot[inner, 3], -1.2 * np.sin(2 * m.t[inner]), atol=1e-6)
    exact = GOOD.replace("duration = 1.0", "duration = 2.0")
    reference = load_scenario(_write(tmp_path, exact))
    ref_motion = reference.motion()
    from mobman.motion import Motion

    q, qd, qdd = ref_motion.q.copy(), ref_motion.q_dot.copy(), ref_motion.q_ddot.copy()
    q[:, 3], qd[:, 3], qdd[:, 3] = 0.3 * np.sin(2 * m.t), 0.6 * np.cos(2 * m.t), -1.2 * np.sin(2 * m.t)
    exact_tau = torques(reference.robot, Motion(m.t, q, qd, qdd, ref_motion.joint_jerk)).tau
    np.testing.assert_allclose(torques(scenario.robot, m).tau[inner], exact_tau[inner], atol=1e-5)


def test_smoothing_damps_noise_in_the_torques(tmp_path, rng):
    t = np.arange(0, 2.0 + 1e-9, 0.01)
    noisy = 0.3 * np.sin(2 * t) + rng.normal(0, 1e-4, t.size)
    _samples_csv(tmp_path / "log.csv", t, noisy)
    base = GOOD.replace("duration = 1.0", "duration = 2.0") + '[joints.joint_1]\ntype = "csv"\nfile = "log.csv"\n'
    rough = load_scenario(_write(tmp_path, base))
    smooth = load_scenario(_write(tmp_path, base + "smoothing = 1e-4\n"))
    exact = -1.2 * np.sin(2 * rough.t)
    err_rough = np.std(rough.motion().q_ddot[2:-2, 3] - exact[2:-2])
    err_smooth = np.std(smooth.motion().q_ddot[2:-2, 3] - exact[2:-2])
    assert err_smooth < err_rough / 10, (err_rough, err_smooth)


@pytest.mark.parametrize(
    "content, message",
    [
        ("t,other\n0,0\n", "lacks the column(s) joint_1"),
        ("t,joint_1\n" + "".join(f"{k * 0.1},0\n" for k in (0, 1, 2, 2, 3, 4, 5)), "times must increase strictly"),
        ("t,joint_1\n" + "".join(f"{k * 0.1},{'nan' if k == 3 else 0}\n" for k in range(8)), "not finite at t=0.3"),
        ("t,joint_1\n0,0\n0.1,0\n", "needs at least 6 samples"),
    ],
)
def test_bad_csv_samples_are_named(tmp_path, content, message):
    (tmp_path / "log.csv").write_text(content)
    text = GOOD + '[joints.joint_1]\ntype = "csv"\nfile = "log.csv"\n'
    with pytest.raises(MobmanError, match=re.escape(message)):
        load_scenario(_write(tmp_path, text)).motion()


def test_waypoints_platform_is_feasible(tmp_path):
    text = GOOD.replace('type = "path"\nx = [0.0, 0.1]\ny = [0.0, 0.1]\n',
                        'type = "waypoints"\npoints = [[0, 0, 0], [0.5, 0.1, 0.05], [1.0, 0.2, 0.2]]\n')  # fmt: skip
    scenario = load_scenario(_write(tmp_path, text))
    m = scenario.motion()
    assert m.q[-1, 0] == pytest.approx(0.2, abs=1e-12) and m.q[-1, 1] == pytest.approx(0.2, abs=1e-12)
    np.testing.assert_allclose(m.q_dot[[0, -1], :2], 0.0, atol=1e-12)  # at rest at both ends
    assert np.max(np.abs(torques(scenario.robot, m).residual)) < 1e-9
    bad = text.replace("[1.0, 0.2, 0.2]", "[0.4, 0.2, 0.2]")
    with pytest.raises(MobmanError, match="waypoint times must increase strictly"):
        load_scenario(_write(tmp_path, bad))


def test_outputs_and_heading_options(tmp_path):
    text = (
        'robot = "paper"\n[time]\nduration = 1.0\ndt = 0.1\n[platform]\ntype = "unicycle"\nspeed = [0.2]\n'
        "heading = [0.3, 0.0, 0.5]\n[outputs]\nfigures = false\nanimation = false\n"
    )
    path = _write(tmp_path, text)
    scenario = load_scenario(path)
    m = scenario.motion()
    np.testing.assert_allclose(m.q[:, 2], 0.3 + 0.5 * m.t**2, atol=1e-12)  # the heading as given
    assert main(["torques", str(path), "--out", str(tmp_path / "o")]) == 0
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == [
        ".mobman-output",
        "index.html",
        "result.csv",
        "result.json",
        "summary.txt",
    ]
    with pytest.raises(ScenarioError, match="outputs.figures must be true or false, got 'yes'"):
        load_scenario(_write(tmp_path, text.replace("figures = false", 'figures = "yes"')))
    with pytest.raises(ScenarioError, match="either heading or turn_rate"):
        load_scenario(_write(tmp_path, text.replace("speed = [0.2]", "speed = [0.2]\nturn_rate = [0.1]")))


def test_a_joint_without_limits_is_said_with_how_to_lock_it(tmp_path):
    """HSR's bumpers are revolute joints with effort and velocity 0 and no transmission: the warning that they
    are unchecked says to name them passive, and naming them so leaves no warning."""
    import warnings as w

    from tests.support.urdfs import joint, link, robot_text, wheel, write

    ball = link("ball", '<geometry><sphere radius="0.03"/></geometry>') + joint(
        "ball_joint", "base_link", "ball", "-0.3 0 0.03", kind="fixed")
    bumper = link("bumper_link") + joint("bumper_joint", "base_link", "bumper_link", "0.3 0 0.1", kind="revolute",
                                         extra='<limit effort="0" lower="0" upper="0" velocity="0"/>')  # fmt: skip
    urdf = write(tmp_path, robot_text(wheel("left"), wheel("right"), ball, bumper))
    text = f'robot = "{urdf}"\n[time]\nduration = 0.2\ndt = 0.1\n'
    (tmp_path / "s.toml").write_text(text)
    with w.catch_warnings():
        w.simplefilter("ignore")
        said = load_scenario(tmp_path / "s.toml").warnings
    assert any("no effort limit: bumper_joint" in x and "name passive the joints no motor drives" in x for x in said)
    (tmp_path / "p.toml").write_text(text.replace("[time]", 'passive = ["bumper_joint"]\n[time]'))
    with w.catch_warnings():
        w.simplefilter("ignore")
        assert not any("no effort limit" in x for x in load_scenario(tmp_path / "p.toml").warnings)


def test_wheels_without_limits_are_said_without_the_passive_way_out(tmp_path):
    """TurtleBot3's wheels give no limits: the warning asks for [limits] and does not offer to name them passive
    (a wheel's motor drives the base; naming it passive is refused)."""
    import warnings as w

    from tests.support.urdfs import joint, link, robot_text, wheel, write

    ball = link("ball", '<geometry><sphere radius="0.03"/></geometry>') + joint(
        "ball_joint", "base_link", "ball", "-0.3 0 0.03", kind="fixed")
    text = robot_text(wheel("left"), wheel("right"), ball).replace('<limit effort="10" velocity="20"/>', "")
    urdf = write(tmp_path, text)
    (tmp_path / "s.toml").write_text(f'robot = "{urdf}"\n[time]\nduration = 0.2\ndt = 0.1\n')
    with w.catch_warnings():
        w.simplefilter("ignore")
        said = [x for x in load_scenario(tmp_path / "s.toml").warnings if "no effort limit" in x]
    assert len(said) == 1 and "wheel_left_joint, wheel_right_joint" in said[0] and "give them in [limits]" in said[0]
    assert "name passive" not in said[0]
