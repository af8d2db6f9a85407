"""`mobman simulate` on every kind of result file: the paper's, TIAGo's, a scenario's, a URDF's given by path.

Checks against the plan, which inverse dynamics computed independently of
the simulator: replays follow it (open loop for the paper's planar arm,
tracked for TIAGo's 3-D arm under gravity), the open-loop TIAGo replay is
reported as diverging, saturation and slip are reported, and bad or
unbounded work is refused in one line.
"""

from __future__ import annotations

import json
import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest

from mobman import load_robot
from mobman.cli import main
from mobman.errors import SlipWarning
from mobman.files.output import write_directory
from mobman.files.results import csv_text, layout, read_csv, read_result, result_columns, result_files
from mobman.paper.study import run_paper_study

ROOT = Path(__file__).resolve().parents[2]
FOLLOW_TOL = 1e-3  # [m or rad]: the tracked TIAGo replay stays this close to the plan (the figure)
PAPER_TOL = 1e-6  # [m or rad]: the paper's poly7 file replayed open loop
RESIDUAL_TOL = 1e-9  # [m/s]
TRACK = ["--track", "400", "40", "--rtol", "1e-6", "--max-seconds", "1200"]  # a hang guard, not the default 120 s


def _scenario(base: Path, name: str, text: str) -> Path:
    """A copy of a scenario that writes no figures and no animation (the result files are the same)."""
    path = base / f"{name}.toml"
    path.write_text(text + "\n[outputs]\nfigures = false\nanimation = false\n")
    return path


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> Path:
    """Result files of the paper's study (both platforms), of both examples and of a URDF given by path."""
    base = tmp_path_factory.mktemp("results")
    robot = load_robot()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SlipWarning)  # the published platform slips: that file is wanted
        for platform in ("feasible", "published"):
            study = run_paper_study(dt=0.02, platform=platform, robot=robot)
            # What `mobman paper` writes for each trajectory (report.paper_files), without its figures.
            result = study.results["poly7"]
            write_directory(base / platform, result_files("poly7", robot, result_columns(result, layout(robot))))
    for name in ("tiago_arc", "paper"):
        scenario = _scenario(base, name, (ROOT / "examples" / f"{name}.toml").read_text())
        assert main(["torques", str(scenario), "--out", str(base / name)]) == 0
    # TIAGo without its URDF joint damping and friction, which steady an open-loop replay
    text = "joint_friction = false\n" + (ROOT / "examples" / "tiago_arc.toml").read_text()
    assert main(["torques", str(_scenario(base, "tiago_frictionless", text)), "--out", str(base / "frictionless")]) == 0
    text = (ROOT / "examples" / "paper.toml").read_text()
    text = text.replace('robot = "paper"', f'robot = "{ROOT / "urdf" / "paper_robot.urdf"}"')
    assert main(["torques", str(_scenario(base, "urdf", text.replace("duration = 3.5", "duration = 1.5"))),
                 "--out", str(base / "urdf")]) == 0  # fmt: skip
    return base


def _deviations(path: Path) -> dict[str, float]:
    cols = read_csv(path)
    return {name: float(np.max(np.abs(v))) for name, v in cols.items() if name.startswith("dev_")}


def test_paper_file_replays_open_loop(files, tmp_path, capsys):
    assert main(["simulate", str(files / "feasible" / "poly7.csv"), "--out", str(tmp_path / "sim")]) == 0
    out = capsys.readouterr().out
    assert "the open-loop replay follows the plan: largest deviation" in out
    devs = _deviations(tmp_path / "sim" / "simulated.csv")
    # The spline through 0.02 s torque samples of a 7th-order motion keeps the replay within 1e-6.
    for name in ("dev_x_F", "dev_y_F", "dev_phi", "dev_theta_1", "dev_theta_2", "dev_theta_l", "dev_theta_r"):
        assert devs[name] < PAPER_TOL, name
    cols = read_csv(tmp_path / "sim" / "simulated.csv")
    assert np.max(np.abs(cols["residual"])) < RESIDUAL_TOL
    side = json.loads((tmp_path / "sim" / "simulated.json").read_text())
    assert side["robot"]["kind"] == "paper"
    assert side["columns"]["dev_theta_1"]["unit"] == "rad" and side["columns"]["kinetic_energy"]["unit"] == "J"
    assert side["columns"]["tau_1"] == {"unit": "N m", "joint": "joint_1"}
    assert (tmp_path / "sim" / "summary.txt").read_text().startswith("simulated 3.5 s")
    # The output is itself a result file: it reads back with its robot.
    again = read_result(tmp_path / "sim" / "simulated.csv")
    assert again.robot.params is not None and "dev_x_F" in again.columns


