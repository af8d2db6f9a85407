"""Design sweeps: many scenarios in chunks on local worker processes or a Dask cluster, one table of rows.

The flow: :func:`mobman.sweep.spec.load_sweep` resolves the cases; each
value of each key is validated like a scenario before anything runs
(:func:`validate`), every case as its worker builds it; the cases not yet
computed are cut into chunks, each chunk is one task (:func:`mobman.sweep.cases.run_chunk`)
for a local process pool (``workers``) or an existing Dask scheduler (``scheduler``); only the submission differs.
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
import os
import secrets
import shutil
import sys
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq

import mobman.memory as memory
from mobman.errors import BudgetError, RobotError
from mobman.files.output import pid_alive, write_file
from mobman.files.scenario import ScenarioError
from mobman.sweep.cases import CHECKS, METRICS, Check, Chunk, ChunkResult, Metric, Task, Value, build_case, run_chunk
from mobman.sweep.spec import Case, Cases, Range, Sweep, SweepError
from mobman.workers import TaskFailed, WorkerDied
from mobman.workers import workers as worker_processes

STAGING = ".sweep-parts"
"""Finished chunks are kept beside the output directory, in ``.<out name>.sweep-parts/run-<pid>-<token>/``
(one folder per run, so that concurrent sweeps into one ``--out`` never touch each other's parts), so that the
output directory itself is written whole (mobman.files.output) when the sweep ends."""
PART_FORMAT = "mobman-sweep-part"
TABLE_DIGEST_KEY = b"mobman.sha256"
"""Schema metadata of sweep.parquet: the SHA-256 of its columns (:func:`table_digest`), checked by a resume."""
STATUSES = ("ok", "infeasible", "error")
WORKER_DIED = "WorkerDied:"
"""How the error of a row whose worker died begins (computed again by a resume)."""


def staging_dir(out: Path) -> Path:
    """The folder holding the run folders of sweeps writing to ``out``, until each ends."""
    out = Path(out).absolute()
    return out.parent / f".{out.name}{STAGING}"


def _run_pid(folder: Path) -> int | None:
    parts = folder.name.split("-")
    return int(parts[1]) if len(parts) == 3 and parts[0] == "run" and parts[1].isdigit() else None


def _ended_runs(out: Path) -> list[Path]:
    """Run folders of sweeps into ``out`` whose process is gone (interrupted or killed)."""
    root = staging_dir(out)
    if not root.is_dir():
        return []
    folders = []
    for folder in sorted(root.iterdir()):
        pid = _run_pid(folder)
        if folder.is_dir() and pid is not None and pid != os.getpid() and not pid_alive(pid):
            folders.append(folder)
    return folders


TABLE = "sweep.parquet"
ROW_COLUMNS_KEY = b"mobman.row_columns"
FIXED_COLUMNS = ("ok", "status", "error", "duration")
METRICS_PER_ACTUATOR = 4
"""Columns of :func:`mobman.sweep.cases.actuator_metrics` per actuator (peaks and margins of effort and speed)."""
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
    notify: Callable[[str], None] | None = None
    """Told what a run says while it goes (a damaged part computed again, the estimated time); None: nothing."""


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
    staging: Path | None = None
    failed_chunks: int = 0


EVERY_CASE = 1000
"""Sweeps of up to this many cases are refused for any case their scenario refuses; larger ones have such cases
as error rows (those that only their combination of values makes bad)."""
MOST_VALUES = 20
"""A varied key with more distinct numbers than this (a long range, uniform draws) has its smallest and largest
built: a scenario's checks are bounds (positive, finite, below a magnitude), which the extremes meet if any do."""


def _distinct(column: Sequence[Any]) -> list[int]:
    """Where in a key's column each of its values first appears; of a long range or a column of many numbers,
    where its extremes do (a range of 10^6 values is not built)."""
    if isinstance(column, Range):
        return [0] if len(column) == 1 else sorted([0, len(column) - 1], key=column.__getitem__)
    first: dict[Any, int] = {}
    for position, value in enumerate(column):
        first.setdefault(json.dumps(value, sort_keys=True), position)
    if len(first) > MOST_VALUES and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in column):
        return [min(range(len(column)), key=column.__getitem__), max(range(len(column)), key=column.__getitem__)]
    return list(first.values())


