"""Sweeps under attack (issue 24, findings 4, 6, 9, 10, 12, 13): what a resume reads, workers that die,
concurrent runs into one ``--out``, schedulers that are not what they claim, specs too large to build.

Every case is reproduced from the public surface (``run_sweep`` or ``mobman sweep``) and failed on the code
before its fix: a silently different table, a traceback, a hang, or work lost after it was done.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import socket
import struct
import subprocess
import sys
import time
import tracemalloc
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq
import pytest

from mobman.cli import main
from mobman.files.output import MARKER
from mobman.sweep.cases import CHECKS, METRICS, CaseContext
from mobman.sweep.report import write_sweep
from mobman.sweep.run import STAGING, SweepOptions, _part_text, run_sweep, staging_dir
from mobman.sweep.spec import MAX_CASES, SweepError, load_sweep, sweep_from_data
from tests.support.hang import hang_guard
from tests.support.servers import loopback_server

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
HANG_SECONDS = 120  # [s]: a sweep of a few paper cases takes a few seconds; this long is a hang


@pytest.fixture(autouse=True)
def _hang_guard():
    with hang_guard(HANG_SECONDS):
        yield


def _sweep_file(d: Path, masses: list[float]) -> Path:
    shutil.copy(EXAMPLES / "paper.toml", d / "paper.toml")
    text = (d / "paper.toml").read_text().replace("dt = 0.01", "dt = 0.05")
    (d / "paper.toml").write_text(text)
    path = d / "sweep.toml"
    path.write_text(f'scenario = "paper.toml"\n[vary]\n"payload.mass" = {masses}\n')
    return path


MASSES = [0.0, 0.5, 1.0, 1.5]


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> tuple[Path, pa.Table]:
    """A folder with the sweep file, and the table of an uninterrupted run."""
    d = tmp_path_factory.mktemp("reference")
    sweep = load_sweep(_sweep_file(d, MASSES))
    return d, run_sweep(sweep, d / "whole").table


def _dead_pid() -> int:
    pid = os.fork()
    if pid == 0:
        os._exit(0)
    os.waitpid(pid, 0)
    return pid


def _rows(table: pa.Table) -> list[dict]:
    names = json.loads(table.schema.metadata[b"mobman.row_columns"])
    return [{k: v for k, v in row.items() if v is not None or k == "error"} for row in table.select(names).to_pylist()]


def _interrupted_run(out: Path, rows: list[dict]) -> Path:
    """The staging a killed run leaves: a run folder of a process that is gone, one part per row."""
    folder = staging_dir(out) / f"run-{_dead_pid()}-dead"
    folder.mkdir(parents=True)
    for i, row in enumerate(rows):
        (folder / f"part-{i:04d}.json").write_text(_part_text([row]))
    return folder


def _edit_first_part(folder: Path, edit: Callable[[dict], object]) -> Path:
    part = sorted(folder.glob("part-*.json"))[0]
    doc = json.loads(part.read_text())
    replaced = edit(doc)
    part.write_text(json.dumps(doc if replaced is None else replaced))
    return part


def _times_1000(doc: dict) -> None:
    row = doc["rows"][0]
    for k, v in row.items():
        if isinstance(v, float):
            row[k] = v * 1000


def _set(name: str, value: object) -> Callable[[dict], None]:
    return lambda doc: doc["rows"][0].__setitem__(name, value)


def _resign(edit: Callable[[dict], object]) -> Callable[[dict], object]:
    """An edit whose checksum is then made to match (so that the row schema is what refuses it)."""

    def both(doc: dict) -> dict:
        edit(doc)
        return json.loads(_part_text(doc["rows"]))

    return both


PART_DAMAGE = {
    "values_x1000": _times_1000,
    "ok_flipped": lambda doc: doc["rows"][0].__setitem__("ok", not doc["rows"][0]["ok"]),
    "nan_peak": _set("peak_effort_joint_1", float("nan")),
    "extra_column": _set("invented", 1.0),
    "a_json_object": lambda doc: {"rows": "none"},
    "ints_only": lambda doc: [1, 2, 3],
    "row_without_key_resigned": _resign(lambda doc: doc["rows"][0].pop("key")),
    "nested_value_resigned": _resign(_set("peak_effort_joint_1", {"a": [1]})),
    "string_in_number_resigned": _resign(_set("duration", "3.5 s")),
    "key_only_row_resigned": _resign(lambda doc: doc["rows"].__setitem__(0, {"key": doc["rows"][0]["key"]})),
    "not_json": lambda doc: None,  # replaced below by bytes that are not JSON
}


@pytest.mark.parametrize("damage", list(PART_DAMAGE), ids=list(PART_DAMAGE))
def test_a_damaged_part_is_said_and_computed_again(reference, tmp_path, damage):
    d, whole = reference
    sweep = load_sweep(d / "sweep.toml")
    out = tmp_path / "out"
    folder = _interrupted_run(out, _rows(whole)[:3])
    part = _edit_first_part(folder, PART_DAMAGE[damage])
    if damage == "not_json":
        part.write_bytes(b"\x00\xff{")
    said: list[str] = []
    run = run_sweep(sweep, out, SweepOptions(resume=True, notify=said.append))
    assert run.table.equals(whole)  # the damaged rows were computed again, not taken
    assert (run.computed, run.reused) == (2, 2)
    assert len(said) == 1 and str(part) in said[0] and "computed again" in said[0], said


def _written_by_mobman(out: Path) -> None:
    """An output directory as a finished sweep leaves it (its marker file), its table to be replaced."""
    out.mkdir(parents=True, exist_ok=True)
    (out / MARKER).write_text("written by mobman\n")


def _write_table(out: Path, table: pa.Table) -> Path:
    _written_by_mobman(out)
    pq.write_table(table, out / "sweep.parquet")
    return out / "sweep.parquet"


def _column_times_1000(table: pa.Table) -> pa.Table:
    i = table.column_names.index("peak_effort_joint_1")
    return table.set_column(i, "peak_effort_joint_1", pc.multiply(table.column(i), 1000.0))


TABLE_DAMAGE = {
    "values_x1000": _column_times_1000,
    "ok_flipped": lambda t: t.set_column(t.column_names.index("ok"), "ok", pc.invert(t.column("ok"))),
    "extra_column": lambda t: t.append_column("invented", pa.array([1.0] * t.num_rows)),
    "metadata_names_a_missing_column": lambda t: t.replace_schema_metadata(
        {**t.schema.metadata, b"mobman.row_columns": b'["key", "nothing"]'}
    ),
    "struct_column": lambda t: t.append_column("s", pa.array([{"a": 1}] * t.num_rows)),
    "no_checksum": lambda t: t.replace_schema_metadata(
        {b"mobman.row_columns": t.schema.metadata[b"mobman.row_columns"]}
    ),
}


@pytest.mark.parametrize("damage", list(TABLE_DAMAGE), ids=list(TABLE_DAMAGE))
def test_a_changed_table_refuses_the_resume_in_one_line(reference, tmp_path, capsys, damage):
    d, whole = reference
    out = tmp_path / "out"
    path = _write_table(out, TABLE_DAMAGE[damage](whole))
    capsys.readouterr()
    code = main(["sweep", str(d / "sweep.toml"), "--out", str(out), "--resume", "--workers", "1", "--no-figures"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.splitlines()) == 1, err
    assert f"cannot resume from {path}" in err and "rerun without --resume" in err, err


def test_a_table_that_is_not_parquet_refuses_the_resume(reference, tmp_path, capsys):
    d, _ = reference
    out = tmp_path / "out"
    _written_by_mobman(out)
    (out / "sweep.parquet").write_bytes(b"PAR1 not really")
    code = main(["sweep", str(d / "sweep.toml"), "--out", str(out), "--resume", "--workers", "1", "--no-figures"])
    err = capsys.readouterr().err
    assert code == 2 and "does not read as Parquet" in err and len(err.splitlines()) == 1, err


def test_an_intact_table_and_parts_resume_to_the_same_table(reference, tmp_path):
    d, whole = reference
    sweep = load_sweep(d / "sweep.toml")
    out = tmp_path / "out"
    first = run_sweep(sweep, out)
    write_sweep(first, out, figures=False)
    again = run_sweep(sweep, out, SweepOptions(resume=True))
    assert (again.computed, again.reused) == (0, len(MASSES)) and again.table.equals(whole)


def test_concurrent_runs_into_one_out_keep_their_own_parts(reference, tmp_path):
    """Another live run's folder is neither read by a resume nor removed (finding 13)."""
    d, whole = reference
    sweep = load_sweep(d / "sweep.toml")
    out = tmp_path / "out"
    other = staging_dir(out) / f"run-{os.getppid()}-live"  # a process that is alive: another sweep
    other.mkdir(parents=True)
    (other / "part-0000.json").write_text(_part_text([{**_rows(whole)[0], "peak_effort_joint_1": 1e6}]))
    run = run_sweep(sweep, out, SweepOptions(resume=True))
    assert run.table.equals(whole) and run.computed == len(MASSES)  # the other run's rows are not taken
    write_sweep(run, out, figures=False)
    assert other.is_dir() and [p.name for p in staging_dir(out).iterdir()] == [other.name]
    shutil.rmtree(other)
    fresh = run_sweep(sweep, out)  # without --resume: only this run's folder, removed when it is written
    write_sweep(fresh, out, figures=False)
    assert not staging_dir(out).exists()


