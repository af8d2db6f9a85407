"""Worker processes that end with the run: quietly, never through mobman's own signal handlers.

The CLI turns SIGTERM and SIGHUP into an exception raised where the program is,
so that its clean-up runs (``mobman.cli``). A forked worker inherits that
handler: a SIGTERM from ``Pool.terminate`` that reaches it before its
initializer has replaced the handler would print a traceback or hang the join.
So the pool is created with these signals blocked (the fork inherits the mask,
and so do the pool's helper threads, which fork any replacement worker), and
each worker unblocks them only after setting its own dispositions.
"""

from __future__ import annotations

import contextlib
import ctypes
import multiprocessing
import multiprocessing.connection as mp_connection
import os
import signal
import sys
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from multiprocessing.connection import Connection
from multiprocessing.pool import Pool
from multiprocessing.process import BaseProcess
from typing import Any

SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


def _start_worker(then: Callable[[], None] | None = None) -> None:  # pragma: no cover - runs in the worker
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C and ends the workers
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # ended by the pool: quietly
    signal.signal(signal.SIGHUP, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, SIGNALS)
    die_with_parent()
    if then is not None:
        then()


def die_with_parent() -> None:  # pragma: no cover - runs in the worker
    """Have the kernel kill this process (SIGKILL) when its parent ends; exit at once if it has ended already.

    Linux's PR_SET_PDEATHSIG, which a fork does not inherit: each process forked asks again.
    """
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL))  # PR_SET_PDEATHSIG
        if os.getppid() == 1:  # the parent died before prctl
            os._exit(1)


@contextlib.contextmanager
def pool(processes: int, method: str = "fork", initializer: Callable[[], None] | None = None) -> Iterator[Pool]:
    """A ``multiprocessing`` pool of ``processes`` workers that ignore Ctrl-C, die with this process and are
    terminated and joined when the block is left, whatever happens (leave it after ``close()`` to wait).
    ``initializer``: run by each worker once its signals are set (a module-level function)."""
    created = None
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, SIGNALS)
    try:
        try:
            context = multiprocessing.get_context(method)
            created = context.Pool(processes, initializer=_start_worker, initargs=(initializer,))
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, mask)  # a signal held meanwhile lands here
        yield created
    finally:
        if created is not None:
            created.terminate()
            created.join()


@dataclass(frozen=True)
class WorkerDied:
    """A task whose worker process died under it (twice: it was retried once on a fresh worker).

    Attributes: exitcode (negative: the signal that ended it, as :attr:`multiprocessing.Process.exitcode`).
    """

    exitcode: int | None

    @property
    def cause(self) -> str:
        """``"killed by SIGKILL (as the out-of-memory killer does)"`` or ``"exit status 3"``."""
        if self.exitcode is not None and self.exitcode < 0:
            name = signal.Signals(-self.exitcode).name
            oom = " (as the out-of-memory killer does)" if -self.exitcode == signal.SIGKILL else ""
            return f"killed by {name}{oom}"
        return f"exit status {self.exitcode}"


@dataclass(frozen=True)
class TaskFailed:
    """A task that raised in its worker (the exception's type and first line)."""

    reason: str


def _serve(connection: Connection, function: Callable[[Any], Any]) -> None:  # pragma: no cover - in the worker
    """A worker's life: tasks in, results out, until the parent sends None or goes away."""
    _start_worker()
    while True:
        try:
            task = connection.recv()
        except (EOFError, OSError):
            break
        if task is None:
            break
        try:
            answer: Any = function(task)
        except Exception as exc:  # noqa: BLE001 - reported to the parent as the task's failure
            text = str(exc).splitlines()[0] if str(exc) else ""
            answer = TaskFailed(f"{type(exc).__name__}: {text}")
        try:
            connection.send(answer)
        except (OSError, ValueError):
            break
    connection.close()