def _probes(sweep: Sweep) -> list[Case]:
    """The cases :func:`validate` builds: the first case, and for each distinct value of each key (its extremes,
    for a key of many numbers) the first case that has it."""
    cases = sweep.cases
    found = {0: None}
    for k in range(len(sweep.keys)):
        if isinstance(cases, Cases):
            found.update((cases.first_at(k, position), None) for position in _distinct(cases.column(k)))
        else:
            found.update((position, None) for position in _distinct([case.values[k] for case in cases]))
    return [cases[i] for i in found]


def _check_case(sweep: Sweep, case: Case, max_samples: int | None) -> int | None:
    """The actuators of the case's robot; a scenario the case makes bad is a :class:`SweepError` naming the case and
    the key; None for any other error (the run's: it becomes the case's error row)."""
    try:
        scenario = build_case(case.data, sweep.base, f"{sweep.source} {case.label(sweep.keys)}", max_samples)
    except (ScenarioError, RobotError) as exc:
        raise SweepError(f"{sweep.source}: {case.label(sweep.keys)}: {exc}") from None
    except Exception:  # noqa: BLE001 - judged when the case runs, where it becomes an error row
        return None
    return len(scenario.robot.actuators)


def validate(sweep: Sweep, max_samples: int | None = None) -> int:
    """Build the scenario of the cases of :func:`_probes`; a bad one is a :class:`SweepError` naming the case and
    the key. Returns the most actuators a built case's robot has (their metrics are the table's columns).

    A value that is bad on its own is refused here, before anything runs. A case that only its combination of
    values makes bad is built by its worker like every case: in a sweep of up to :data:`EVERY_CASE` cases its
    error row ends the run with the same refusal (:func:`_refuse_bad_case`, before any table is written: each
    case is built once, by its worker, not also here); in a larger one it stays an error row. Errors of the
    dynamics itself (a limit that cannot be met, singular kinematics) and a time grid beyond ``max_samples``
    are left to the run: they become rows with their error.
    """
    return max((n for n in (_check_case(sweep, case, max_samples) for case in _probes(sweep)) if n), default=0)


def _refuse_bad_case(sweep: Sweep, rows: Iterable[dict[str, Value]], cases: dict[str, Case],
                     max_samples: int | None) -> None:  # fmt: skip
    """Of a sweep of up to :data:`EVERY_CASE` cases: the refusal :func:`validate` would give a case whose row is an
    error its scenario raised (the case is built again here to know; only error rows are)."""
    for row in rows:
        if row["status"] == "error" and not str(row["error"]).startswith(WORKER_DIED):
            _check_case(sweep, cases[str(row["key"])], max_samples)


def check_table_memory(sweep: Sweep, actuators: int) -> None:
    """Refuse a sweep whose table (its rows held as they come, then the table) passes ``--max-memory``, before
    anything runs: its columns are the case's, the varied keys, the fixed ones and each actuator's metrics."""
    columns = 3 + len(sweep.keys) + len(FIXED_COLUMNS) + METRICS_PER_ACTUATOR * actuators
    needed = memory.table_cell_bytes(len(sweep.cases), columns)
    memory.check(needed, f"a table of {len(sweep.cases)} cases of {columns} columns")


def _failed_rows(chunk: Chunk, reason: str) -> ChunkResult:
    """Rows of a chunk that could not be computed: one error row per case, naming the cause."""
    rows: tuple[dict[str, float | int | bool | str | None], ...] = tuple(
        {"key": t.key, "ok": False, "status": "error", "error": reason} for t in chunk.tasks
    )
    return ChunkResult(rows, 0.0, 0.0)


def _died(failure: WorkerDied | TaskFailed) -> str:
    if isinstance(failure, WorkerDied):
        return f"{WORKER_DIED} the worker process computing this case was {failure.cause}, twice (retried once)"
    return f"{WORKER_DIED} the worker failed: {failure.reason}"


@contextlib.contextmanager
def _local(chunks: Sequence[Chunk], workers: int) -> Iterator[Iterable[ChunkResult]]:
    if workers <= 1 or len(chunks) <= 1:
        yield map(run_chunk, chunks)
        return
    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    with worker_processes(min(workers, len(chunks)), run_chunk, method) as pool:
        yield (
            answer if isinstance(answer, ChunkResult) else _failed_rows(chunks[index], _died(answer))
            for index, answer in pool.run(chunks)
        )