_KILLED = "MOBMAN_TEST_KILL_MARK"


def _kill_once(ctx: CaseContext) -> dict:
    """A metric that SIGKILLs its worker the first time it sees the 1 kg payload (as the OOM killer would)."""
    mark = Path(os.environ[_KILLED])
    if ctx.scenario.payload is not None and ctx.scenario.payload.mass == 1.0 and not mark.exists():
        mark.write_text("killed")
        os.kill(os.getpid(), signal.SIGKILL)
    return {}


def _kill_always(ctx: CaseContext) -> dict:
    if ctx.scenario.payload is not None and ctx.scenario.payload.mass == 1.0:
        os.kill(os.getpid(), signal.SIGKILL)
    return {}


def test_a_worker_killed_once_is_replaced_and_its_chunk_computed(reference, tmp_path, monkeypatch):
    d, whole = reference
    monkeypatch.setenv(_KILLED, str(tmp_path / "mark"))
    options = SweepOptions(workers=2, chunk_size=1, metrics=(*METRICS, _kill_once), checks=tuple(CHECKS))
    run = run_sweep(load_sweep(d / "sweep.toml"), tmp_path / "out", options)
    assert (tmp_path / "mark").exists()  # a worker was killed
    assert run.table.equals(whole) and run.failed_chunks == 0