def test_tiago_tracked_replay_stays_on_the_plan(files, tmp_path, capsys):
    assert main(["simulate", str(files / "tiago_arc" / "result.csv"), "--out", str(tmp_path / "sim"), *TRACK]) == 0
    out = capsys.readouterr().out
    assert "the tracked replay follows the plan" in out
    assert "kp [SI]" in out and "largest |feedback|" in out  # the per-actuator table
    devs = _deviations(tmp_path / "sim" / "simulated.csv")
    assert len(devs) == 3 + 10 + 2  # platform, TIAGo's ten arm/torso/head joints, both wheel angles
    worst = max(devs, key=devs.get)
    assert devs[worst] < FOLLOW_TOL, f"{worst} deviates by {devs[worst]:.3g}"
    cols = read_csv(tmp_path / "sim" / "simulated.csv")
    feedback = [c for c in cols if c.startswith("feedback_")]
    assert len(feedback) == 12 and max(np.max(np.abs(cols[c])) for c in feedback) > 0
    assert np.max(np.abs(cols["wheel_residual"])) < RESIDUAL_TOL
    side = json.loads((tmp_path / "sim" / "simulated.json").read_text())
    assert side["columns"]["feedback_tau_torso_lift_joint"] == {"unit": "N", "joint": "torso_lift_joint"}
    assert side["columns"]["dev_torso_lift_joint"]["unit"] == "m"


def test_tiago_open_loop_replay_is_reported_as_diverging(files, tmp_path, capsys):
    src = files / "frictionless" / "result.csv"
    assert main(["simulate", str(src), "--out", str(tmp_path / "sim"), "--rtol", "1e-6"]) == 0
    err = capsys.readouterr().err
    line = next(x for x in err.splitlines() if "diverges" in x)
    assert line.startswith("warning: the open-loop replay diverges from the plan: largest deviation ")
    assert "replay with --track KP KD" in line
    value = float(line.split("largest deviation ")[1].split()[0])
    assert value > FOLLOW_TOL
    # The figure printed is the file's: its largest dev_ column, at the time named.
    devs = _deviations(tmp_path / "sim" / "simulated.csv")
    assert value == pytest.approx(max(v for k, v in devs.items() if k not in ("dev_theta_l", "dev_theta_r")), rel=1e-2)
    assert "diverges" in (tmp_path / "sim" / "summary.txt").read_text()


@pytest.mark.parametrize("kind", ["paper", "urdf"])
def test_scenario_results_replay(files, tmp_path, capsys, kind):
    assert main(["simulate", str(files / kind / "result.csv"), "--out", str(tmp_path / "sim"), *TRACK]) == 0
    assert "the tracked replay follows the plan" in capsys.readouterr().out
    devs = _deviations(tmp_path / "sim" / "simulated.csv")
    assert max(devs.values()) < FOLLOW_TOL
    names = "joint_1" if kind == "urdf" else "theta_1"  # a URDF by path has its joints' names
    assert f"dev_{names}" in devs


def test_robot_option_replaces_the_sidecar(files, tmp_path, capsys):
    csv = tmp_path / "bare.csv"
    shutil.copy(files / "urdf" / "result.csv", csv)  # no sidecar beside it
    assert main(["simulate", str(csv), "--out", str(tmp_path / "a")]) == 2
    assert "has no sidecar bare.json naming its robot; give the robot with --robot" in capsys.readouterr().err
    urdf = str(ROOT / "urdf" / "paper_robot.urdf")
    assert main(["simulate", str(csv), "--out", str(tmp_path / "b"), "--robot", urdf, *TRACK]) == 0
    assert "follows the plan" in capsys.readouterr().out
    assert json.loads((tmp_path / "b" / "simulated.json").read_text())["robot"]["kind"] == "urdf"
    # The paper's robot names its columns theta_1...: this file does not fit it.
    assert main(["simulate", str(csv), "--out", str(tmp_path / "c"), "--robot", "paper"]) == 2
    assert "lacks the column(s) theta_1" in capsys.readouterr().err
    assert not (tmp_path / "c").exists()


def _cut(src: Path, dst: Path, rows: int, scale: float = 1.0, t_end: float | None = None) -> Path:
    """The first ``rows`` of a result file (efforts times ``scale``, last time ``t_end``), with its sidecar."""
    cols = read_csv(src)
    doc = json.loads(src.with_suffix(".json").read_text())
    cut = {k: v[:rows].copy() for k, v in cols.items()}
    for name in doc["efforts"]:
        cut[name] *= scale
    if t_end is not None:
        cut["t"][-1] = t_end
    dst.write_text(csv_text(cut))
    dst.with_suffix(".json").write_text(json.dumps(doc))
    return dst


