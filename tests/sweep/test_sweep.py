"""Sweeps: cases from a sweep file, rows held against the symbolic dynamics, local and Dask runs alike, resume."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
import tomllib

from mobman.cli import main
from mobman.errors import ScenarioError
from mobman.files.results import read_csv
from mobman.files.scenario import load_scenario
from mobman.sweep.report import write_sweep
from mobman.sweep.run import SweepOptions, run_sweep, staging_dir
from mobman.sweep.spec import SweepError, load_sweep, sweep_from_data
from tests.support.symbolic_paper import derive, symbolic_torques

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
TOL = 1e-9  # [N m]: sweep rows against the symbolic Eq. (14)
PAYLOADS = [0.0, 2.5]  # [kg]


def _paper_sweep(vary: dict, mode: str = "grid", **extra) -> dict:
    return {"scenario": "paper.toml", "mode": mode, "vary": vary, **extra}


def _wait_gone(marker: str, timeout: float = 10.0) -> list[int]:
    """Pids whose command line contains ``marker``, after waiting up to ``timeout`` [s] for them to end."""
    deadline = time.monotonic() + timeout
    while True:
        pids = []
        for entry in Path("/proc").iterdir():
            if entry.name.isdigit() and int(entry.name) != os.getpid():
                try:
                    if marker in (entry / "cmdline").read_bytes().decode(errors="replace"):
                        pids.append(int(entry.name))
                except OSError:
                    continue
        if not pids or time.monotonic() > deadline:
            return pids
        time.sleep(0.1)


def test_grid_zip_and_random_cases():
    grid = sweep_from_data(
        _paper_sweep({"payload.mass": {"start": 0.0, "stop": 1.0, "num": 3}, "joints.joint_1.vmax": [0.5, 1.0]}),
        EXAMPLES,
        "grid",
    )
    assert [c.values for c in grid.cases] == [(0.0, 0.5), (0.0, 1.0), (0.5, 0.5), (0.5, 1.0), (1.0, 0.5), (1.0, 1.0)]
    assert grid.cases[3].data["payload"] == {"mass": 0.5} and grid.cases[3].data["joints"]["joint_1"]["vmax"] == 1.0
    assert len({c.key for c in grid.cases}) == 6
    zipped = sweep_from_data(_paper_sweep({"payload.mass": [1.0, 2.0], "time.dt": [0.01, 0.02]}, "zip"), EXAMPLES, "z")
    assert [c.values for c in zipped.cases] == [(1.0, 0.01), (2.0, 0.02)]
    spec = _paper_sweep({"payload.mass": {"low": 0.0, "high": 5.0}, "time.dt": [0.01, 0.02]}, "random", samples=40)
    first, again = (sweep_from_data({**spec, "seed": 7}, EXAMPLES, "r") for _ in range(2))
    other = sweep_from_data({**spec, "seed": 8}, EXAMPLES, "r")
    assert [c.key for c in first.cases] == [c.key for c in again.cases] != [c.key for c in other.cases]
    masses = np.array([c.values[0] for c in first.cases])
    assert np.all((masses >= 0.0) & (masses < 5.0)) and {c.values[1] for c in first.cases} == {0.01, 0.02}
    platforms = [{"type": "path", "x": [0.0, 0.1], "y": [0.0, 0.1]}, {"type": "unicycle", "speed": [0.2]}]
    tables = sweep_from_data(_paper_sweep({"platform": platforms}), EXAMPLES, "tables")
    assert [c.data["platform"] for c in tables.cases] == platforms


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        (_paper_sweep({"payload.mass": [1.0]}, "grd"), "did you mean 'grid'"),
        (_paper_sweep({"payload.mass": [1.0, 2.0], "time.dt": [0.01]}, "zip"), "lists of one length"),
        (_paper_sweep({"payload.mass": {"low": 0.0, "high": 1.0}}), "low/high draws are for mode"),
        (_paper_sweep({"payload.mass": []}), "empty list"),
        (_paper_sweep({"payload.mass": {"start": 0.0, "stop": 1.0, "num": 0}}), "num must be a positive integer"),
        (_paper_sweep({"payload.mass": {"start": 0.0, "stop": 1.0}}), "lacks num"),
        (_paper_sweep({"robot.mass": [1.0]}), "robot is 'paper', not a table"),
        (_paper_sweep({"payload.mass": [1.0]}, "random"), "needs samples"),
        (_paper_sweep({"payload.mass": [1.0]}, samples=3), "samples is for mode"),
        (_paper_sweep({}), "must name at least one scenario key"),
        ({"scenario": "paper.toml", "vary": {"payload.mass": [1.0]}, "mdoe": "grid"}, "did you mean 'mode'"),
        ({"scenario": "nowhere.toml", "vary": {"payload.mass": [1.0]}}, "cannot read scenario"),
    ],
)
def test_bad_sweep_files_are_clear_errors(spec, message):
    expected = ScenarioError if "cannot read" in message else SweepError  # the scenario file, or the sweep file
    with pytest.raises(expected, match=message):
        sweep_from_data(spec, EXAMPLES, "bad.toml")


def test_a_bad_case_stops_the_sweep_before_anything_runs(tmp_path):
    sweep = sweep_from_data(
        _paper_sweep({"payload.mass": [0.0, 1.0], "joints.joint_1.vmax": [0.5, -1.0]}), EXAMPLES, "s"
    )
    with pytest.raises(
        SweepError, match=r"case 1 \(payload.mass=0.0, joints.joint_1.vmax=-1.0\).*vmax must be positive"
    ):
        run_sweep(sweep, tmp_path / "out")
    assert not (tmp_path / "out").exists()


def _combination_sweep(tmp_path: Path) -> Path:
    """A 2 x 2 grid whose values are each fine but whose last case is not: poly5 takes at most 3 goal values."""
    scenario = tmp_path / "poly.toml"
    scenario.write_text((EXAMPLES / "paper.toml").read_text().replace(
        '[joints.joint_1]\ntype = "soft_motion"\ngoal = 0.5\njmax = 0.5\namax = 0.75\nvmax = 1.0',
        '[joints.joint_1]\ntype = "poly7"\ngoal = [0.5]'))  # fmt: skip
    assert tomllib.loads(scenario.read_text())["joints"]["joint_1"] == {"type": "poly7", "goal": [0.5]}
    sweep = tmp_path / "sweep.toml"
    sweep.write_text('scenario = "poly.toml"\n[vary]\n"joints.joint_1.type" = ["poly7", "poly5"]\n'
                     '"joints.joint_1.goal" = [[0.5], [0.5, 0.0, 0.0, 0.0]]\n')  # fmt: skip
    return sweep


def test_the_cases_validated_before_the_run_are_real_cases_with_each_value():
    """Each distinct value of each key is built in the first case that has it (so a refusal names a case that
    exists, with its own values), in a grid, a zip and a random sweep."""
    from mobman.sweep.run import _probes

    grid = sweep_from_data(_paper_sweep({"payload.mass": [0.0, 1.0, 2.0], "joints.joint_1.vmax": [0.5, 1.0]}),
                           EXAMPLES, "g")  # fmt: skip
    assert [p.index for p in _probes(grid)] == [0, 2, 4, 1]
    assert all(p.values == grid.cases[p.index].values and p.key == grid.cases[p.index].key for p in _probes(grid))
    zipped = sweep_from_data(_paper_sweep({"payload.mass": [1.0, 1.0, 2.0], "time.dt": [0.01, 0.02, 0.03]}, "zip"),
                             EXAMPLES, "z")  # fmt: skip
    assert [(p.index, p.values) for p in _probes(zipped)] == [(0, (1.0, 0.01)), (2, (2.0, 0.03)), (1, (1.0, 0.02))]
    drawn = sweep_from_data(_paper_sweep({"payload.mass": {"low": 0.0, "high": 5.0}, "time.dt": [0.01, 0.02]},
                                         "random", samples=40, seed=3), EXAMPLES, "r")  # fmt: skip
    masses = [c.values[0] for c in drawn.cases]
    probes = _probes(drawn)
    assert {p.values[0] for p in probes} >= {min(masses), max(masses)}  # 40 numbers: their extremes
    assert {p.values[1] for p in probes} == {0.01, 0.02}
    assert all(p.values == drawn.cases[p.index].values for p in probes)


@pytest.mark.parametrize("workers", [1, 2])
def test_a_case_only_its_combination_makes_bad_is_refused_with_nothing_left(tmp_path, workers):
    """The values are each built before the run; the case that only their combination makes bad is built by its
    worker, and its error ends the run with the same refusal, naming it: no output directory, no parts."""
    from mobman.sweep.run import _probes

    sweep = load_sweep(_combination_sweep(tmp_path))
    assert 3 not in [p.index for p in _probes(sweep)]
    out = tmp_path / "out"
    refused = r"case 3 \(joints.joint_1.type='poly5', joints.joint_1.goal=\[0.5, 0.0, 0.0, 0.0\]\).*at most 3"
    with pytest.raises(SweepError, match=refused):
        run_sweep(sweep, out, SweepOptions(workers=workers, chunk_size=1))
    assert not out.exists() and not staging_dir(out).exists()
    code = main(["sweep", str(tmp_path / "sweep.toml"), "--out", str(out), "--workers", str(workers)])
    assert code == 2 and not out.exists() and not staging_dir(out).exists()


def test_a_time_step_longer_than_the_duration_is_refused_like_torques_refuses_it(tmp_path, capsys):
    """dt = 5 s on its own, and dt = 1 s with a duration of 0.5 s (only their combination): a scenario without a
    motion is bad input to `mobman torques` (exit 2), so it is to a sweep, never an error row with exit 0."""
    paper = (EXAMPLES / "paper.toml").resolve()
    alone = tmp_path / "alone.toml"
    alone.write_text(f'scenario = "{paper}"\n[vary]\n"time.dt" = [0.01, 5.0]\n')
    with pytest.raises(SweepError, match=r"case 1 \(time.dt=5.0\): time: time step dt=5.0 s is longer than the "
                                         r"duration 3.5 s"):  # fmt: skip
        run_sweep(load_sweep(alone), tmp_path / "a")
    assert not (tmp_path / "a").exists()
    both = tmp_path / "both.toml"
    both.write_text(f'scenario = "{paper}"\n[vary]\n"time.duration" = [3.5, 0.5]\n"time.dt" = [0.01, 1.0]\n')
    out = tmp_path / "b"
    assert main(["sweep", str(both), "--out", str(out), "--workers", "1", "--no-figures"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "case 3 (time.duration=0.5, time.dt=1.0): time: time step dt=1.0 s" in err
    assert not out.exists() and not staging_dir(out).exists()


def test_in_a_large_sweep_a_case_only_its_combination_makes_bad_is_an_error_row(tmp_path, monkeypatch):
    import mobman.sweep.run as sweep_run

    monkeypatch.setattr(sweep_run, "EVERY_CASE", 3)  # this sweep's 4 cases count as a large sweep
    rows = run_sweep(load_sweep(_combination_sweep(tmp_path)), tmp_path / "out").table.to_pylist()
    assert [r["status"] for r in rows] == ["ok", "ok", "ok", "error"]
    assert rows[3]["error"].startswith("ScenarioError: ") and "poly5 takes at most 3" in rows[3]["error"]


def test_rows_hold_the_symbolic_hub_torques_and_a_failing_case_is_a_row(tmp_path):
    vary = {"payload.mass": PAYLOADS, "joints.joint_1.v0": [0.0, 5.0]}  # v0 = 5 > vmax = 1: cannot be planned
    sweep = sweep_from_data(_paper_sweep(vary), EXAMPLES, "paper sweep")
    run = run_sweep(sweep, tmp_path)
    rows = run.table.to_pylist()
    assert [r["status"] for r in rows] == ["ok", "error", "ok", "error"]
    assert rows[1]["error"].startswith("TrajectoryError") and rows[1]["peak_effort_joint_1"] is None
    motion = load_scenario(EXAMPLES / "paper.toml").motion()
    for row, mass in zip(rows[::2], PAYLOADS):
        expected = np.abs(symbolic_torques(derive(mass), motion.q, motion.q_dot, motion.q_ddot)).max(axis=0)
        for k, name in enumerate(("wheel_left_joint", "wheel_right_joint", "joint_1", "joint_2")):
            assert row[f"peak_effort_{name}"] == pytest.approx(expected[k], abs=TOL)
        assert row["effort_margin_joint_1"] == pytest.approx(20.0 - expected[2], abs=TOL)  # URDF limit 20 N m
        assert row["duration"] == 3.5 and row["max_residual"] < 1e-9 and row["payload.mass"] == mass


@pytest.fixture(scope="module")
def cluster():
    from distributed import LocalCluster

    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as local:
        yield local


def _example_sweep(n_mass: int = 4, n_speed: int = 3):
    """The TIAGo example at reduced size."""
    data = tomllib.loads((EXAMPLES / "tiago_payload_speed.toml").read_text())
    data["vary"]["payload.mass"]["num"] = n_mass
    data["vary"]["joints.arm_1_joint.vmax"]["num"] = n_speed
    return sweep_from_data(data, EXAMPLES, "tiago_payload_speed.toml (reduced)")


def test_local_workers_and_a_dask_cluster_give_the_same_table(tmp_path, cluster, monkeypatch):
    full = tomllib.loads((EXAMPLES / "tiago_payload_speed.toml").read_text())
    assert len(sweep_from_data(full, EXAMPLES, "full").cases) >= 200
    sweep = _example_sweep()
    one = run_sweep(sweep, tmp_path / "one", SweepOptions(workers=1))
    two = run_sweep(sweep, tmp_path / "two", SweepOptions(workers=2, chunk_size=2))
    dask = run_sweep(sweep, tmp_path / "dask", SweepOptions(scheduler=cluster.scheduler_address, chunk_size=3))
    assert one.table.num_rows == 12 and two.chunks == 6 and dask.workers == 2
    assert one.table.equals(two.table) and one.table.equals(dask.table)
    status = one.table.column("status").to_pylist()
    assert "ok" in status and "infeasible" in status  # a heavy payload overloads arm_2_joint
    # The command line reaches the same cluster through DASK_SCHEDULER_ADDRESS.
    sweep_file = tmp_path / "sweep.toml"
    sweep_file.write_text(
        f'scenario = "{EXAMPLES / "tiago_arc.toml"}"\n[vary]\n"payload.mass" = {{ start = 0.0, stop = 5.0, num = 4 }}\n'
        '"joints.arm_1_joint.vmax" = { start = 0.2, stop = 1.2, num = 3 }\n'
    )
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", cluster.scheduler_address)
    assert (
        main(["sweep", str(sweep_file), "--out", str(tmp_path / "cli"), "--csv", "--keep", "11", "--no-figures"]) == 0
    )
    cli = pq.read_table(tmp_path / "cli" / "sweep.parquet")
    assert cli.drop_columns(["key"]).equals(one.table.drop_columns(["key"]))  # the key hashes the scenario's folder
    kept = read_csv(tmp_path / "cli" / "cases" / "11" / "result.csv", ("tau_arm_2_joint",))
    assert np.max(np.abs(kept["tau_arm_2_joint"])) == cli.column("peak_effort_arm_2_joint")[11].as_py()
    assert (tmp_path / "cli" / "sweep.csv").read_text().count("\n") == 13  # the header and 12 rows
    assert "feasible" in (tmp_path / "cli" / "summary.txt").read_text()


def test_sweep_killed_midway_resumes_to_the_identical_table(tmp_path):
    sweep_file = tmp_path / "kill.toml"
    sweep_file.write_text(
        f'scenario = "{EXAMPLES / "paper.toml"}"\n[vary]\n'
        '"time.dt" = [0.005]\n"platform" = [{ type = "unicycle", speed = [0.0, 0.1], turn_rate = [0.1] }]\n'
        '"payload.mass" = { start = 0.0, stop = 3.0, num = 4 }\n'
        '"joints.joint_2.vmax" = [0.4, 0.6, 0.8, 1.0, 1.2, 1.4]\n'
    )
    reference = run_sweep(load_sweep(sweep_file), tmp_path / "reference").table
    out = tmp_path / "killed"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    command = [sys.executable, "-m", "mobman", "sweep", str(sweep_file), "--out", str(out), "--workers", "2"]

    def stop(how: signal.Signals, parts: int, *extra: str) -> int:
        """Run the sweep one case per chunk, send ``how`` once ``parts`` chunks are staged; the rows staged."""
        proc = subprocess.Popen(
            [*command, "--chunk-size", "1", "--no-figures", *extra], env=env, stderr=subprocess.PIPE
        )
        try:
            while len(list(staging_dir(out).rglob("part-*.json"))) < parts and proc.poll() is None:
                time.sleep(0.01)
            os.kill(proc.pid, how)
            _, err = proc.communicate(timeout=30)
        finally:
            proc.kill()
            proc.wait()
        if how == signal.SIGINT:
            assert proc.returncode == 130 and b"rerun with --resume" in err
        else:
            assert proc.returncode == -signal.SIGKILL
        assert _wait_gone(str(out)) == []  # no worker process outlives the sweep, even a killed one
        assert not (out / "sweep.parquet").exists()
        return sum(len(json.loads(p.read_text())["rows"]) for p in staging_dir(out).rglob("part-*.json"))

    first = stop(signal.SIGINT, 2)  # Ctrl-C
    done = stop(signal.SIGKILL, first + 2, "--resume")
    assert 2 <= first < done < 24
    resumed = subprocess.run([*command, "--resume"], env=env, capture_output=True, text=True, timeout=120)
    assert resumed.returncode == 0, resumed.stderr
    assert f"computed {24 - done} ({done} from an earlier run)" in resumed.stdout
    assert pq.read_table(out / "sweep.parquet").equals(reference)
    assert not staging_dir(out).exists()
    for name in ("summary.txt", "pass_fail.png", "peak_effort_vs_payload.mass.png", "peak_effort_vs_platform.png"):
        assert (out / name).stat().st_size > 1000


def test_cli_errors_are_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(f'scenario = "{EXAMPLES / "paper.toml"}"\n[vary]\n"joints.joint_1.vmax" = [0.5, -1.0]\n')
    assert main(["sweep", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "case 1 (joints.joint_1.vmax=-1.0)" in err
    assert main(["sweep", str(bad).replace("bad", "missing"), "--out", str(tmp_path / "o")]) == 2
    assert "cannot read sweep" in capsys.readouterr().err
    good = tmp_path / "good.toml"
    good.write_text(f'scenario = "{EXAMPLES / "paper.toml"}"\n[vary]\n"payload.mass" = [0.0, 1.0]\n')
    assert main(["sweep", str(good), "--out", str(tmp_path / "o"), "--keep", "2"]) == 2
    assert "--keep 2: the sweep has cases 0 to 1" in capsys.readouterr().err
    with pytest.raises(SweepError, match="cannot reach the Dask scheduler"):
        run_sweep(load_sweep(good), tmp_path / "o", SweepOptions(scheduler="tcp://127.0.0.1:9", connect_timeout=1.0))
    assert not (tmp_path / "o" / "sweep.parquet").exists()


def test_resuming_a_finished_sweep_computes_nothing(tmp_path):
    sweep = sweep_from_data(_paper_sweep({"payload.mass": [0.0, 1.0]}), EXAMPLES, "twice")
    first = run_sweep(sweep, tmp_path)
    write_sweep(first, tmp_path, figures=False)
    again = run_sweep(sweep, tmp_path, SweepOptions(resume=True))
    assert (first.computed, again.computed, again.reused) == (2, 0, 2)
    assert again.table.equals(first.table)


def _edited_robot_sweep(tmp_path: Path) -> tuple[Path, Path]:
    """The paper's study on two copies of the paper's URDF (a.urdf, b.urdf), varied as the robot, and two
    payloads: 4 cases. Returns the sweep file and b.urdf."""
    urdf = (ROOT / "urdf" / "paper_robot.urdf").read_text()
    for name in ("a.urdf", "b.urdf"):
        (tmp_path / name).write_text(urdf)
    scenario = (EXAMPLES / "paper.toml").read_text().replace('robot = "paper"', 'robot = "a.urdf"')
    (tmp_path / "paper.toml").write_text(scenario)
    sweep = tmp_path / "sweep.toml"
    sweep.write_text('scenario = "paper.toml"\n[vary]\n"robot" = ["a.urdf", "b.urdf"]\n"payload.mass" = [0.0, 1.0]\n')
    return sweep, tmp_path / "b.urdf"


def test_a_resume_after_the_robot_file_changed_computes_its_cases_again(tmp_path):
    """The case key holds the contents of the files a case names: after b.urdf's link_1 goes from 4 to 8 kg
    (the file's name and the sweep unchanged), a resume computes b's cases again and keeps a's; the table is a
    fresh run's (before, it kept b's old rows: joint_1's peak effort 1.908 N m for 2.015 on a real sweep)."""
    sweep_file, b_urdf = _edited_robot_sweep(tmp_path)
    out = tmp_path / "out"
    first = run_sweep(load_sweep(sweep_file), out)
    write_sweep(first, out, figures=False)
    text = b_urdf.read_text()
    assert text.count('<mass value="4"/>') == 1
    b_urdf.write_text(text.replace('<mass value="4"/>', '<mass value="8"/>'))
    again = run_sweep(load_sweep(sweep_file), out, SweepOptions(resume=True))
    assert (again.computed, again.reused) == (2, 2)
    fresh = run_sweep(load_sweep(sweep_file), tmp_path / "fresh").table
    assert again.table.equals(fresh)
    peaks = [row["peak_effort_joint_1"] for row in fresh.to_pylist()]
    assert peaks[2] > peaks[0] + 0.01 and peaks[3] > peaks[1] + 0.01  # the heavier link_1 needs more
    assert [row["peak_effort_joint_1"] for row in first.table.to_pylist()][2:] == pytest.approx(peaks[:2], abs=1e-12)


def test_a_process_that_outlives_an_edit_of_the_robot_file_loads_it_again(tmp_path):
    """Robots are cached per process (a Dask worker's lives across sweeps): a second sweep after b.urdf is
    edited gets the edited robot, not the one its first sweep loaded."""
    sweep_file, b_urdf = _edited_robot_sweep(tmp_path)
    before = run_sweep(load_sweep(sweep_file), tmp_path / "one").table.to_pylist()
    b_urdf.write_text(b_urdf.read_text().replace('<mass value="4"/>', '<mass value="8"/>'))
    after = run_sweep(load_sweep(sweep_file), tmp_path / "two").table.to_pylist()
    assert [r["peak_effort_joint_1"] for r in after[:2]] == [r["peak_effort_joint_1"] for r in before[:2]]
    assert all(a["peak_effort_joint_1"] > b["peak_effort_joint_1"] + 0.01 for a, b in zip(after[2:], before[2:]))


def test_case_keys_hold_the_files_a_case_names_and_no_other():
    """A csv joint's samples (a varied table naming its file) and the base's URDF are in the key; a file the
    scenario does not name is not."""
    import tempfile

    from mobman.sweep.spec import case_keys

    with tempfile.TemporaryDirectory() as folder:
        base = Path(folder)
        for name in ("robot.urdf", "a.csv", "other.txt"):
            (base / name).write_text("1")
        data = {"robot": "robot.urdf", "time": {"duration": 1.0}}
        paths = ("joints.j.csv_table",)
        values = ({"type": "csv", "file": "a.csv", "column": "q"},)

        def key() -> str:
            return case_keys(data, base, paths)(values)

        first = key()
        (base / "other.txt").write_text("2")
        assert key() == first
        (base / "a.csv").write_text("2")
        second = key()
        assert second != first
        (base / "robot.urdf").write_text("2")
        assert key() not in (first, second)


def test_a_robot_that_is_a_fifo_is_refused_not_read_for_the_case_keys(tmp_path):
    """The case keys hash the files a sweep names: a FIFO named as the robot must not be opened (it would block
    for ever); the case's validation refuses it in one line. (In a process of its own: the key may be made off
    the main thread, where no alarm reaches; the timeout is the hang guard.)"""
    os.mkfifo(tmp_path / "fifo.urdf")
    (tmp_path / "paper.toml").write_text((EXAMPLES / "paper.toml").read_text())
    sweep = tmp_path / "sweep.toml"
    sweep.write_text('scenario = "paper.toml"\n[vary]\n"robot" = ["paper", "fifo.urdf"]\n')
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.run([sys.executable, "-m", "mobman", "sweep", str(sweep), "--out", str(tmp_path / "out")],
                          env=env, capture_output=True, text=True, timeout=120)  # fmt: skip
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert "case 1 (robot='fifo.urdf')" in proc.stderr and "is not a regular file" in proc.stderr