def test_a_chunk_that_kills_its_worker_twice_is_error_rows_and_the_sweep_goes_on(reference, tmp_path):
    d, whole = reference
    options = SweepOptions(workers=2, chunk_size=1, metrics=(*METRICS, _kill_always), checks=tuple(CHECKS))
    run = run_sweep(load_sweep(d / "sweep.toml"), tmp_path / "out", options)
    rows = run.table.to_pylist()
    assert run.failed_chunks == 1
    assert rows[2]["status"] == "error" and "killed by SIGKILL" in rows[2]["error"], rows[2]
    others = [r for r in rows if r["case"] != 2]
    assert [r["peak_effort_joint_1"] for r in others] == [
        r["peak_effort_joint_1"] for r in whole.to_pylist() if r["case"] != 2
    ]


def _children(pid: int) -> list[int]:
    found = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        with contextlib.suppress(OSError):
            found += [int(c) for c in (task / "children").read_text().split()]
    return found


def test_sigkill_to_one_worker_of_the_command_line_sweep(reference, tmp_path):
    """`mobman sweep --workers 2`, one worker SIGKILLed midway: the sweep ends, whole, with the same table."""
    d, whole = reference
    big = tmp_path / "sweep.toml"
    shutil.copy(d / "paper.toml", tmp_path / "paper.toml")
    # 20 cases, one a chunk: the worker is killed once the first is staged, with the others still to come
    big.write_text('scenario = "paper.toml"\n[vary]\n"payload.mass" = { start = 0.0, stop = 1.5, num = 20 }\n')
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, "-m", "mobman", "sweep", str(big), "--out", str(out), "--workers", "2",
                             "--chunk-size", "1", "--no-figures"], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)  # fmt: skip
    try:
        while not list(staging_dir(out).rglob("part-*.json")) and proc.poll() is None:
            time.sleep(0.02)
        workers = _children(proc.pid)
        assert workers, "no worker process to kill"
        os.kill(workers[0], signal.SIGKILL)
        stdout, stderr = proc.communicate(timeout=HANG_SECONDS / 2)
    finally:
        proc.kill()
        proc.wait()
    assert proc.returncode == 0, stderr
    table = pq.read_table(out / "sweep.parquet")
    assert table.num_rows == 20 and table.column("status").to_pylist().count("error") == 0
    reference_run = run_sweep(load_sweep(big), tmp_path / "again")
    assert table.drop_columns(["key"]).equals(reference_run.table.drop_columns(["key"]))


