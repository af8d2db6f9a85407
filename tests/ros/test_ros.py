"""ROS 2 in and out: bags written from known motions read back; trajectories exported and re-read; refusals."""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mobman.dynamics.inverse import torques
from mobman.errors import ScenarioError, TrajectoryError
from mobman.files.scenario import load_scenario
from mobman.ros.compare import best_offset, compare_efforts
from mobman.ros.interpolation import PointTrajectory
from mobman.ros.recording import BagSource, load_recording
from mobman.ros.resample import Smoothing, clean_stamps
from mobman.ros.run import run_bag
from tests.support.cli_run import run_here
from tests.support.ros_bags import run_messages, write_run_bag
from tests.support.scenarios import QUIET, example_scenario

ROOT = Path(__file__).resolve().parents[2]
ARC = ROOT / "examples" / "tiago_arc.toml"
INTERIOR = 0.3
"""The motion is compared on [INTERIOR, T - INTERIOR] [s] for the tight bands: the bag ends where the run does,
and there the ends are continued by a local fit (resample.PAD)."""


@pytest.fixture(scope="module")
def arc():
    scenario = load_scenario(ARC)
    return scenario, torques(scenario.robot, scenario.motion())


def _read(path, robot, **options):
    return load_recording(BagSource(path, **options), robot)


def _truth(scenario, recording):
    return scenario.motion(recording.t, check=False)


@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
def test_a_clean_bag_gives_back_the_motion_and_its_efforts(tmp_path, arc, storage):
    """Positions to 1e-4, rates to 2e-3 /s, accelerations to 0.05 /s^2 inside; the
    effort differences' RMS within 0.2 % of each actuator's peak effort, their peak within 1 % (at the run's ends)."""
    scenario, result = arc
    bag = write_run_bag(tmp_path / "run", scenario.robot, result, storage)
    recording = _read(bag, scenario.robot)
    assert recording.t[0] == 0.0 and recording.t[-1] == pytest.approx(4.0)
    truth = _truth(scenario, recording)
    run = run_bag(recording)
    got = run.result.motion
    inside = (got.t > INTERIOR) & (got.t < got.t[-1] - INTERIOR)
    assert np.max(np.abs(got.q - truth.q)) < 1e-4
    assert np.max(np.abs(got.q_dot - truth.q_dot)[inside]) < 2e-3
    assert np.max(np.abs(got.q_ddot - truth.q_ddot)[inside]) < 0.05
    # the bag carries the model's efforts: measured - model vanishes within the smoothing's band
    peaks = np.max(np.abs(result.tau), axis=0)
    for row in run.comparison:
        k = scenario.robot.actuators.index(row.name)
        assert row.rms <= 2e-3 * peaks[k] + 1e-4, row
        assert row.peak <= 1e-2 * peaks[k] + 1e-4, row
        if peaks[k] > 0.1:
            assert row.correlation > 0.9999, row
            assert abs(row.offset) < 1e-3, row
    assert len(run.comparison) == len(scenario.robot.actuators)
    assert run.encoders is not None and not run.encoders.slips
    assert run.summary.residual < 1e-3  # the logged odometry rolls without sliding
    assert "lam by cross-validation" in run.summary.text


def test_noise_and_a_short_gap_keep_the_efforts_in_band(tmp_path, arc):
    """Position noise 1e-4 (rad, m), effort noise 0.05 N m, 0.1 s without messages: efforts within 3 % of each
    peak plus 0.3 N m; the effort table's RMS is at least half the effort noise (0.05) and at most 1.5 times the
    quadrature sum of that noise and the model's own RMS error under the position noise (independent errors)."""
    scenario, result = arc
    bag = write_run_bag(tmp_path / "noisy", scenario.robot, result, "mcap", noise=1e-4, effort_noise=0.05,
                        gaps=[(1.5, 1.6)], rng=np.random.default_rng(7))  # fmt: skip
    recording = _read(bag, scenario.robot)
    assert any("gap" in n for n in recording.notes)
    run = run_bag(recording)
    peaks = np.max(np.abs(result.tau), axis=0)
    model = torques(scenario.robot, _truth(scenario, recording)).tau
    inside = (recording.t > INTERIOR) & (recording.t < recording.t[-1] - INTERIOR)
    error = np.max(np.abs(run.result.tau - model)[inside], axis=0)
    assert np.all(error <= 0.03 * peaks + 0.3), error
    for row in run.comparison:
        k = scenario.robot.actuators.index(row.name)
        smoothing = np.sqrt(np.mean((run.result.tau[:, k] - model[:, k]) ** 2))  # the model's own error
        assert 0.5 * 0.05 <= row.rms <= 1.5 * np.hypot(0.05, smoothing), row


