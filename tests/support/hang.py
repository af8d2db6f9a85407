"""A hang guard: an alarm that turns a test which never returns into a failure (never a timing check)."""

from __future__ import annotations

import contextlib
import signal
from collections.abc import Iterator


@contextlib.contextmanager
def hang_guard(seconds: float, error: type[BaseException] = TimeoutError) -> Iterator[None]:
    """Raise ``error`` in the main thread if the block runs longer than ``seconds`` [s]; the old handler after."""

    def ring(signum, frame):
        raise error(f"the case ran longer than {seconds} s: a hang")

    old = signal.signal(signal.SIGALRM, ring)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