class Workers:
    """Worker processes started once and kept, each fed one task at a time through a pipe of its own.

    Whatever a worker loaded (a robot, imports) stays loaded for its next task. A worker that dies (SIGKILL
    from the out-of-memory killer, a crash) is replaced by a fresh one; its task is retried once there, and
    reported as :class:`WorkerDied` if it kills that worker too. Workers ignore Ctrl-C, die with this process
    and are ended when the block is left (:func:`workers`).
    """

    def __init__(self, processes: int, function: Callable[[Any], Any], method: str = "fork") -> None:
        self._context = multiprocessing.get_context(method)
        self._function = function
        self._processes = max(1, processes)
        self._running: list[tuple[BaseProcess, Connection]] = []
        self._released: set[BaseProcess] = set()

    def _start(self) -> tuple[BaseProcess, Connection]:
        ours, theirs = self._context.Pipe(duplex=True)
        process = self._context.Process(target=_serve, args=(theirs, self._function), daemon=True)  # type: ignore[attr-defined]
        mask = signal.pthread_sigmask(signal.SIG_BLOCK, SIGNALS)  # see the module's docstring
        try:
            process.start()
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, mask)
        theirs.close()
        self._running.append((process, ours))
        return process, ours

    def run(self, tasks: Sequence[Any], retries: int = 1) -> Iterator[tuple[int, Any]]:
        """``(index, result)`` of each task as it ends (a result may be :class:`WorkerDied` or :class:`TaskFailed`).

        Idle workers are given their next task before the results that freed them are handed on (what the caller
        does with a result, such as writing it, does not keep a worker waiting), and are told to end as soon as no
        task is left for them (they exit while the others finish; :meth:`close` joins them).
        """
        queue = deque(range(len(tasks)))
        attempts = [0] * len(tasks)
        busy: dict[Connection, tuple[BaseProcess, int]] = {}
        idle: list[tuple[BaseProcess, Connection]] = []
        finished: list[tuple[int, Any]] = []
        wanted = min(self._processes, len(tasks))
        for _ in range(wanted):
            idle.append(self._start())
            self._dispatch(tasks, queue, idle, busy, attempts)  # the first starts while the next one forks
        while queue or busy or finished:
            self._dispatch(tasks, queue, idle, busy, attempts)
            if not queue:
                while idle:
                    self._release(*idle.pop())
            yield from finished
            finished.clear()
            if not busy:
                continue
            ready = mp_connection.wait([*busy, *(p.sentinel for p, _ in busy.values())])
            for connection in [c for c in busy if c in ready or busy[c][0].sentinel in ready]:
                process, index = busy.pop(connection)
                try:
                    answer = connection.recv() if connection.poll() else None
                    done = answer is not None
                except (EOFError, OSError):
                    done = False
                if done:
                    idle.append((process, connection))
                    finished.append((index, answer))
                    continue
                process.join(5)
                self._retire(process, connection)
                if attempts[index] <= retries:
                    queue.appendleft(index)
                else:
                    finished.append((index, WorkerDied(process.exitcode)))
                if queue:
                    idle.append(self._start())

    def _dispatch(self, tasks: Sequence[Any], queue: deque[int], idle: list[tuple[BaseProcess, Connection]],
                  busy: dict[Connection, tuple[BaseProcess, int]], attempts: list[int]) -> None:  # fmt: skip
        """The next queued tasks to the idle workers (a worker found dead is replaced, its task kept queued)."""
        while queue and idle:
            process, connection = idle.pop()
            index = queue.popleft()
            attempts[index] += 1
            try:
                connection.send(tasks[index])
                busy[connection] = (process, index)
            except (OSError, ValueError):  # the worker died while idle: the task waits for a fresh one
                queue.appendleft(index)
                attempts[index] -= 1
                self._retire(process, connection)
                idle.append(self._start())

    def _release(self, process: BaseProcess, connection: Connection) -> None:
        """Tell an idle worker to end (it is still joined by :meth:`close`)."""
        with contextlib.suppress(OSError, ValueError):
            connection.send(None)
        self._released.add(process)

    def _retire(self, process: BaseProcess, connection: Connection) -> None:
        with contextlib.suppress(OSError):
            connection.close()
        self._running = [(p, c) for p, c in self._running if p is not process]

    def close(self) -> None:
        """Ask every worker to stop, then end those that do not within a second; join them all."""
        for process, connection in self._running:
            if process not in self._released:
                with contextlib.suppress(OSError, ValueError):
                    connection.send(None)
        for process, connection in self._running:
            process.join(1)
            if process.is_alive():
                process.terminate()
                process.join(5)
            if process.is_alive():
                process.kill()
                process.join()
            with contextlib.suppress(OSError):
                connection.close()
        self._running = []
        self._released.clear()


@contextlib.contextmanager
def workers(processes: int, function: Callable[[Any], Any], method: str = "fork") -> Iterator[Workers]:
    """:class:`Workers` that are all ended and joined when the block is left, whatever happens."""
    created = Workers(processes, function, method)
    try:
        yield created
    finally:
        created.close()