def test_savitzky_golay_gives_back_the_motion(tmp_path, arc):
    scenario, result = arc
    bag = write_run_bag(tmp_path / "run", scenario.robot, result)
    recording = _read(bag, scenario.robot, smoothing=Smoothing("savgol", window=0.2))
    truth = _truth(scenario, recording)
    got = run_bag(recording).result.motion
    inside = (got.t > INTERIOR) & (got.t < got.t[-1] - INTERIOR)
    assert np.max(np.abs(got.q - truth.q)[inside]) < 1e-4
    assert np.max(np.abs(got.q_ddot - truth.q_ddot)[inside]) < 0.1
    assert any("window 11 samples" in n for n in recording.notes)


def test_odometry_from_tf_gives_the_same_motion(tmp_path, arc):
    scenario, result = arc
    bag = write_run_bag(tmp_path / "tf", scenario.robot, result, tf=True)
    recording = _read(bag, scenario.robot)
    assert any("from /tf" in n for n in recording.notes)
    assert np.max(np.abs(_truth(scenario, recording).q[:, :3] - recording.platform.at(recording.t)[0])) < 1e-4


def test_a_slipping_wheel_and_a_sliding_base_are_shown(tmp_path, arc):
    scenario, result = arc
    bag = write_run_bag(tmp_path / "slip", scenario.robot, result, wheel_scale=(1.1, 1.0))
    run = run_bag(_read(bag, scenario.robot))
    assert run.encoders.slips and run.encoders.wheel == "left"
    # the encoder's 10 % excess: r * 0.1 * the left wheel's peak rate
    expected = scenario.robot.wheels[0].radius * 0.1 * np.max(np.abs(result.wheel_rate[:, 0]))
    assert run.encoders.difference == pytest.approx(expected, rel=0.05)
    assert any("WHEELS SLIP" in w for w in run.summary.warnings)
    bag = write_run_bag(tmp_path / "slide", scenario.robot, result, lateral=0.05)
    run = run_bag(_read(bag, scenario.robot))
    assert run.summary.slips and run.summary.residual == pytest.approx(0.05, rel=0.05)


def test_stamps_out_of_order_and_repeated_are_handled():
    t = np.arange(10) * 0.1
    received = t + 5.0
    stamps = t.copy()
    stamps[[3, 4]] = stamps[[4, 3]]
    stamps = np.insert(stamps, 6, stamps[5])
    received = np.insert(received, 6, received[5])
    checked = clean_stamps("/joint_states", stamps, received)
    assert np.array_equal(checked.t, t)
    assert any("out of order" in n for n in checked.notes) and any("repeated" in n for n in checked.notes)


def _cli(*argv):
    """``mobman ARGV`` in this process: its status and output (a traceback fails the test, as it would a user)."""
    return run_here(*argv)


def _process(*argv):
    """``python -m mobman ARGV`` in a fresh interpreter (the smoke test of ``torques --bag``)."""
    return subprocess.run([sys.executable, "-m", "mobman", *map(str, argv)], capture_output=True, text=True,
                          cwd=ROOT, timeout=600)  # fmt: skip


def _refused(proc, *words):
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("mobman: error: "), proc.stderr
    for word in words:
        assert word in lines[0], lines[0]