MAX_GREETING = 1 << 20
"""The largest first message [bytes] a Dask scheduler may announce: its greeting is a few hundred bytes."""


def _parse_tcp(address: str) -> tuple[str, int] | None:
    """(host, port) of a ``tcp://HOST:PORT`` address; None for other schemes (probed by Dask alone)."""
    from urllib.parse import urlsplit

    if "://" in address and not address.startswith("tcp://"):
        return None
    try:
        parts = urlsplit(address if "://" in address else f"tcp://{address}")
        port = parts.port
    except ValueError:
        raise SweepError(f"{address!r} is not a scheduler address: give tcp://HOST:PORT") from None
    if not parts.hostname or port is None:
        raise SweepError(f"{address!r} is not a scheduler address: give tcp://HOST:PORT")
    return parts.hostname, port


def _greeting_reason(address: str, timeout: float) -> str | None:
    """Why what answers at ``address`` is not a Dask server, from its first message; None when it may be one.

    A Dask comm begins with the 8-byte length of the frames that follow; this reads that length (and the frames'
    prelude) on a socket of its own, so that a server announcing gigabytes is refused before Dask allocates them.
    """
    import socket
    import struct

    from distributed.protocol.utils import unpack_frames

    target = _parse_tcp(address)
    if target is None:
        return None
    try:
        with socket.create_connection(target, timeout=timeout) as sock:
            sock.settimeout(timeout)
            head = _read_exactly(sock, 8)
            if head is None:
                return "what answers there closed the connection without a word"
            (size,) = struct.unpack("Q", head)
            if size > 1 << 40:
                return "what answers there does not speak Dask's protocol"
            if size > MAX_GREETING:
                return f"what answers there announces a first message of {size / 1e9:.3g} GB (refused, not read)"
            body = _read_exactly(sock, size)
            if body is None:
                return "what answers there closed the connection midway through its first message"
            try:
                _, buffers = unpack_frames(memoryview(bytearray(body)), partial=True)
            except Exception:  # noqa: BLE001 - bytes that are not frames
                return "what answers there does not speak Dask's protocol"
            if sum(buffers) > MAX_GREETING:
                return (
                    f"what answers there announces a first message of {sum(buffers) / 1e9:.3g} GB (refused, not read)"
                )
    except ConnectionRefusedError:
        return "nothing listens there (connection refused)"
    except TimeoutError:
        return f"no answer within {timeout:g} s"
    except OSError as exc:
        return exc.strerror or str(exc) or type(exc).__name__
    return None


def _read_exactly(sock: Any, size: int) -> bytes | None:
    chunks, got = [], 0
    while got < size:
        data = sock.recv(min(size - got, 1 << 16))
        if not data:
            return None
        chunks.append(data)
        got += len(data)
    return b"".join(chunks)


def _scheduler_identity(address: str, timeout: float) -> dict[str, Any]:
    """Ask ``address`` who it is, on an event loop of its own in a thread of its own (both gone on return).

    Any failure (refused, timed out, not speaking Dask's protocol) is raised here, before a
    :class:`distributed.Client` exists: a client that fails to start keeps its event-loop thread and
    prints "Exception ignored in Client.__del__" when it is collected.
    """
    import asyncio
    import concurrent.futures

    from distributed.core import rpc

    reason = _greeting_reason(address, timeout)
    if reason is not None:
        raise SweepError(f"cannot reach the Dask scheduler at {address!r}: {reason}")

    async def ask() -> dict[str, Any]:
        async with rpc(address, timeout=timeout) as remote:
            return dict(await asyncio.wait_for(remote.identity(), 2 * timeout))  # connecting takes up to timeout

    with concurrent.futures.ThreadPoolExecutor(1, thread_name_prefix="mobman-dask-probe") as probe:
        return probe.submit(asyncio.run, ask()).result()


@contextlib.contextmanager
def _quiet_dask() -> Iterator[None]:
    """Dask's own loggers held to errors that are not ours to print: mobman's one line says what failed."""
    import logging

    loggers = [logging.getLogger(name) for name in ("distributed", "distributed.comm", "distributed.core")]
    levels = [logger.level for logger in loggers]
    for logger in loggers:
        logger.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        for logger, level in zip(loggers, levels):
            logger.setLevel(level)


