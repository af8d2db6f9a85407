"""Design sweeps: many scenarios in chunks on local worker processes or a Dask cluster, one table of rows.

The flow: :func:`mobman.sweep.spec.load_sweep` resolves the cases; every
case is validated like a scenario before anything runs (:func:`validate`);
the cases not yet computed are cut into chunks, each chunk is one task
(:func:`mobman.sweep.cases.run_chunk`) for a local process pool (``workers``)
or an existing Dask scheduler (``scheduler``); only the submission differs.
Each finished chunk's rows are written at once into a staging folder inside
the output directory, so an interrupted sweep resumes (``resume=True``) with
only the missing cases; the table is assembled from rows by case key, so it
is the same whatever the order, chunking or executor.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import multiprocessing
import shutil
import sys
import time
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

from mobman.errors import BudgetError, RobotError
from mobman.files.output import write_file
from mobman.files.scenario import ScenarioError
from mobman.sweep.cases import CHECKS, METRICS, Check, Chunk, ChunkResult, Metric, Task, Value, build_case, run_chunk
from mobman.sweep.spec import Sweep, SweepError
from mobman.workers import pool as workers_pool

STAGING = ".sweep-parts"
"""Finished chunks are kept beside the output directory, in ``.<out name>.sweep-parts``, so that the
output directory itself is written whole (mobman.files.output) when the sweep ends."""


def staging_dir(out: Path) -> Path:
    """Where the rows of finished chunks of a sweep writing to ``out`` are kept until it ends."""
    out = Path(out).absolute()
    return out.parent / f".{out.name}{STAGING}"


TABLE = "sweep.parquet"
ROW_COLUMNS_KEY = b"mobman.row_columns"
FIXED_COLUMNS = ("ok", "status", "error", "duration")
CHUNKS_PER_WORKER = 8  # enough chunks to balance the load, few enough to keep each task long
BUDGET_ERROR = f"{BudgetError.__name__}:"
"""How the error of a row refused by a budget begins (:func:`mobman.sweep.cases.run_case`)."""


@dataclass(frozen=True)
class SweepOptions:
    """How a sweep runs.

    Attributes:
        workers: local worker processes (1: in this process); ignored with a scheduler.
        scheduler: address of a Dask scheduler (``tcp://HOST:PORT``) to run the chunks on.
        chunk_size: cases per task; None: about 8 tasks per worker.
        resume: keep the rows of an earlier, interrupted run in the same directory.
        progress: show a progress bar; None: only on a terminal.
        metrics, checks: the per-case functions (:mod:`mobman.sweep.cases`).
        connect_timeout: how long to try to reach the scheduler [s].
        max_samples: the largest time grid of one case (default :data:`mobman.motion.MAX_SAMPLES`;
            ``--max-samples``). With ``resume``, rows that failed on this budget are computed again.
    """

    workers: int = 1
    scheduler: str | None = None
    chunk_size: int | None = None
    resume: bool = False
    progress: bool | None = None
    metrics: tuple[Metric, ...] = field(default_factory=lambda: tuple(METRICS))
    checks: tuple[Check, ...] = field(default_factory=lambda: tuple(CHECKS))
    connect_timeout: float = 20.0
    max_samples: int | None = None


@dataclass(frozen=True)
class SweepRun:
    """A finished sweep: its table and what this run did.

    Attributes:
        sweep: the resolved sweep.
        table: one row per case (see :func:`sweep_table`).
        computed: cases computed by this run; reused: rows taken from an earlier run.
        chunks: tasks submitted; workers: processes or Dask threads that ran them.
        wall: wall-clock time of the computation [s]; busy: time the workers spent in chunks [s];
        cpu: the CPU time they got in them [s] (below ``busy`` when other processes share the cores).
        max_samples: the time-grid budget of each case (None: the default), for cases computed again.
    """

    sweep: Sweep
    table: pa.Table
    computed: int
    reused: int
    chunks: int
    workers: int
    wall: float
    busy: float
    cpu: float
    max_samples: int | None = None


def validate(sweep: Sweep, max_samples: int | None = None) -> None:
    """Build every case's scenario; a bad one is a :class:`SweepError` naming the case and the key.

    Errors of the dynamics itself (a limit that cannot be met, singular kinematics) and a time grid
    beyond ``max_samples`` are left to the run: they become rows with their error.
    """
    for case in sweep.cases:
        try:
            build_case(case.data, sweep.base, f"{sweep.source} {case.label(sweep.keys)}", max_samples)
        except (ScenarioError, RobotError) as exc:
            raise SweepError(f"{sweep.source}: {case.label(sweep.keys)}: {exc}") from None
        except Exception:  # noqa: BLE001 - judged when the case runs, where it becomes an error row
            pass


@contextlib.contextmanager
def _local(chunks: Sequence[Chunk], workers: int) -> Iterator[Iterable[ChunkResult]]:
    if workers <= 1 or len(chunks) <= 1:
        yield map(run_chunk, chunks)
        return
    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    with workers_pool(min(workers, len(chunks)), method) as pool:
        yield pool.imap_unordered(run_chunk, chunks)
        pool.close()


def _scheduler_identity(address: str, timeout: float) -> dict[str, Any]:
    """Ask ``address`` who it is, on an event loop of its own in a thread of its own (both gone on return).

    Any failure (refused, timed out, not speaking Dask's protocol) is raised here, before a
    :class:`distributed.Client` exists: a client that fails to start keeps its event-loop thread and
    prints "Exception ignored in Client.__del__" when it is collected.
    """
    import asyncio
    import concurrent.futures

    from distributed.core import rpc

    async def ask() -> dict[str, Any]:
        async with rpc(address, timeout=timeout) as remote:
            return dict(await asyncio.wait_for(remote.identity(), 2 * timeout))  # connecting takes up to timeout

    with concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="mobman-dask-probe") as probe:
        return probe.submit(asyncio.run, ask()).result()


@contextlib.contextmanager
def _dask_client(address: str, timeout: float) -> Iterator[Any]:
    try:
        from distributed import Client
    except ImportError as exc:
        raise SweepError(f"--scheduler needs dask.distributed ({exc}): pip install 'mobman[sweep]'") from exc
    try:
        kind = _scheduler_identity(address, timeout).get("type")
    except Exception as exc:  # noqa: BLE001 - whatever answers (or not) at the address, the user's error is one line
        if not isinstance(exc, OSError):  # a server that is not Dask's: its bytes decoded as Dask frames
            reason = "what answers there does not speak Dask's protocol"
        else:
            reason = str(exc).splitlines()[0] if str(exc) else f"no answer within {2 * timeout:g} s"
        raise SweepError(f"cannot reach the Dask scheduler at {address!r}: {reason}") from None
    if kind != "Scheduler":
        raise SweepError(f"{address!r} is a Dask {kind}, not a scheduler: give the scheduler's address")
    client = Client.__new__(Client)  # kept when __init__ fails, so that it is closed here, not in __del__
    try:
        Client.__init__(client, address, timeout=f"{timeout}s", set_as_default=False)
    except Exception as exc:  # noqa: BLE001 - the scheduler went away since it answered
        with contextlib.suppress(Exception):
            client.close(timeout=timeout)
        with contextlib.suppress(Exception):  # close() leaves the event-loop thread of a client that never started
            client._loop_runner.stop()
        reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise SweepError(f"cannot reach the Dask scheduler at {address!r}: {reason}") from None
    try:
        yield client
    finally:
        client.close()


def _dask(client: Any, chunks: Sequence[Chunk]) -> Iterator[ChunkResult]:
    from distributed import as_completed

    futures = client.map(run_chunk, chunks, pure=False)
    try:
        for future in as_completed(futures, loop=client.loop):
            yield future.result()
    finally:
        client.cancel(futures)


def _chunks(tasks: list[Task], workers: int, size: int | None, options: SweepOptions) -> list[Chunk]:
    if size is None:
        size = max(1, math.ceil(len(tasks) / (CHUNKS_PER_WORKER * max(1, workers))))
    return [Chunk(tuple(tasks[i : i + size]), options.metrics, options.checks) for i in range(0, len(tasks), size)]


def _part_name(rows: Sequence[dict[str, Value]]) -> str:
    digest = hashlib.sha256("".join(str(r["key"]) for r in rows).encode()).hexdigest()[:16]
    return f"part-{digest}.json"


def _done_rows(out: Path) -> dict[str, dict[str, Value]]:
    """Rows of an earlier run in ``out``: the staging folder's parts and a finished table."""
    done: dict[str, dict[str, Value]] = {}
    table_path = out / TABLE
    if table_path.exists():
        try:
            table = pq.read_table(table_path)
            names = json.loads((table.schema.metadata or {}).get(ROW_COLUMNS_KEY, b"[]"))
        except (OSError, pa.ArrowException, ValueError) as exc:
            raise SweepError(f"cannot resume from {table_path}: {exc}") from exc
        for row in table.select(names).to_pylist():
            done[str(row["key"])] = {k: v for k, v in row.items() if v is not None or k == "error"}
    for part in sorted(staging_dir(out).glob("part-*.json")):
        try:
            rows = json.loads(part.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            continue  # a part being written when the run died: its cases are computed again
        for row in rows:
            done[str(row["key"])] = row
    return done


def run_sweep(sweep: Sweep, out: str | Path, options: SweepOptions | None = None) -> SweepRun:
    """Validate, then compute every case not already done; rows of finished chunks are kept in ``out``.

    Worker processes and the Dask client are closed on every exit path (an error, Ctrl-C); local
    workers also die if this process is killed.
    """
    options = options or SweepOptions()
    out = Path(out)
    validate(sweep, options.max_samples)
    if options.resume:  # a row refused by an earlier run's budget is computed with this run's
        done = {k: row for k, row in _done_rows(out).items() if not str(row.get("error")).startswith(BUDGET_ERROR)}
    else:
        shutil.rmtree(staging_dir(out), ignore_errors=True)
        done = {}
    wanted = {case.key for case in sweep.cases}
    reused = len(wanted & set(done))
    tasks, seen = [], set(done)
    for case in sweep.cases:
        if case.key not in seen:
            seen.add(case.key)
            source = f"{sweep.source} {case.label(sweep.keys)}"
            tasks.append(Task(case.key, case.data, sweep.base, source, options.max_samples))
    start = time.perf_counter()
    busy, cpu, n_chunks, workers = 0.0, 0.0, 0, 0
    with contextlib.ExitStack() as stack:
        if options.scheduler:
            client = stack.enter_context(_dask_client(options.scheduler, options.connect_timeout))
            workers = max(1, sum(client.nthreads().values()))
            chunks = _chunks(tasks, workers, options.chunk_size, options)
            results: Iterable[ChunkResult] = _dask(client, chunks)
        else:
            workers = max(1, options.workers)
            chunks = _chunks(tasks, workers, options.chunk_size, options)
            results = stack.enter_context(_local(chunks, workers))
        n_chunks = len(chunks)
        bar = stack.enter_context(_progress(len(tasks), options.progress))
        for result in results:
            write_file(staging_dir(out) / _part_name(result.rows), json.dumps(list(result.rows)))
            for row in result.rows:
                done[str(row["key"])] = row
            busy += result.seconds
            cpu += result.cpu_seconds
            bar.update(len(result.rows))
    wall = time.perf_counter() - start
    table = sweep_table(sweep, done)
    return SweepRun(sweep, table, len(tasks), reused, n_chunks, workers, wall, busy, cpu, options.max_samples)


@contextlib.contextmanager
def _progress(total: int, show: bool | None) -> Iterator[Any]:
    from tqdm import tqdm

    enabled = sys.stderr.isatty() if show is None else show
    bar = tqdm(total=total, unit="case", disable=not enabled, file=sys.stderr, smoothing=0.1, dynamic_ncols=True)
    try:
        yield bar
    finally:
        bar.close()


def _column(values: list[Any]) -> list[Any]:
    """Varied values as one Parquet type: bool, int, float or str as they are; anything else as JSON text."""
    if all(isinstance(v, bool) for v in values):
        return values
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        return values if all(isinstance(v, int) for v in values) else [float(v) for v in values]
    if all(isinstance(v, str) for v in values):
        return values
    return [json.dumps(v, sort_keys=True) for v in values]


def sweep_table(sweep: Sweep, rows: dict[str, dict[str, Value]]) -> pa.Table:
    """One row per case, in case order.

    Columns: ``case`` (the id), ``key`` (hash of the resolved scenario), the varied keys (named by their
    key paths; tables as JSON text), ``ok``, ``status``, ``error``, ``duration`` [s], then the metrics'
    columns in the order they first appear (null where a case has none: failed cases).
    """
    missing = [case.index for case in sweep.cases if case.key not in rows]
    if missing:
        raise SweepError(f"the sweep lacks rows for cases {missing[:5]}")
    ordered = [rows[case.key] for case in sweep.cases]
    names = list(FIXED_COLUMNS)
    for row in ordered:
        names.extend(k for k in row if k not in names and k != "key")
    columns: dict[str, list[Any]] = {
        "case": [case.index for case in sweep.cases],
        "key": [case.key for case in sweep.cases],
    }
    for i, key in enumerate(sweep.keys):
        columns[key] = _column([case.values[i] for case in sweep.cases])
    for name in names:
        columns[name] = [row.get(name) for row in ordered]
    table = pa.table({name: pa.array(values) for name, values in columns.items()})
    return table.replace_schema_metadata({ROW_COLUMNS_KEY: json.dumps(["key", *names]).encode()})


def clear_staging(out: str | Path) -> None:
    """Remove the staging folder of a finished sweep (its rows are in the table now)."""
    shutil.rmtree(staging_dir(Path(out)), ignore_errors=True)