@pytest.mark.parametrize(
    "options, words",
    [
        ({"odom_topic": "/wheel_odom"}, ("no topic /odom", "/wheel_odom (nav_msgs/msg/Odometry)")),
        ({"extra_joints": ["gripper_finger_joint"]}, ("'gripper_finger_joint'", "--ignore-joint")),
        ({"stamp_shift": lambda t: 3.0 if t >= 2.0 else 0.0}, ("/odom: the clock jumps forward 3 s", "bag time 2 s")),
        ({"time_shift": lambda t: 10.0 if t >= 2.0 else 0.0}, ("no message for 10.0", "after t=1.98")),
        ({"drop_joints": ["arm_4_joint"], "extra_joints": []}, ()),
    ],
    ids=["no topic", "joint not in the URDF", "clock jump", "10-second gap", "joint never given"],
)
def test_bad_bags_are_refused_in_one_line(tmp_path, arc, options, words):
    scenario, result = arc
    bag = write_run_bag(tmp_path / "bad", scenario.robot, result, **options)
    proc = _cli("torques", "--bag", bag, "--robot", "tiago_no_hand", "--out", tmp_path / "out")
    if not words:  # a joint never recorded is held at 0, with a warning
        assert proc.returncode == 0, proc.stderr
        assert "never gives joint 'arm_4_joint'" in proc.stderr
        return
    _refused(proc, *words)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("damage", ["nan position", "one position fewer"])
def test_a_broken_joint_state_is_refused_naming_its_time(tmp_path, arc, damage):
    from mobman.ros.bag import write_bag

    scenario, result = arc
    messages = run_messages(scenario.robot, result)
    joint_states = [m for m in messages if m.msgtype == "sensor_msgs/msg/JointState"]
    broken = joint_states[len(joint_states) // 2].message
    if damage == "nan position":
        broken.position[0] = np.nan
        words = ("is nan", "not finite")
    else:
        broken.position = broken.position[:-1]
        words = ("names", "positions", "one position per name")
    write_bag(tmp_path / "broken", messages)
    proc = _cli("torques", "--bag", tmp_path / "broken", "--robot", "tiago_no_hand", "--out", tmp_path / "out")
    _refused(proc, *words)
    assert not (tmp_path / "out").exists()


def test_a_bag_that_cannot_be_written_is_one_line(tmp_path, arc_export):
    (tmp_path / "a_file").write_text("x")
    result = arc_export / "arc" / "result.csv"
    proc = _cli("export", result, "--out", tmp_path / "a_file" / "bag", "--format", "sqlite3")
    _refused(proc, "cannot write the bag")


@pytest.mark.parametrize("name, fmt, says", [
    ("plan.yaml", "sqlite3", "ends in .yaml, a YAML file's name, but --format sqlite3 writes a sqlite3 bag directory"),
    ("plan.mcap", "sqlite3", "ends in .mcap, an MCAP file's name, but --format sqlite3"),
    ("plan.db3", "yaml", "ends in .db3, a SQLite file's name, but --format yaml writes a directory of YAML files"),
])  # fmt: skip
def test_an_output_named_as_another_storage_is_refused(tmp_path, arc_export, name, fmt, says):
    """`--out plan.yaml` without --format yaml was a SQLite bag directory called plan.yaml, exit 0."""
    result = arc_export / "arc" / "result.csv"
    proc = _cli("export", result, "--out", tmp_path / name, "--format", fmt)
    _refused(proc, says, f"give --format {name.split('.')[1].replace('db3', 'sqlite3')}")
    assert not (tmp_path / name).exists()


def test_a_window_after_a_long_gap_is_read(tmp_path, arc):
    """The 10-second pause after t = 2 s is refused in the whole run, not in a window after it."""
    scenario, result = arc
    bag = write_run_bag(tmp_path / "pause", scenario.robot, result, time_shift=lambda t: 10.0 if t >= 2.0 else 0.0)
    with pytest.raises(TrajectoryError, match="no message for 10.0"):
        _read(bag, scenario.robot)
    recording = _read(bag, scenario.robot, start=12.5)
    assert recording.window == (12.5, pytest.approx(14.0))
    truth = scenario.motion(recording.t + 2.5, check=False)
    assert np.max(np.abs(recording.platform.at(recording.t)[0] - truth.q[:, :3])) < 1e-4


def test_a_joint_that_appears_late_is_refused(tmp_path, arc):
    scenario, result = arc
    first = write_run_bag(tmp_path / "late", scenario.robot, result)
    robot = scenario.robot
    # arm_4_joint only from t = 1 s: a second bag whose JointState leaves it out before then
    from mobman.ros.bag import write_bag

    early = [m for m in run_messages(robot, result, drop_joints=["arm_4_joint"]) if m.time - 1.7e9 < 1.0]
    rest = [m for m in run_messages(robot, result) if m.time - 1.7e9 >= 1.0]
    write_bag(tmp_path / "late2", early + rest)
    with pytest.raises(TrajectoryError, match=r"arm_4_joint\) ?: first appears at t=1 s"):
        _read(tmp_path / "late2", robot)
    assert _read(tmp_path / "late2", robot, start=1.0).window[0] == 1.0
    del first


def test_torques_bag_writes_the_scenario_files_and_the_comparison(tmp_path, arc):
    scenario, result = arc
    bag = write_run_bag(tmp_path / "run", scenario.robot, result, "mcap")
    proc = _process("torques", "--bag", bag, "--robot", "tiago_no_hand", "--out", tmp_path / "out")
    assert proc.returncode == 0, proc.stderr
    out = tmp_path / "out"
    for name in ("result.csv", "result.json", "summary.txt", "index.html", "effort_comparison.csv",
                 "measured_effort.png", "ground_contact.png"):  # fmt: skip
        assert (out / name).is_file(), name
    page = (out / "index.html").read_text()
    assert "measured_effort.png" in page and "Measured effort against the model" in page and "wheel_left_joint" in page
    assert "measured effort against the model's" in (out / "summary.txt").read_text()
    # the same through a scenario's [source] table
    # (the result file is compared: no figures, no animation, whose pages the first run checked)
    (tmp_path / "run.toml").write_text('robot = "tiago_no_hand"\n[source]\nbag = "run"\nsmoothing = "spline"\n'
                                       "[outputs]\nfigures = false\nanimation = false\n")  # fmt: skip
    proc = _cli("torques", tmp_path / "run.toml", "--out", tmp_path / "out2")
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "out2" / "result.csv").read_text() == (out / "result.csv").read_text()