@contextlib.contextmanager
def _dask_client(address: str, timeout: float) -> Iterator[Any]:
    try:
        from distributed import Client
    except ImportError as exc:
        raise SweepError(f"--scheduler needs dask.distributed ({exc}): pip install 'mobman[sweep]'") from exc
    try:
        with _quiet_dask():
            identity = _scheduler_identity(address, timeout)
    except SweepError:
        raise
    except Exception as exc:  # noqa: BLE001 - whatever answers (or not) at the address, the user's error is one line
        if not isinstance(exc, OSError):  # a server that is not Dask's: its bytes decoded as Dask frames
            reason = "what answers there does not speak Dask's protocol"
        else:
            reason = str(exc).splitlines()[0] if str(exc) else f"no answer within {2 * timeout:g} s"
        raise SweepError(f"cannot reach the Dask scheduler at {address!r}: {reason}") from None
    kind = identity.get("type")
    if kind != "Scheduler":
        what = f"a Dask {kind}" if isinstance(kind, str) and kind else "a Dask server that does not say what it is"
        raise SweepError(f"{address!r} is {what}, not a scheduler: give the scheduler's address")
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
    """Every chunk's result. A chunk whose task fails (its worker died: KilledWorker) is submitted once more,
    alone, after the others: a worker that dies takes the tasks queued beside it down too, so only a chunk that
    fails again on its own is recorded as error rows naming the cause."""
    from distributed import as_completed

    futures = client.map(run_chunk, chunks, pure=False)
    index = {future.key: i for i, future in enumerate(futures)}
    live = list(futures)
    failed: list[int] = []
    try:
        for future in as_completed(futures, loop=client.loop):
            try:
                yield future.result()
            except Exception:  # noqa: BLE001 - retried alone below
                failed.append(index[future.key])
        for i in failed:
            again = client.submit(run_chunk, chunks[i], pure=False)
            live.append(again)
            try:
                yield again.result()
            except Exception as exc:  # noqa: BLE001 - a failed task is a chunk's error rows, the sweep goes on
                cause = f"{type(exc).__name__}: " + (str(exc).splitlines()[0] if str(exc) else "")
                yield _failed_rows(chunks[i], f"{WORKER_DIED} the Dask task failed twice (retried once): {cause}")
    finally:
        unfinished = [future for future in live if not future.done()]
        if unfinished:  # an error or Ctrl-C midway (a round trip to the scheduler, skipped when all are done)
            client.cancel(unfinished)


def _chunks(tasks: list[Task], workers: int, size: int | None, options: SweepOptions) -> list[Chunk]:
    if size is None:
        size = max(1, math.ceil(len(tasks) / (CHUNKS_PER_WORKER * max(1, workers))))
    return [Chunk(tuple(tasks[i : i + size]), options.metrics, options.checks) for i in range(0, len(tasks), size)]


def _canonical(value: Any) -> bytes:
    return json.dumps(value, sort_keys=True, separators=(",", ":"), allow_nan=True).encode("utf-8")


def _part_text(rows: Sequence[dict[str, Value]]) -> str:
    """A part file: its rows and their SHA-256, so that a resume knows them for the rows this run wrote."""
    return json.dumps({"format": PART_FORMAT, "sha256": hashlib.sha256(_canonical(list(rows))).hexdigest(),
                       "rows": list(rows)})  # fmt: skip


def _part_name(rows: Sequence[dict[str, Value]]) -> str:
    digest = hashlib.sha256("".join(str(r["key"]) for r in rows).encode()).hexdigest()[:16]
    return f"part-{digest}.json"


class DamagedRows(Exception):
    """Rows read back that are not what a sweep wrote (the message says how)."""


def check_row(row: Any) -> dict[str, Value]:
    """A row as :func:`mobman.sweep.cases.run_case` makes it, or :class:`DamagedRows` saying what is wrong."""
    if not isinstance(row, dict):
        raise DamagedRows(f"a row is {type(row).__name__}, not a table")
    key = row.get("key")
    if not isinstance(key, str) or not key:
        raise DamagedRows("a row has no case key")
    if not isinstance(row.get("ok"), bool):
        raise DamagedRows(f"row {key}: ok is {row.get('ok')!r}, not true or false")
    status = row.get("status")
    if status not in STATUSES or row["ok"] != (status == "ok"):
        raise DamagedRows(f"row {key}: status {status!r} with ok={row['ok']}")
    if row.get("error") is not None and not isinstance(row["error"], str):
        raise DamagedRows(f"row {key}: error is {type(row['error']).__name__}, not text")
    if status != "error" and not (isinstance(row.get("duration"), float) and math.isfinite(row["duration"])):
        raise DamagedRows(f"row {key}: duration {row.get('duration')!r} is not a finite number of seconds")
    for name, value in row.items():
        if not isinstance(name, str) or not (value is None or isinstance(value, (bool, int, float, str))):
            raise DamagedRows(f"row {key}: {name} holds {type(value).__name__}, not a number or text")
    return row


