"""Small CLI defects found by an earlier attack: each reproduced here (the test failed before its fix).

1. a sweep row's budget advice names an option ``mobman sweep`` has (``--max-samples``);
2. an unreachable or non-Dask scheduler is one stderr line, no thread and no "Exception ignored" left;
3. an unknown joint's error lists the robot's joints;
4. ``mobman retime --margin`` beyond what keeps the retimed motion a motion is refused;
5. a result CSV with non-physical positions or velocities is refused when it is read.
"""

from __future__ import annotations

import contextlib
import math
import os
import re
import shutil
import socket
import subprocess
import sys
import threading
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from mobman.sweep import SweepOptions, run_sweep
from mobman.sweep_spec import SweepError, load_sweep
from tests.cli_run import run

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
PAPER_DURATION = 3.5  # [s]: examples/paper.toml's time.duration
PROCESS_SECONDS = 30  # [s]: a CLI run in a fresh process that takes longer has hung


def _dt_sweep(tmp_path: Path, dts: list[float]) -> Path:
    shutil.copy(EXAMPLES / "paper.toml", tmp_path / "paper.toml")
    sweep = tmp_path / "dt.toml"
    sweep.write_text(f'scenario = "paper.toml"\nmode = "grid"\n[vary]\n"time.dt" = {dts}\n')
    return sweep


# 1. the budget advice of a sweep row


def test_a_sweep_row_refused_by_the_sample_budget_is_computed_with_max_samples(tmp_path, capsys):
    sweep, out = _dt_sweep(tmp_path, [0.5, 0.01]), tmp_path / "out"
    samples = round(PAPER_DURATION / 0.01) + 1  # 0, dt, ..., duration
    common = ["sweep", str(sweep), "--out", str(out), "--workers", "1", "--no-figures"]
    first = run(capsys, *common, "--max-samples", str(samples - 1))
    assert first.returncode == 0, first.stderr
    errors = pq.read_table(out / "sweep.parquet").column("error").to_pylist()
    assert errors[0] is None
    assert f"needs {samples} time samples, more than the limit of {samples - 1}" in errors[1]
    assert "raise it with --max-samples" in errors[1]  # an option of the command that wrote the row
    again = run(capsys, *common, "--max-samples", str(samples), "--resume", "--keep", "1")
    assert again.returncode == 0, again.stderr
    assert "computed 1 (1 from an earlier run)" in again.stdout  # the refused row, under the new budget
    table = pq.read_table(out / "sweep.parquet")
    assert table.column("status").to_pylist() == ["ok", "ok"]
    assert len((out / "cases" / "1" / "result.csv").read_text().splitlines()) == samples + 1  # header + rows


# 2. a scheduler that cannot be used


def test_an_unreachable_scheduler_leaves_no_thread_behind(tmp_path):
    before = set(threading.enumerate())
    refused = r"cannot reach the Dask scheduler at 'tcp://127.0.0.1:1': nothing listens there \(connection refused\)"
    with pytest.raises(SweepError, match=refused):
        run_sweep(load_sweep(_dt_sweep(tmp_path, [0.5])), tmp_path / "out",
                  SweepOptions(scheduler="tcp://127.0.0.1:1", connect_timeout=0.5))  # fmt: skip
    left = [t.name for t in set(threading.enumerate()) - before if t.is_alive()]
    assert left == []  # a failed distributed.Client kept its "IO loop" thread


@contextlib.contextmanager
def _not_dask() -> Iterator[str]:
    """A loopback server that answers every connection with an HTTP reply (not Dask's protocol)."""
    server = socket.create_server(("127.0.0.1", 0))
    server.settimeout(0.1)
    stop = threading.Event()

    def serve() -> None:
        while not stop.is_set():
            try:
                conn, _ = server.accept()
            except TimeoutError:
                continue
            with conn:
                conn.sendall(b"HTTP/1.0 200 OK\r\nContent-Length: 5\r\n\r\nhello")

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    try:
        yield f"tcp://127.0.0.1:{server.getsockname()[1]}"
    finally:
        stop.set()
        thread.join()
        server.close()


def test_a_server_that_is_not_dask_is_one_line_and_a_prompt_exit(tmp_path):
    sweep = _dt_sweep(tmp_path, [0.5])
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    with _not_dask() as address:
        proc = subprocess.run([sys.executable, "-m", "mobman", "sweep", str(sweep), "--out", str(tmp_path / "out"),
                               "--scheduler", address], capture_output=True, text=True, env=env, check=False,
                              timeout=PROCESS_SECONDS)  # fmt: skip
    assert proc.returncode == 2
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr[-2000:]  # was a traceback, then "Exception ignored in Client.__del__"
    expected = f"mobman: error: cannot reach the Dask scheduler at {address!r}: "
    assert lines[0] == expected + "what answers there does not speak Dask's protocol"
    assert not (tmp_path / "out").exists()