def test_ros2_control_interpolation():
    """Quintic with p, v, a; cubic with p, v; linear with p: each meets its end values (closed forms)."""
    t = np.array([0.0, 0.4, 1.0])
    p = np.array([[0.0], [0.3], [-0.2]])
    v = np.array([[0.1], [0.5], [0.0]])
    a = np.array([[0.0], [-1.0], [2.0]])
    for given, degree in (((v, a), 5), ((v, None), 3), ((None, None), 1)):
        traj = PointTrajectory(t, p, *given)
        for i in range(2):
            h = t[i + 1] - t[i]
            tau = np.linspace(0, h, 9)[1:-1]
            pos = traj.at(t[i] + tau)[0][:, 0]
            ends = traj.at([t[i], t[i + 1] - 1e-12])
            assert ends[0][0, 0] == p[i, 0] and ends[0][1, 0] == pytest.approx(p[i + 1, 0], abs=1e-9)
            if given[0] is not None:
                assert ends[1][0, 0] == v[i, 0] and ends[1][1, 0] == pytest.approx(v[i + 1, 0], abs=1e-9)
            if given[1] is not None:
                assert ends[2][0, 0] == a[i, 0] and ends[2][1, 0] == pytest.approx(a[i + 1, 0], abs=1e-9)
            fit = np.polynomial.Polynomial.fit(tau, pos, degree)  # the segment is a polynomial of that degree
            assert np.max(np.abs(fit(tau) - pos)) < 1e-12
            if degree > 1:
                lower = np.polynomial.Polynomial.fit(tau, pos, degree - 1)
                assert np.max(np.abs(lower(tau) - pos)) > 1e-6


