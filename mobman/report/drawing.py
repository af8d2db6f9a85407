"""A report's figures drawn by worker processes started before the figures' data exist.

A report's figures (PNG, and SVG on request: :data:`WITH_SVG`; through matplotlib) cost more than the
dynamics they show, and importing matplotlib and loading its fonts costs a good part of a figure. So a
command starts its workers first (:func:`drawing`): one process is forked at once, imports
matplotlib and draws a small figure to load its fonts while this process goes on
(importing the rest, loading the robot, solving the dynamics), then forks the other workers, which
start with matplotlib loaded (it is imported once, not once a worker: 0.3-0.5 CPU s each); the command
then hands each figure over as a recipe, the name of a function building it and its arguments
(pickled: results are arrays), as soon as its data exist, and collects the bytes when it
has written everything else. This process never imports matplotlib for them.

Recipes are named ``"module:function"`` so that handing one over does not import its module here.
"""

from __future__ import annotations

import contextlib
import functools
import importlib
import multiprocessing
import multiprocessing.connection as mp_connection
import os
import signal
import threading
from collections.abc import Iterator
from multiprocessing.connection import Connection
from typing import Any

from mobman.errors import MobmanError

FIGURE_WORKERS = None
"""Processes that draw a report's figures by default: None, one per core."""
FORMATS = ("png",)
"""The formats a figure is written in by default."""
WITH_SVG = ("png", "svg")
"""The formats a figure is written in with ``--svg`` (drawing the SVG costs about as much again as the PNG:
benchmarks/end_to_end.py)."""


def formats(svg: bool) -> tuple[str, ...]:
    """:data:`WITH_SVG` when the SVG is asked for, else :data:`FORMATS`."""
    return WITH_SVG if svg else FORMATS


def _figure(builder: str, args: tuple[Any, ...]) -> Any:
    module, function = builder.split(":")
    return getattr(importlib.import_module(module), function)(*args)


def _draw(name: str, builder: str, args: tuple[Any, ...], kinds: tuple[str, ...]) -> tuple[str, dict[str, bytes]]:
    from mobman.report.figures import figure_files

    return name, figure_files(_figure(builder, args), kinds)


def _warm_up(kinds: tuple[str, ...]) -> None:  # pragma: no cover - runs in the worker
    """Import matplotlib (its SVG backend when SVGs are drawn) and the figure modules, load the default font
    and build the mathtext parser (what a
    first figure pays beyond drawing), while the command's process is still busy."""
    from matplotlib import mathtext
    from matplotlib.backends import backend_agg  # noqa: F401
    from matplotlib.font_manager import FontProperties, findfont, get_font

    from mobman.report import contact_figures, figures  # noqa: F401

    if "svg" in kinds:
        from matplotlib.backends import backend_svg  # noqa: F401

    get_font(findfont(FontProperties()))
    mathtext.MathTextParser("path").parse("$^2$", 72, FontProperties())


class Drawing:
    """Figures being drawn: :meth:`draw` hands one over, :meth:`files` waits for all of them.

    ``painters``: the worker processes (None: the figures are drawn here, when their files are asked for);
    ``kinds``: the formats each figure is written in (:data:`FORMATS`, or :data:`WITH_SVG`).
    """

    def __init__(self, painters: Painters | None, kinds: tuple[str, ...] = FORMATS) -> None:
        self._painters, self.kinds = painters, kinds
        self._jobs: list[tuple[str, tuple[str, tuple[Any, ...], tuple[str, ...]]]] = []

    def draw(self, name: str, builder: str, args: tuple[Any, ...] = (), kinds: tuple[str, ...] | None = None) -> None:
        """Draw ``{name}.png`` (and ``{name}.svg``) of the figure ``builder(*args)`` (``"module:function"``) in the
        formats ``kinds`` (default: :attr:`kinds`)."""
        job = (builder, args, self.kinds if kinds is None else kinds)
        if self._painters is not None:
            self._painters.send(len(self._jobs), name, *job)
        self._jobs.append((name, job))

    def files(self) -> dict[str, bytes]:
        """Every figure's files by name (``{name}.png``...), in the order they were handed over."""
        drawn = self._painters.collect() if self._painters is not None else {}
        out: dict[str, bytes] = {}
        for index, (name, job) in enumerate(self._jobs):
            files = drawn[index] if self._painters is not None else _draw(name, *job)[1]
            for fmt, content in files.items():
                out[f"{name}.{fmt}"] = content
        self._jobs.clear()
        return out


class PainterDied(MobmanError, RuntimeError):
    """A figure worker ended before it had drawn the figures handed to it (killed, out of memory...): the
    command's one-line error."""


