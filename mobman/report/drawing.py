"""A report's figures drawn by worker processes started before the figures' data exist.

A report's figures (PNG, and SVG on request: :data:`WITH_SVG`; through matplotlib) cost more than the
dynamics they show, and importing matplotlib and loading its fonts costs a good part of a figure. So a
command starts its workers first (:func:`drawing`): forked at once, each imports
matplotlib and draws a small figure to load its fonts while this process goes on
(importing the rest, loading the robot, solving the dynamics); the command then hands
each figure over as a recipe, the name of a function building it and its arguments
(pickled: results are arrays), as soon as its data exist, and collects the bytes when it
has written everything else. This process never imports matplotlib for them.

Recipes are named ``"module:function"`` so that handing one over does not import its module here.
"""

from __future__ import annotations

import contextlib
import functools
import importlib
import multiprocessing
import os
import threading
from collections.abc import Iterator
from multiprocessing.pool import AsyncResult, Pool
from typing import Any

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

    ``kinds``: the formats each figure is written in (:data:`FORMATS`, or :data:`WITH_SVG`).
    """

    def __init__(self, pool: Pool | None, kinds: tuple[str, ...] = FORMATS) -> None:
        self._pool, self.kinds = pool, kinds
        self._jobs: list[tuple[str, AsyncResult[tuple[str, dict[str, bytes]]] | tuple[Any, ...]]] = []

    def draw(self, name: str, builder: str, args: tuple[Any, ...] = (), kinds: tuple[str, ...] | None = None) -> None:
        """Draw ``{name}.png`` (and ``{name}.svg``) of the figure ``builder(*args)`` (``"module:function"``) in the
        formats ``kinds`` (default: :attr:`kinds`)."""
        job = (builder, args, self.kinds if kinds is None else kinds)
        if self._pool is None:
            self._jobs.append((name, job))  # drawn here, when the files are asked for
        else:
            self._jobs.append((name, self._pool.apply_async(_draw, (name, *job))))

    def files(self) -> dict[str, bytes]:
        """Every figure's files by name (``{name}.png``...), in the order they were handed over."""
        out: dict[str, bytes] = {}
        for name, job in self._jobs:
            _, files = _draw(name, *job) if isinstance(job, tuple) else job.get()
            for fmt, content in files.items():
                out[f"{name}.{fmt}"] = content
        self._jobs.clear()
        return out


@contextlib.contextmanager
def drawing(workers: int | None = None, kinds: tuple[str, ...] = FORMATS) -> Iterator[Drawing]:
    """Up to ``workers`` forked processes (default :data:`FIGURE_WORKERS`: the cores) ready to draw figures,
    each in the formats ``kinds``.

    The workers ignore Ctrl-C, die with this process and are ended when the block is left,
    whatever happens. With one core, without fork, or in a process running other threads
    (a fork could copy a lock another thread holds: a Dask client, say), the figures are
    drawn here when their files are asked for.
    """
    from mobman.workers import pool as workers_pool

    chosen = workers if workers is not None else FIGURE_WORKERS
    n = chosen if chosen is not None else (os.cpu_count() or 1)
    if n <= 1 or "fork" not in multiprocessing.get_all_start_methods() or threading.active_count() > 1:
        yield Drawing(None, kinds)
        return
    with workers_pool(n, initializer=functools.partial(_warm_up, kinds)) as pool:
        yield Drawing(pool, kinds)
        pool.close()