def _read_part(path: Path) -> list[dict[str, Value]]:
    """The rows of a part file, checked against their checksum and the row schema, or :class:`DamagedRows`."""
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError) as exc:
        raise DamagedRows(f"it does not read as JSON ({type(exc).__name__})") from None
    if not isinstance(doc, dict) or doc.get("format") != PART_FORMAT or not isinstance(doc.get("rows"), list):
        raise DamagedRows(f'it is not a part file (no "format": "{PART_FORMAT}" with rows)')
    if hashlib.sha256(_canonical(doc["rows"])).hexdigest() != doc.get("sha256"):
        raise DamagedRows("its rows do not match the checksum written with them (changed since)")
    return [check_row(row) for row in doc["rows"]]


def table_digest(table: pa.Table) -> str:
    """SHA-256 of a sweep table's column names, types, values and row-column list (not of the digest itself)."""
    digest = hashlib.sha256()
    metadata = table.schema.metadata or {}
    digest.update(metadata.get(ROW_COLUMNS_KEY, b""))
    for name in table.column_names:
        column = table.column(name)
        digest.update(_canonical([name, str(column.type)]))
        digest.update(_canonical(column.to_pylist()))
    return digest.hexdigest()


def _table_rows(table_path: Path) -> dict[str, dict[str, Value]]:
    """The rows of a finished table, checked against its checksum and the row schema; refused otherwise."""
    refuse = f"cannot resume from {table_path}"
    again = "rerun without --resume to compute every case"
    try:
        table = pq.read_table(table_path)
    except Exception as exc:  # noqa: BLE001 - whatever pyarrow raises for a damaged file, one line
        raise SweepError(f"{refuse}: it does not read as Parquet ({type(exc).__name__}); {again}") from None
    metadata = table.schema.metadata or {}
    if metadata.get(TABLE_DIGEST_KEY) is None:
        raise SweepError(f"{refuse}: it has no checksum (not written whole by this mobman); {again}")
    if table_digest(table) != metadata[TABLE_DIGEST_KEY].decode("ascii", "replace"):
        raise SweepError(f"{refuse}: its contents do not match the checksum written with them (changed since); {again}")
    names = json.loads(metadata.get(ROW_COLUMNS_KEY, b"[]"))
    done = {}
    try:
        for row in table.select(names).to_pylist():
            row = check_row({k: v for k, v in row.items() if v is not None or k == "error"})
            done[str(row["key"])] = row
    except (DamagedRows, KeyError, TypeError, pa.ArrowException) as exc:
        raise SweepError(f"{refuse}: {exc}; {again}") from None
    return done


def _done_rows(out: Path, note: Callable[[str], None]) -> dict[str, dict[str, Value]]:
    """Rows of earlier runs into ``out``: a finished table, then the parts of runs that ended (checked)."""
    done: dict[str, dict[str, Value]] = {}
    table_path = out / TABLE
    if table_path.exists():
        done.update(_table_rows(table_path))
    for folder in _ended_runs(out):
        for part in sorted(folder.glob("part-*.json")):
            try:
                rows = _read_part(part)
            except DamagedRows as exc:
                note(f"{part} is damaged ({exc}): its cases are computed again")
                continue
            for row in rows:
                done[str(row["key"])] = row
    return done


def _recompute(row: dict[str, Value]) -> bool:
    """Rows an earlier run could not compute here and now (a budget, a worker that died) are computed again."""
    error = str(row.get("error"))
    return error.startswith(BUDGET_ERROR) or error.startswith(WORKER_DIED)


ESTIMATE_AFTER = 10.0
"""A sweep still running after this long [s] says when it should end (from its finished chunks)."""