class Painters:
    """``n`` worker processes drawing figures (:mod:`this module's docstring <mobman.report.drawing>`).

    The first is forked from this process, loads matplotlib, then forks the others. Recipes go to all of
    them through one queue (``put`` returns at once: a thread of this process pickles and writes them);
    each worker answers on a pipe of its own, whose end of file says that it died. They ignore Ctrl-C and
    die with this process (each with its parent); :meth:`close` ends them.
    """

    def __init__(self, n: int, kinds: tuple[str, ...]) -> None:
        from mobman.workers import SIGNALS

        context = multiprocessing.get_context("fork")
        self._tasks = context.Queue()
        pipes = [context.Pipe(duplex=False) for _ in range(n)]
        self._answers = [reader for reader, _ in pipes]
        ends = [writer for _, writer in pipes]
        mask = signal.pthread_sigmask(signal.SIG_BLOCK, SIGNALS)  # see mobman.workers
        try:
            self._first = context.Process(target=_first_painter, args=(self._tasks, ends, kinds), daemon=True)
            self._first.start()  # type: ignore[attr-defined]
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, mask)
        for writer in ends:
            writer.close()
        self._pending = 0

    def send(self, index: int, name: str, builder: str, args: tuple[Any, ...], kinds: tuple[str, ...]) -> None:
        self._tasks.put((index, name, builder, args, kinds))
        self._pending += 1

    def collect(self) -> dict[int, dict[str, bytes]]:
        """The files of every figure sent and not collected yet, by the index it was sent with, once drawn;
        raises what a recipe raised, or :class:`PainterDied`."""
        drawn: dict[int, dict[str, bytes]] = {}
        while self._pending:
            ready = mp_connection.wait(self._answers)
            for answer in [a for a in self._answers if a in ready]:
                try:
                    reply: tuple[int, dict[str, bytes] | None, BaseException | None] = answer.recv()
                except (EOFError, OSError) as exc:
                    raise PainterDied("a figure worker ended before the figures handed to it were drawn") from exc
                self._pending -= 1
                index, files, error = reply
                if error is not None:
                    raise error
                assert files is not None
                drawn[index] = files
        return drawn

    def close(self, wait: bool) -> None:
        """End the workers: when ``wait`` (and every figure was collected), ask them to stop, else at once."""
        if wait and not self._pending:
            for _ in self._answers:
                self._tasks.put(None)
            self._tasks.close()
            self._tasks.join_thread()
            self._first.join(10)
        else:
            self._tasks.cancel_join_thread()
            self._tasks.close()
        if self._first.is_alive():
            self._first.terminate()  # the others die with it (die_with_parent)
            self._first.join(5)
        if self._first.is_alive():
            self._first.kill()
            self._first.join()
        for answer in self._answers:
            answer.close()


def _first_painter(tasks: Any, ends: list[Connection], kinds: tuple[str, ...]) -> None:  # pragma: no cover
    """The first worker: warm up, fork the others (warm), draw; wait for the others to end."""
    from mobman.workers import _start_worker, die_with_parent

    _start_worker(functools.partial(_warm_up, kinds))
    mine, others = 0, list[int]()
    for k in range(1, len(ends)):
        pid = os.fork()
        if pid == 0:
            mine, others = k, []
            die_with_parent()
            break
        others.append(pid)
    for k, end in enumerate(ends):
        if k != mine:
            end.close()
    _paint(tasks, ends[mine])
    if mine:
        os._exit(0)
    for pid in others:
        with contextlib.suppress(ChildProcessError):
            os.waitpid(pid, 0)


def _paint(tasks: Any, answer: Connection) -> None:  # pragma: no cover - runs in the worker
    """Draw the recipes of ``tasks`` until None, each answered on ``answer``: (index, files, None) or
    (index, None, the exception it raised)."""
    while True:
        task = tasks.get()
        if task is None:
            return
        index, name, builder, args, kinds = task
        try:
            reply: tuple[int, Any, Any] = (index, _draw(name, builder, args, kinds)[1], None)
        except Exception as exc:  # noqa: BLE001 - raised again in the parent
            reply = (index, None, exc)
        try:
            answer.send(reply)
        except (OSError, ValueError):
            return
        except Exception as exc:  # noqa: BLE001 - an exception that does not pickle: its text
            answer.send((index, None, RuntimeError(f"figure {name}: {type(exc).__name__}: {exc}")))


@contextlib.contextmanager
def drawing(workers: int | None = None, kinds: tuple[str, ...] = FORMATS) -> Iterator[Drawing]:
    """Up to ``workers`` forked processes (default :data:`FIGURE_WORKERS`: the cores) ready to draw figures,
    each in the formats ``kinds``.

    The workers ignore Ctrl-C, die with this process and are ended when the block is left,
    whatever happens. With one core, without fork, or in a process running other threads
    (a fork could copy a lock another thread holds: a Dask client, say), the figures are
    drawn here when their files are asked for.
    """
    chosen = workers if workers is not None else FIGURE_WORKERS
    n = chosen if chosen is not None else (os.cpu_count() or 1)
    if n <= 1 or "fork" not in multiprocessing.get_all_start_methods() or threading.active_count() > 1:
        yield Drawing(None, kinds)
        return
    painters = Painters(n, kinds)
    done = False
    try:
        yield Drawing(painters, kinds)
        done = True
    finally:
        painters.close(wait=done)