def test_keep_of_a_case_that_fails_is_refused_before_the_sweep(tmp_path, capsys):
    sweep = _sweep_file(tmp_path, [0.0])
    sweep.write_text('scenario = "paper.toml"\n[vary]\n"time.dt" = [0.05, 0.001]\n')
    out = tmp_path / "out"
    code = main(["sweep", str(sweep), "--out", str(out), "--keep", "1", "--max-samples", "1000", "--workers", "1"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.splitlines()) == 1, err
    assert "--keep 1: case 1 (time.dt=0.001) cannot be computed" in err and "--max-samples" in err, err
    assert not out.exists() and not staging_dir(out).exists()  # refused before any case was computed


def test_workers_beyond_the_cores_are_capped_with_a_note(reference, tmp_path, capsys):
    d, _ = reference
    code = main(["sweep", str(d / "sweep.toml"), "--out", str(tmp_path / "out"), "--workers", "1000", "--no-figures"])
    captured = capsys.readouterr()
    cores = len(os.sched_getaffinity(0))
    assert code == 0, captured.err
    assert f"--workers 1000 capped at the {cores} CPU(s)" in captured.err
    assert f"on {min(cores, len(MASSES))} local worker(s)" in captured.out or f"on {cores} local" in captured.out


def test_a_spec_too_large_is_refused_before_its_values_are_built():
    """100 keys of 10^6 values each (an 8 kB file): refused from the sizes, without building 10^8 values."""
    vary = {f"joints.joint_1.x{i}": {"start": 0.0, "stop": 1.0, "num": MAX_CASES} for i in range(100)}
    too_many = {"payload.mass": {"start": 0, "stop": 1, "num": MAX_CASES + 1}}
    tracemalloc.start()
    try:
        with pytest.raises(SweepError, match="the grid has about 10\\^600 cases, more than the 1000000"):
            sweep_from_data({"scenario": "paper.toml", "vary": vary}, EXAMPLES, "big.toml")
        with pytest.raises(SweepError, match="1000001 values, more than the 1000000"):
            sweep_from_data({"scenario": "paper.toml", "vary": too_many}, EXAMPLES, "big.toml")
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 50 * 1024**2, f"{peak / 1e6:.0f} MB allocated before refusing"


def test_a_random_sweep_draws_from_large_ranges_without_building_them():
    vary = {f"joints.joint_1.x{i}": {"start": 0.0, "stop": 1.0, "num": MAX_CASES} for i in range(30)}
    tracemalloc.start()
    try:
        sweep = sweep_from_data({"scenario": "paper.toml", "mode": "random", "samples": 2, "vary": vary}, EXAMPLES, "r")
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert len(sweep.cases) == 2 and all(0.0 <= v <= 1.0 for v in sweep.cases[0].values)
    assert peak < 50 * 1024**2, f"{peak / 1e6:.0f} MB allocated for 2 cases"


# Dask addresses that are not a scheduler (finding 9)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _cli_sweep(d: Path, address: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-m", "mobman", "sweep", str(d / "sweep.toml"), "--out",
                           str(d / "dask-out"), "--scheduler", address], capture_output=True, text=True, env=env,
                          timeout=HANG_SECONDS / 2)  # fmt: skip


def test_a_scheduler_announcing_a_huge_frame_is_refused_without_reading_it(reference):
    d, _ = reference
    with loopback_server(struct.pack("Q", 2_500_000_000), hold=0.5) as address:
        proc = _cli_sweep(d, address)
    assert proc.returncode == 2 and len(proc.stderr.splitlines()) == 1, proc.stderr[-2000:]
    assert "announces a first message of 2.5 GB (refused, not read)" in proc.stderr
    assert "CRITICAL" not in proc.stderr and "Traceback" not in proc.stderr


def test_a_refused_port_is_said_at_once(reference, monkeypatch):
    """A refused port is said from the probe's one connection, before Dask's connect retries (23 s) begin:
    Dask's rpc is never reached (checked in this process, not by a wall-clock limit that a loaded machine
    trips), and the command line says it in one line."""
    import distributed.core

    import mobman.sweep.run

    d, _ = reference
    address = f"tcp://127.0.0.1:{_free_port()}"

    def no_dask(*args, **kwargs):
        raise AssertionError("Dask's rpc was asked to connect to a refused port")

    monkeypatch.setattr(distributed.core, "rpc", no_dask)
    with pytest.raises(SweepError, match=r"nothing listens there \(connection refused\)"):
        mobman.sweep.run._scheduler_identity(address, timeout=5.0)
    proc = _cli_sweep(d, address)
    assert proc.returncode == 2 and len(proc.stderr.splitlines()) == 1, proc.stderr[-2000:]
    assert "nothing listens there (connection refused)" in proc.stderr
    assert "does not speak Dask's protocol" not in proc.stderr