def test_a_worker_address_is_named_as_not_a_scheduler(tmp_path):
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp://", host="127.0.0.1",
                      dashboard_address=None) as cluster:  # fmt: skip
        worker = next(iter(cluster.scheduler.workers))
        with pytest.raises(SweepError, match=rf"'{worker}' is a Dask Worker, not a scheduler"):
            run_sweep(load_sweep(_dt_sweep(tmp_path, [0.5])), tmp_path / "out",
                      SweepOptions(scheduler=worker, connect_timeout=2.0))  # fmt: skip


# 3. an unknown joint's hint

QUIET_PAPER = "[time]\nduration = 1.0\ndt = 0.1\n[outputs]\nfigures = false\nanimation = false\n"


SYMBOL_HINT = "; {0} is the paper's symbol (and result-file column) of joint {1!r}: write [joints.{1}]"


@pytest.mark.parametrize(
    ("joint", "hint"),
    [
        ("theta_1", SYMBOL_HINT.format("theta_1", "joint_1")),
        ("theta_2", SYMBOL_HINT.format("theta_2", "joint_2")),
        ("elbow", "; its arm joints are joint_1, joint_2"),
        ("wheel_left_joint", "; it is a driven wheel: its motion follows from the platform's (Eq. (2))"),
        ("jiont_2", "; did you mean 'joint_2'?"),
    ],
)
def test_an_unknown_joint_of_the_paper_robot_gets_a_hint(tmp_path, capsys, joint, hint):
    path = tmp_path / "s.toml"
    path.write_text(QUIET_PAPER + f'[joints.{joint}]\ntype = "poly5"\ngoal = [0.3]\n')
    done = run(capsys, "torques", str(path), "--out", str(tmp_path / "out"))
    assert done.returncode == 2
    expected = f"mobman: error: joints.{joint}: paper_mobile_manipulator has no actuated joint {joint!r}{hint}"
    assert done.stderr.splitlines() == [expected]
    assert not (tmp_path / "out").exists()


# 4. retime --margin


def test_a_margin_beyond_the_urdf_limits_is_refused(tmp_path, capsys):
    out = tmp_path / "fast"
    done = run(capsys, "retime", str(EXAMPLES / "paper.toml"), "--out", str(out), "--grid", "50", "--margin", "1e9")
    assert done.returncode == 2  # was 0, with a retimed motion of two samples
    assert done.stderr.splitlines() == [
        "mobman: error: margin must be a positive number at most 1 (0 < margin <= 1: the fraction of the URDF "
        "effort and velocity limits the retimed motion may use), got 1000000000.0"
    ]
    assert not out.exists()


def test_the_margin_range_ends_at_one(robot):
    from mobman.retime import RetimeError, urdf_limits

    model = robot.model
    urdf_effort = [model.effortLimit[model.joints[model.getJointId(n)].idx_v] for n in robot.actuators]
    assert urdf_limits(robot, 1.0).effort.tolist() == urdf_effort  # the URDF's own limits: allowed
    for margin in (float(np.nextafter(1.0, 2.0)), 2.0, 0.0, -0.5, math.inf, math.nan, True):
        with pytest.raises(RetimeError, match=r"0 < margin <= 1"):
            urdf_limits(robot, margin)


def test_a_small_margin_is_refused_by_the_sample_budget_before_it_is_sampled(tmp_path, capsys):
    out = tmp_path / "slow"
    done = run(capsys, "retime", str(EXAMPLES / "paper.toml"), "--out", str(out), "--grid", "50", "--margin", "0.01",
               "--max-samples", "1000")  # fmt: skip
    assert done.returncode == 2  # was 0: --max-samples bounded the scenario's 351 samples, not the retimed ones
    (line,) = done.stderr.splitlines()
    assert re.fullmatch(r"mobman: error: this needs \S+ retimed motion samples, more than the limit of 1000 "
                        r"\(raise it with --max-samples\)", line), line  # fmt: skip
    assert not out.exists()


# 5. result files whose motion is not a motion

POSE = '[platform]\ntype = "polynomial"\nx = [0.0, 0.1]\n[joints.joint_1]\ntype = "poly5"\ngoal = [0.3]\n'


@pytest.fixture(scope="module")
def paper_result(tmp_path_factory) -> Path:
    """A result file of the paper's robot (11 rows, t = 0, 0.1, ..., 1 s) with its sidecar."""
    from mobman.cli import main

    base = tmp_path_factory.mktemp("result")
    (base / "s.toml").write_text(QUIET_PAPER + POSE)
    assert main(["torques", str(base / "s.toml"), "--out", str(base / "out")]) == 0
    return base / "out" / "result.csv"