def test_saturation_says_what_was_clipped(files, tmp_path, capsys):
    src = files / "feasible" / "poly7.csv"
    assert main(["simulate", str(src), "--out", str(tmp_path / "a"), "--saturate"]) == 0
    assert "saturation: no effort reached its URDF limit; nothing was clipped" in capsys.readouterr().out
    strong = _cut(src, tmp_path / "strong.csv", 26, scale=100.0)
    assert main(["simulate", str(strong), "--out", str(tmp_path / "b"), "--saturate", "--rtol", "1e-8"]) == 0
    out = capsys.readouterr().out
    cols = read_csv(strong)
    model = load_robot().model
    actuators = ("wheel_left_joint", "wheel_right_joint", "joint_1", "joint_2")
    effort = [float(model.effortLimit[model.joints[model.getJointId(a)].idx_v]) for a in actuators]
    limits = dict(zip(("tau_l", "tau_r", "tau_1", "tau_2"), effort))  # the URDF's <limit effort> [N m]
    for name, actuator in zip(limits, actuators):
        excess = np.abs(cols[name]) - limits[name]
        if excess.max() <= 0:
            assert f"saturated: {actuator}" not in out
            continue
        line = next(x for x in out.splitlines() if x.startswith(f"saturated: {actuator} "))
        # At the samples the spline is the file's value, so the largest excess is the file's own.
        assert f"clipped on {(excess > 0).sum()} of 26 samples" in line
        assert float(line.split("largest excess ")[1].split()[0]) == pytest.approx(excess.max(), rel=1e-3)
    sim = read_csv(tmp_path / "b" / "simulated.csv")
    assert np.max(np.abs(sim["tau_1"])) <= limits["tau_1"] + 1e-12
    np.testing.assert_allclose(sim["command_tau_1"], cols["tau_1"], rtol=1e-9)


def test_a_slipping_file_says_why_it_drifts(files, tmp_path, capsys):
    assert main(["simulate", str(files / "published" / "poly7.csv"), "--out", str(tmp_path / "a")]) == 0
    captured = capsys.readouterr()
    assert "hint: the planned motion makes the wheels slip (no-slip residual " in captured.out
    assert "the replay rolls without slipping, so it cannot follow that motion" in captured.out
    assert "diverges" in captured.err and "the planned motion slips: see the hint" in captured.err
    assert "--track" not in captured.err  # no controller can follow a motion that slips
    assert main(["simulate", str(files / "feasible" / "poly7.csv"), "--out", str(tmp_path / "b")]) == 0
    assert "hint:" not in capsys.readouterr().out


def test_unbounded_work_is_refused(files, tmp_path, capsys):
    src = files / "feasible" / "poly7.csv"
    long = _cut(src, tmp_path / "long.csv", 2, t_end=1e5)  # 2 rows spanning 1e5 s
    assert main(["simulate", str(long), "--out", str(tmp_path / "a"), "--max-evaluations", "2000",
                 "--allow-inconsistent"]) == 2
    err = capsys.readouterr().err
    assert "simulation stopped after 1024 right-hand-side evaluations: at its pace so far it would need" in err
    assert "the limit of 2000 (raise it with --max-evaluations" in err
    assert len(err.strip().splitlines()) == 1 and not (tmp_path / "a").exists()
    huge = _cut(src, tmp_path / "huge.csv", 26, scale=1e9)
    assert main(["simulate", str(huge), "--out", str(tmp_path / "b"), "--max-seconds", "0.3"]) == 2
    err = capsys.readouterr().err
    assert "of wall-clock time" in err and "--max-seconds" in err and not (tmp_path / "b").exists()
    assert main(["simulate", str(src), "--out", str(tmp_path / "c"), "--rtol", "1e-300"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("mobman: error: rtol=1e-300 is outside [") and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "c").exists()


def test_gains_too_high_for_the_file_are_named(files, tmp_path, capsys):
    """--track 1e30 1e15 on the paper's file stopped with the integrator's words only ('Unexpected istate in
    LSODA' on TIAGo, a spent budget here), nothing saying that the gains made the replay stiff."""
    src = str(files / "feasible" / "poly7.csv")
    assert main(["simulate", src, "--out", str(tmp_path / "a"), "--track", "1e30", "1e15",
                 "--max-evaluations", "2000"]) == 2  # fmt: skip
    err = capsys.readouterr().err
    assert ("--track 1e+30 1e+15 gives every loop a natural frequency sqrt(KP) = 1e+15 rad/s and a damping rate "
            "KD = 1e+15 /s, beyond 1 / the file's shortest sample step (50 /s)") in err  # fmt: skip
    assert "lower them" in err and len(err.strip().splitlines()) == 1 and not (tmp_path / "a").exists()
    # gains within the samples (sqrt(400) = 20 and 40 below 50 /s) and a budget too small: the budget alone
    assert main(["simulate", src, "--out", str(tmp_path / "b"), "--track", "400", "40",
                 "--max-evaluations", "50"]) == 2  # fmt: skip
    err = capsys.readouterr().err
    assert "--max-evaluations" in err and "natural frequency" not in err


@pytest.mark.parametrize(
    ("option", "message"),
    [
        (["--track", "-1", "5"], "tracking gain KP=-1.0 must be finite and not negative"),
        (["--track", "0", "0"], "KP=0, KD=0 close no loop: leave --track out for the open-loop replay"),
        (["--max-evaluations", "0"], "max_evaluations=0 must be a positive whole number"),
    ],
)
def test_bad_options_are_one_line(files, tmp_path, capsys, option, message):
    assert main(["simulate", str(files / "feasible" / "poly7.csv"), "--out", str(tmp_path / "o"), *option]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()