def test_best_offset_finds_a_known_delay():
    t = np.arange(0, 4, 0.01)
    model = np.sin(2 * t) + 0.3 * np.sin(5 * t)
    measured = np.sin(2 * (t - 0.037)) + 0.3 * np.sin(5 * (t - 0.037))
    assert best_offset(t, measured, model) == pytest.approx(0.037, abs=1e-3)
    rows = compare_efforts(t, {"j": measured}, model[:, None], ["j"], ["N m"])
    assert rows[0].rms == pytest.approx(np.sqrt(np.mean((measured - model) ** 2)))


@pytest.fixture(scope="module")
def retimed(tmp_path_factory):
    folder = tmp_path_factory.mktemp("retime")
    out = folder / "retimed"
    assert _cli("retime", example_scenario(folder, ARC.name), "--out", out).returncode == 0  # no figures: unused
    return out / "result.csv"


@pytest.mark.parametrize("fmt", ["yaml", "sqlite3", "mcap"])
def test_a_retimed_motion_exported_and_read_back_is_the_same_to_1e9(tmp_path, retimed, fmt):
    """mobman retime -> mobman export -> a [trajectory] scenario: times, p, v, a at the points to 1e-9."""
    from mobman.files.results import read_csv
    from mobman.ros.scenario import load_any_scenario

    out = tmp_path / ("yaml" if fmt == "yaml" else "bag")
    proc = _cli("export", retimed, "--out", out, "--format", fmt)
    assert proc.returncode == 0, proc.stderr
    file = "yaml/joint_trajectory.yaml" if fmt == "yaml" else "bag"
    (tmp_path / "back.toml").write_text(f'robot = "tiago_no_hand"\n[trajectory]\nfile = "{file}"\n' + QUIET)
    scenario, _ = load_any_scenario(tmp_path / "back.toml")
    from mobman.ros.trajectory import read_joint_trajectory

    points = read_joint_trajectory(tmp_path / file)
    names = scenario.robot.arm_joints
    columns = read_csv(retimed,
                       ("t", *names, *(f"{n}_dot" for n in names), *(f"{n}_ddot" for n in names)))  # fmt: skip
    assert np.max(np.abs(points.t - columns["t"])) <= 1e-9
    motion = scenario.motion(points.t)
    for k, name in enumerate(names):
        assert np.max(np.abs(motion.q[:, 3 + k] - columns[name])) <= 1e-9
        assert np.max(np.abs(motion.q_dot[:, 3 + k] - columns[f"{name}_dot"])) <= 1e-9
        assert np.max(np.abs(motion.q_ddot[:, 3 + k] - columns[f"{name}_ddot"])) <= 1e-9
    if fmt == "yaml":
        assert _cli("torques", tmp_path / "back.toml", "--out", tmp_path / "back").returncode == 0


def test_trajectory_refusals(tmp_path):
    from mobman.ros.scenario import load_any_scenario

    doc = {"joint_names": ["arm_1_joint"], "points": [
        {"positions": [0.0], "time_from_start": {"sec": 0, "nanosec": 0}},
        {"positions": [0.5], "time_from_start": {"sec": 1, "nanosec": 0}}]}  # fmt: skip
    import yaml

    (tmp_path / "p.yaml").write_text(yaml.safe_dump(doc))
    (tmp_path / "s.toml").write_text('robot = "tiago_no_hand"\n[trajectory]\nfile = "p.yaml"\n')
    with pytest.raises(ScenarioError, match="positions only"):
        load_any_scenario(tmp_path / "s.toml")
    doc["joint_names"] = ["gripper_joint"]
    (tmp_path / "p.yaml").write_text(yaml.safe_dump(doc))
    with pytest.raises(ScenarioError, match="'gripper_joint' is not an actuated arm joint"):
        load_any_scenario(tmp_path / "s.toml")


def test_without_rosbags_a_bag_is_a_dependency_error(tmp_path, monkeypatch):
    from mobman.errors import DependencyError
    from mobman.ros.bag import bag_topics

    monkeypatch.setitem(sys.modules, "rosbags", None)
    with pytest.raises(DependencyError, match=r"pip install 'mobman\[ros\]'"):
        bag_topics(tmp_path)