def test_a_dask_server_that_does_not_say_what_it_is(reference, tmp_path, monkeypatch):
    import mobman.sweep.run

    monkeypatch.setattr(mobman.sweep.run, "_scheduler_identity", lambda address, timeout: {})
    with pytest.raises(SweepError, match="is a Dask server that does not say what it is, not a scheduler") as caught:
        run_sweep(
            load_sweep(reference[0] / "sweep.toml"), tmp_path / "out", SweepOptions(scheduler="tcp://127.0.0.1:1")
        )
    assert "None" not in str(caught.value)


def test_staging_names_follow_the_output_directory(tmp_path):
    assert staging_dir(tmp_path / "out") == tmp_path / f".out{STAGING}"


def test_a_dask_worker_killed_by_its_chunk_is_error_rows_and_the_sweep_goes_on(reference, tmp_path):
    """On Dask too: a chunk that kills its worker (the nanny starts a fresh one) is retried once, then error rows."""
    import dask
    from distributed import LocalCluster

    d, whole = reference
    with (
        dask.config.set({"distributed.scheduler.allowed-failures": 0}),
        LocalCluster(
            n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
        ) as cluster,
    ):
        options = SweepOptions(scheduler=cluster.scheduler_address, chunk_size=1,
                               metrics=(*METRICS, _kill_always), checks=tuple(CHECKS))  # fmt: skip
        run = run_sweep(load_sweep(d / "sweep.toml"), tmp_path / "out", options)
    rows = run.table.to_pylist()
    assert run.failed_chunks == 1
    assert rows[2]["status"] == "error" and "the Dask task failed twice" in rows[2]["error"], rows[2]
    assert "KilledWorker" in rows[2]["error"]
    assert [r["status"] for r in rows if r["case"] != 2] == [r["status"] for r in whole.to_pylist() if r["case"] != 2]


def test_a_million_cases_are_counted_and_addressed_without_being_built():
    """A 1000 x 1000 grid (issue 24, leftover 7: building its 10^6 cases took 96 s and every key's hash): the
    count, any case by its index and the probes of the validation, without walking the cases."""
    vary = {"payload.mass": {"start": 0.0, "stop": 1.0, "num": 1000}, "time.dt": [0.01 + i * 1e-5 for i in range(1000)]}
    tracemalloc.start()
    try:
        sweep = sweep_from_data({"scenario": "paper.toml", "vary": vary}, EXAMPLES, "big.toml")
        last, middle = sweep.cases[-1], sweep.cases[123_456]
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert len(sweep.cases) == MAX_CASES and peak < 50 * 1024**2, f"{peak / 1e6:.0f} MB for a count"
    assert last.index == MAX_CASES - 1 and last.values == (1.0, vary["time.dt"][-1])
    assert middle.values == (float(np.linspace(0.0, 1.0, 1000)[123]), vary["time.dt"][456])  # the last key fastest
    assert middle.key == sweep_from_data({"scenario": "paper.toml", "vary": vary}, EXAMPLES, "b").cases[123_456].key
    from mobman.sweep.run import _probes

    assert [p.values for p in _probes(sweep)] == [(0.0, 0.01), (1.0, 0.01), (0.0, vary["time.dt"][-1])]  # extremes


def test_a_lazy_grid_gives_the_cases_of_itertools_product():
    """The index arithmetic against itertools.product (the order the cases had when they were built at once)."""
    import itertools

    vary = {"payload.mass": [0.0, 1.0, 2.0], "time.dt": {"start": 0.01, "stop": 0.03, "num": 3}, "x.y": ["a", "b"]}
    sweep = sweep_from_data({"scenario": "paper.toml", "vary": vary}, EXAMPLES, "g")
    expected = list(itertools.product([0.0, 1.0, 2.0], list(np.linspace(0.01, 0.03, 3)), ["a", "b"]))
    assert [c.values for c in sweep.cases] == expected and [c.index for c in sweep.cases] == list(range(18))
    assert [c.values for c in sweep.cases[2:5]] == expected[2:5] and sweep.cases[-18].values == expected[0]
    with pytest.raises(IndexError):
        sweep.cases[18]