def run_sweep(sweep: Sweep, out: str | Path, options: SweepOptions | None = None) -> SweepRun:
    """Validate, then compute every case not already done; rows of finished chunks are kept in ``out``.

    Worker processes and the Dask client are closed on every exit path (an error, Ctrl-C); local
    workers also die if this process is killed. A local worker that dies (SIGKILL) is replaced and its
    chunk retried once; a chunk that fails twice becomes error rows naming the cause, and the sweep goes on.
    """
    options = options or SweepOptions()
    note = options.notify or (lambda line: None)
    out = Path(out)
    check_table_memory(sweep, validate(sweep, options.max_samples))
    if options.resume:
        done = {k: row for k, row in _done_rows(out, note).items() if not _recompute(row)}
    else:
        for folder in _ended_runs(out):
            shutil.rmtree(folder, ignore_errors=True)
        done = {}
    wanted = {case.key for case in sweep.cases}
    reused = len(wanted & set(done))
    tasks, seen = [], set(done)
    for case in sweep.cases:
        if case.key not in seen:
            seen.add(case.key)
            source = f"{sweep.source} {case.label(sweep.keys)}"
            tasks.append(Task(case.key, case.data, sweep.base, source, options.max_samples))
    every = {case.key: case for case in sweep.cases} if len(sweep.cases) <= EVERY_CASE else None
    if every is not None:
        _refuse_bad_case(sweep, (done[k] for k in wanted & set(done)), every, options.max_samples)
    folder = staging_dir(out) / f"run-{os.getpid()}-{secrets.token_hex(4)}"
    try:
        return _compute(sweep, tasks, done, reused, folder, every, options)
    except SweepError:  # a case refused midway: what this run wrote goes with it
        shutil.rmtree(folder, ignore_errors=True)
        with contextlib.suppress(OSError):
            staging_dir(out).rmdir()
        raise


def _compute(sweep: Sweep, tasks: list[Task], done: dict[str, dict[str, Value]], reused: int, folder: Path,
             every: dict[str, Case] | None, options: SweepOptions) -> SweepRun:  # fmt: skip
    """:func:`run_sweep`'s run of ``tasks``: rows into ``done``, each finished chunk's into a part in ``folder``."""
    note = options.notify or (lambda line: None)
    start = time.perf_counter()
    busy, cpu, n_chunks, workers, failed = 0.0, 0.0, 0, 0, 0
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
        computed, told = 0, False
        for result in results:
            if every is not None:
                _refuse_bad_case(sweep, result.rows, every, options.max_samples)
            write_file(folder / _part_name(result.rows), _part_text(result.rows))
            for row in result.rows:
                done[str(row["key"])] = row
            failed += any(str(row.get("error")).startswith(WORKER_DIED) for row in result.rows)
            busy += result.seconds
            cpu += result.cpu_seconds
            computed += len(result.rows)
            bar.update(len(result.rows))
            elapsed = time.perf_counter() - start
            if not told and elapsed > ESTIMATE_AFTER and computed < len(tasks):
                told = True
                left = elapsed / computed * (len(tasks) - computed)
                note(f"{computed} of {len(tasks)} cases in {elapsed:.0f} s: about {left:.0f} s more")
        wall = time.perf_counter() - start
        table = sweep_table(sweep, done)  # while the local workers, told that nothing is left, end
    return SweepRun(sweep, table, len(tasks), reused, n_chunks, workers, wall, busy, cpu, options.max_samples,
                    folder, failed)  # fmt: skip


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
    columns in the order they first appear (null where a case has none: failed cases). The schema's
    metadata holds the row columns and the table's SHA-256 (:func:`table_digest`), checked by a resume.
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
    table = table.replace_schema_metadata({ROW_COLUMNS_KEY: json.dumps(["key", *names]).encode()})
    return table.replace_schema_metadata({**table.schema.metadata, TABLE_DIGEST_KEY: table_digest(table).encode()})


def clear_staging(out: str | Path, folder: Path | None = None) -> None:
    """Remove a finished sweep's run folder and those of ended runs (their rows are in the table now)."""
    for ended in [*([folder] if folder is not None else []), *_ended_runs(Path(out))]:
        shutil.rmtree(ended, ignore_errors=True)
    with contextlib.suppress(OSError):
        staging_dir(Path(out)).rmdir()  # only when no other run's folder is left in it
