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
import os
import signal
import sys
from collections.abc import Callable, Iterator
from multiprocessing.pool import Pool

SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


def _start_worker(then: Callable[[], None] | None = None) -> None:  # pragma: no cover - runs in the worker
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C and ends the workers
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # ended by the pool: quietly
    signal.signal(signal.SIGHUP, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, SIGNALS)
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL))  # PR_SET_PDEATHSIG
        if os.getppid() == 1:  # the parent died before prctl
            os._exit(1)
    if then is not None:
        then()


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