def test_help_does_not_import_rosbags():
    code = "import sys; from mobman.cli import main\n"
    code += "try:\n    main(['torques', '--help'])\nexcept SystemExit:\n    pass\n"
    code += "assert not any(m.startswith('rosbags') or m == 'yaml' for m in sys.modules), 'imported'"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert proc.returncode == 0, proc.stderr


del dataclasses, math


@pytest.fixture(scope="module")
def arc_export(tmp_path_factory):
    """mobman torques on TIAGo's arc, exported as YAML."""
    root = tmp_path_factory.mktemp("arc")
    assert _cli("torques", example_scenario(root, ARC.name), "--out", root / "arc").returncode == 0  # no figures
    assert _cli("export", root / "arc" / "result.csv", "--out", root / "yaml", "--format", "yaml").returncode == 0
    return root


@pytest.mark.parametrize("kind, file, pose_tol, rate_tol", [
    ("twist", "cmd_vel.yaml", 1e-6, 1e-5),
    ("ros_path", "plan.yaml", 1e-12, 1e-4),
])  # fmt: skip
def test_a_base_motion_exported_and_read_back(arc_export, kind, file, pose_tol, rate_tol):
    """The arc's platform through /cmd_vel (a unicycle integrated from cubic u, w) or /plan (cubic poses):
    the pose at the samples within pose_tol [m, rad], its rates within rate_tol; the twists keep it rolling."""
    from mobman.files.results import read_csv
    from mobman.ros.scenario import load_any_scenario

    root = arc_export
    (root / f"{kind}.toml").write_text(
        f'robot = "tiago_no_hand"\n[trajectory]\nfile = "yaml/joint_trajectory.yaml"\n'
        f'[platform]\ntype = "{kind}"\nfile = "yaml/{file}"\n'
    )
    scenario, _ = load_any_scenario(root / f"{kind}.toml")
    names = ("x_F", "y_F", "phi")
    columns = read_csv(root / "arc" / "result.csv", ("t", *names, *(f"{n}_dot" for n in names)))
    motion = scenario.motion(columns["t"])
    for k, name in enumerate(names):
        assert np.max(np.abs(motion.q[:, k] - columns[name])) < pose_tol, name
        assert np.max(np.abs(motion.q_dot[:, k] - columns[f"{name}_dot"])) < rate_tol, name
    result = torques(scenario.robot, motion)
    if kind == "twist":
        assert result.max_residual[0] < 1e-12


def test_a_path_without_times_and_a_sideways_twist_are_refused(tmp_path):
    import yaml

    from mobman.ros.scenario import load_any_scenario

    pose = {"header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": "odom"},
            "pose": {"position": {"x": 0.0, "y": 0.0, "z": 0.0},
                     "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}}  # fmt: skip
    (tmp_path / "plan.yaml").write_text(yaml.safe_dump({"header": pose["header"], "poses": [pose] * 5}))
    (tmp_path / "s.toml").write_text('robot = "tiago_no_hand"\n[platform]\ntype = "ros_path"\nfile = "plan.yaml"\n')
    with pytest.raises(ScenarioError, match="every pose has the stamp 0 s"):
        load_any_scenario(tmp_path / "s.toml")
    twists = [{"header": {"stamp": {"sec": i, "nanosec": 0}, "frame_id": ""},
               "twist": {"linear": {"x": 0.1, "y": 0.2 * (i == 2), "z": 0.0},
                         "angular": {"x": 0.0, "y": 0.0, "z": 0.0}}} for i in range(5)]  # fmt: skip
    (tmp_path / "cmd.yaml").write_text(yaml.safe_dump_all(twists))
    (tmp_path / "s.toml").write_text('robot = "tiago_no_hand"\n[platform]\ntype = "twist"\nfile = "cmd.yaml"\n')
    with pytest.raises(ScenarioError, match="message 2: linear.y = 0.2 m/s"):
        load_any_scenario(tmp_path / "s.toml")


def test_a_plan_profile_exported_as_a_joint_trajectory(tmp_path):
    """mobman plan --csv -> mobman export --joints: the profile's samples at its points to 1e-9."""
    from mobman.files.results import read_csv
    from mobman.ros.trajectory import read_joint_trajectory

    plan = ["plan", "--start", "0", "0.2", "--goal", "0.8", "1.2", "--jmax", "2", "--amax", "1", "--vmax", "0.6"]
    assert _cli(*plan, "--csv", tmp_path / "plan.csv").returncode == 0
    proc = _cli("export", tmp_path / "plan.csv", "--joints", "arm_1_joint", "arm_4_joint", "--out", tmp_path / "y",
                "--format", "yaml")  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in (tmp_path / "y").iterdir() if not p.name.startswith(".")) == ["joint_trajectory.yaml"]
    points = read_joint_trajectory(tmp_path / "y" / "joint_trajectory.yaml")
    columns = read_csv(tmp_path / "plan.csv", ("t", "axis_1", "axis_2_ddot"))
    assert points.joints == ("arm_1_joint", "arm_4_joint")
    assert np.max(np.abs(points.t - columns["t"])) <= 1e-9
    assert np.array_equal(points.positions[:, 0], columns["axis_1"])
    assert np.array_equal(points.accelerations[:, 1], columns["axis_2_ddot"])
    bad = _cli("export", tmp_path / "plan.csv", "--joints", "arm_1_joint", "--out", tmp_path / "z")
    _refused(bad, "2 axes", "--joints names 1")