def _edited(src: Path, dst: Path, column: str, row: int, value: str) -> Path:
    """A copy of ``src`` (and its sidecar) whose ``column`` holds the text ``value`` at data row ``row`` (from 1)."""
    lines = src.read_text().splitlines()
    k = lines[0].split(",").index(column)
    cells = lines[row].split(",")
    cells[k] = value
    lines[row] = ",".join(cells)
    dst.write_text("\n".join(lines) + "\n")
    shutil.copy(src.with_suffix(".json"), dst.with_suffix(".json"))
    return dst


@pytest.mark.parametrize(
    ("column", "row", "value", "says"),
    [
        ("x_F", 5, "1e308", "x_F is beyond 1e+09 m in magnitude at row 5 (t=0.4 s): 1e+308, not a motion"),
        ("phi", 3, "-2e9", "phi is beyond 1e+09 rad in magnitude at row 3 (t=0.2 s): -2000000000.0, not a motion"),
        ("theta_1", 11, "nan", "theta_1 is not finite at row 11 (t=1 s): nan, not a motion"),
        ("theta_1_dot", 2, "3e20", "theta_1_dot is beyond 1e+09 rad/s in magnitude at row 2 (t=0.1 s): 3e+20"),
        ("theta_l_dot", 4, "-inf", "theta_l_dot is not finite at row 4 (t=0.3 s): -inf, not a motion"),
        ("tau_1", 6, "inf", "tau_1 is not finite at row 6 (t=0.5 s): inf, not a motion"),
        ("t", 11, "1e300", "t is beyond 1e+09 s in magnitude at row 11: 1e+300, not a motion"),
    ],
)
@pytest.mark.parametrize("command", ["view", "simulate"])
def test_a_result_that_is_not_a_motion_is_refused_on_read(paper_result, tmp_path, capsys, command, column, row, value,
                                                          says):  # fmt: skip
    bad = _edited(paper_result, tmp_path / "bad.csv", column, row, value)
    out = tmp_path / ("v.html" if command == "view" else "sim")
    done = run(capsys, command, str(bad), "--out", str(out))
    assert done.returncode == 2  # was 0: viewed or replayed as it was
    (line,) = done.stderr.splitlines()
    assert line.startswith(f"mobman: error: {bad}: {says}"), line
    assert not out.exists()


def test_a_result_at_the_magnitude_bound_is_read(paper_result, tmp_path):
    from mobman.results import MAX_MAGNITUDE, read_result

    edge = _edited(paper_result, tmp_path / "edge.csv", "x_F", 5, repr(-MAX_MAGNITUDE))
    assert read_result(edge, allow_inconsistent=True).columns["x_F"][4] == -MAX_MAGNITUDE  # a number a file may hold
    zmp = _edited(paper_result, tmp_path / "zmp.csv", "zmp_x", 5, "nan")
    assert np.isnan(read_result(zmp).columns["zmp_x"][4])  # NaN is the ZMP's value at lift-off: not checked


def test_a_scheduler_gone_after_it_answered_leaves_no_thread_behind(tmp_path, monkeypatch):
    import mobman.sweep

    monkeypatch.setattr(mobman.sweep, "_scheduler_identity", lambda address, timeout: {"type": "Scheduler"})
    before = set(threading.enumerate())
    with pytest.raises(SweepError, match=r"cannot reach the Dask scheduler at 'tcp://127.0.0.1:1': .*0\.5 s"):
        run_sweep(load_sweep(_dt_sweep(tmp_path, [0.5])), tmp_path / "out",
                  SweepOptions(scheduler="tcp://127.0.0.1:1", connect_timeout=0.5))  # fmt: skip
    assert [t.name for t in set(threading.enumerate()) - before if t.is_alive()] == []


def test_a_reader_that_goes_away_ends_the_run_quietly():
    """`mobman info paper | head -1`: stdout's pipe closed before mobman writes; no BrokenPipeError traceback."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "mobman", "info", "paper"], stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    proc.stdout.close()  # the reader is gone before the first line
    err = proc.stderr.read().decode()
    proc.stderr.close()
    assert (proc.wait(timeout=120), err) == (128 + 13, "")  # 128 + SIGPIPE, as a shell reports a killed writer


def test_an_interrupted_run_names_what_it_wrote_in_a_bounded_line():
    """A sweep interrupted late keeps a part file per chunk: the line names the count, not every file."""
    from mobman.cli import _written

    assert _written([]) == "nothing written"
    assert _written(["a/x", "a/y"]) == "wrote only a/x, a/y"
    parts = [f".out.sweep-parts/part-{k:05d}.parquet" for k in range(400)]
    assert _written(parts) == (
        "wrote only 400 files: .out.sweep-parts/part-00000.parquet, .out.sweep-parts/part-00001.parquet, ..., "
        ".out.sweep-parts/part-00399.parquet"
    )
