"""A scheduler that cannot be used (unreachable, not Dask, a worker, gone) is one line, with no thread left behind."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from mobman.sweep.run import SweepOptions, run_sweep
from mobman.sweep.spec import SweepError, load_sweep
from tests.support.servers import loopback_server

ROOT = Path(__file__).resolve().parents[2]


EXAMPLES = ROOT / "examples"


PROCESS_SECONDS = 30  # [s]: a CLI run in a fresh process that takes longer has hung


def _dt_sweep(tmp_path: Path, dts: list[float]) -> Path:
    shutil.copy(EXAMPLES / "paper.toml", tmp_path / "paper.toml")
    sweep = tmp_path / "dt.toml"
    sweep.write_text(f'scenario = "paper.toml"\nmode = "grid"\n[vary]\n"time.dt" = {dts}\n')
    return sweep


def test_an_unreachable_scheduler_leaves_no_thread_behind(tmp_path):
    before = set(threading.enumerate())
    refused = r"cannot reach the Dask scheduler at 'tcp://127.0.0.1:1': nothing listens there \(connection refused\)"
    with pytest.raises(SweepError, match=refused):
        run_sweep(load_sweep(_dt_sweep(tmp_path, [0.5])), tmp_path / "out",
                  SweepOptions(scheduler="tcp://127.0.0.1:1", connect_timeout=0.5))  # fmt: skip
    left = [t.name for t in set(threading.enumerate()) - before if t.is_alive()]
    assert left == []  # a failed distributed.Client kept its "IO loop" thread


def test_a_server_that_is_not_dask_is_one_line_and_a_prompt_exit(tmp_path):
    sweep = _dt_sweep(tmp_path, [0.5])
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    with loopback_server(b"HTTP/1.0 200 OK\r\nContent-Length: 5\r\n\r\nhello") as address:  # not Dask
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


def test_a_scheduler_gone_after_it_answered_leaves_no_thread_behind(tmp_path, monkeypatch):
    import mobman.sweep.run

    monkeypatch.setattr(mobman.sweep.run, "_scheduler_identity", lambda address, timeout: {"type": "Scheduler"})
    before = set(threading.enumerate())
    with pytest.raises(SweepError, match=r"cannot reach the Dask scheduler at 'tcp://127.0.0.1:1': .*0\.5 s"):
        run_sweep(load_sweep(_dt_sweep(tmp_path, [0.5])), tmp_path / "out",
                  SweepOptions(scheduler="tcp://127.0.0.1:1", connect_timeout=0.5))  # fmt: skip
    assert [t.name for t in set(threading.enumerate()) - before if t.is_alive()] == []