def test_options_a_bag_would_not_use_are_refused(tmp_path, arc):
    """The attack's rerun (issue 24): options that changed nothing were taken with exit 0. A joint to leave out
    that the topic never names (a misspelling: the joint meant stays and is refused, or nothing was to be left
    out); a --base-frame where the platform topic is Odometry (its own child frame is used); a recorded run past
    --max-memory (it had no estimate)."""
    from mobman import memory
    from mobman.errors import BudgetError

    scenario, result = arc
    bag = write_run_bag(tmp_path / "run", scenario.robot, result)
    with pytest.raises(ScenarioError, match="joint 'arm_1_jiont' is to be left out .* never names it; did you mean"):
        _read(bag, scenario.robot, ignore=("arm_1_jiont",))
    with pytest.raises(ScenarioError, match="--base-frame.* is nav_msgs/Odometry, whose child frame is 'base_footp"):
        _read(bag, scenario.robot, base_frame="base_link")
    assert _read(bag, scenario.robot, base_frame="base_footprint").window[0] == 0.0  # its own frame: taken
    memory.set_limit(1024**2)
    try:
        with pytest.raises(BudgetError, match="the recorded run of tiago.*--max-memory"):
            _read(bag, scenario.robot)
    finally:
        memory.set_limit(None)


def test_a_recorded_mimic_follower_is_left_out_and_compared_with_its_leader(tmp_path):
    """A /joint_states that names a <mimic> follower (robot_state_publisher needs it: LoCoBot's right_finger,
    HSR's torso_lift_joint) was refused as 'not an actuated joint ... (a joint the URDF locks)'. It is left
    out, and the note gives its largest difference from multiplier x leader + offset: here the bag holds the
    follower at 0 while its leader stays at 0, against a coupling offset of 0.1 rad."""
    text = ARC.read_text() + '\n[couplings]\nhead_2_joint = { leader = "head_1_joint", offset = 0.1 }\n'
    (tmp_path / "coupled.toml").write_text(text)
    scenario = load_scenario(tmp_path / "coupled.toml")
    assert "head_2_joint" not in scenario.robot.arm_joints
    result = torques(scenario.robot, scenario.motion())
    bag = write_run_bag(tmp_path / "run", scenario.robot, result, extra_joints=["head_2_joint"])
    recording = _read(bag, scenario.robot)
    assert any("left out head_2_joint, which follows head_1_joint (couplings: 1 x head_1_joint + 0.1); the "
               "recording's head_2_joint differs from that by up to 0.1 rad" in n for n in recording.notes)  # fmt: skip
