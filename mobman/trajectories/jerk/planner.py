"""The planner in use: the Python one, until the compiled library is built and checked, then that one.

Every planning call goes through :func:`active` (:func:`time_optimal` for one
problem, ``active().solve_many`` for many): a :class:`Planner` holds the
entry points of one implementation, and the compiled one replaces the
Python one as a whole, in :func:`use`, the one place where it is swapped.
Both are the same program (:mod:`mobman.trajectories.jerk.one_axis` and
:mod:`mobman.trajectories.jerk.cruise`, compiled by
:mod:`mobman.trajectories.jerk.compiled`), with the same results to the bit.

No call waits for a compilation. The Python planner counts the time it
spends; after :data:`LOOK_AFTER` seconds it looks for the compiled library
(importing it takes about a millisecond), after :data:`BUILD_AFTER` seconds
without one it starts building it in a subprocess at the lowest priority,
and every :data:`POLL_EVERY` seconds of planning it looks again; meanwhile
the Python planner keeps answering. The thresholds keep each step below a
tenth of the planning time already spent, so a process is never more than
about 10 % slower than with the Python planner alone. A batch
(``solve_many``) planned in Python counts its time every :data:`BATCH_CHUNK`
problems, so a long first batch starts the build midway, and the compiled
planner, once it is in use, plans the rest of that batch. :func:`load` (and
``mobman compile``) builds and loads it at once, waiting for the build. Set
``MOBMAN_PLANNER=python`` to keep the Python planner; without numba the build
fails and the Python planner stays.
"""

from __future__ import annotations

import math
import os
import threading
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from mobman.trajectories.jerk import compiled, cruise, one_axis

LOOK_AFTER = 0.05
"""Seconds of Python planning before the process looks for the compiled library (importing and checking it
costs about 2 ms)."""
BUILD_AFTER = 0.25
"""Seconds of Python planning before a missing library is built in a subprocess (starting it costs a few ms)."""
POLL_EVERY = 0.05
"""Seconds of Python planning between two looks at a running build."""
Profile = tuple[tuple[float, ...], float, float]  # segment durations [s], jerk sign, duration [s]


@dataclass(frozen=True)
class Planner:
    """One implementation of the planner's entry points (see :mod:`mobman.trajectories.jerk.one_axis`).

    Attributes:
        name: "python" or "compiled".
        solve: (p0, v0, a0, pf, vf, af, jmax, amax, vmax) -> (found, 7 segment durations [s], jerk sign,
            duration [s]).
        solve_many: the same for N problems: 9 contiguous float64 arrays (N,), then the outputs seg (N, 7),
            sign (N,) and duration (N,) (NaN segments, sign 1 and an infinite duration where none is found).
        cruise_profile: (the 9 numbers, duration [s]) -> (found, segment durations, segment jerks), a profile
            that cruises and takes exactly that duration (:mod:`mobman.trajectories.jerk.cruise`).
        rest_to_rest_many: (d, jmax, amax, vmax, seg): rest-to-rest segment durations of moves d >= 0 into
            seg (N, 7).
    """

    name: str
    solve: Callable[..., tuple[bool, tuple[float, ...], float, float]]
    solve_many: Callable[..., None]
    cruise_profile: Callable[..., tuple[bool, tuple[float, ...], tuple[float, ...]]]
    rest_to_rest_many: Callable[..., None]


def _timed(fn: Callable[..., Any]) -> Callable[..., Any]:
    """``fn``, counting the time it takes towards loading the compiled planner (:func:`_spent`)."""

    def timed(*args: Any) -> Any:
        start = time.perf_counter()
        out = fn(*args)
        _spent(time.perf_counter() - start)
        return out

    timed.__doc__, timed.__name__ = fn.__doc__, fn.__name__
    return timed


def _python_many(*arrays: Any) -> None:
    """:func:`mobman.trajectories.jerk.one_axis.solve_many` on Python floats (NumPy's scalars are slower), in
    chunks of :data:`BATCH_CHUNK` problems, each counted towards loading the compiled planner (:func:`_spent`):
    a batch that takes long starts the build midway, and the compiled planner, once it is in use, plans the
    rest of the batch (the same profiles to the bit). Nothing waits for the build.

    ``arrays``: p0, v0, a0, pf, vf, af, j, amax, vmax (N,), then the outputs seg (N, 7), sign (N,), total (N,).
    """
    n = len(arrays[11])
    for first in range(0, n, BATCH_CHUNK):
        if _active[0] is not PYTHON:  # the compiled planner came in mid-batch: it plans the rest (views, in place)
            _active[0].solve_many(*(x[first:] for x in arrays))
            return
        start = time.perf_counter()
        _python_rows(*(x[first : first + BATCH_CHUNK] for x in arrays))
        _spent(time.perf_counter() - start)


def _python_rows(*arrays: Any) -> None:
    """:func:`_python_many`'s problems, all in Python (no switch to the compiled planner)."""
    seg, sign, total = arrays[9:]
    for i, problem in enumerate(zip(*(x.tolist() for x in arrays[:9]))):
        found, t, s, d = one_axis.solve(*problem)
        seg[i] = t if found else NAN7
        sign[i], total[i] = (s, d) if found else (1.0, math.inf)


NAN7 = (math.nan,) * 7
BATCH_CHUNK = 256
"""Problems of a batch planned in Python between two looks at the compiled planner (about 25 ms)."""
PYTHON = Planner("python", _timed(one_axis.solve), _python_many, _timed(cruise.cruise_profile),
                 _timed(one_axis.rest_to_rest_many))  # fmt: skip
"""The planner's functions run as Python."""


def _or_python(compiled: Callable[..., Any], python: Callable[..., Any]) -> Callable[..., Any]:
    """``compiled``, answered by ``python`` where it divides by zero.

    Compiled code follows Python's error model and raises ZeroDivisionError where NumPy's floats give an
    infinity (limits such as 1e-300 underflow to 0 in the kernel); the Python planner then gives the same
    non-finite profile the callers refuse in one line.
    """

    def guarded(*args: Any) -> Any:
        try:
            return compiled(*args)
        except ZeroDivisionError:
            return python(*args)

    guarded.__doc__, guarded.__name__ = compiled.__doc__, getattr(compiled, "__name__", "compiled")
    return guarded


def from_library(library: Any) -> Planner:
    """The compiled planner of a library built by :mod:`mobman.trajectories.jerk.compiled`."""
    flat_solve, flat_cruise = library.solve, library.cruise_profile

    def solve(*problem: float) -> tuple[bool, tuple[float, ...], float, float]:
        r = flat_solve(*problem)
        return r[0] != 0.0, r[1:8], r[8], r[9]

    def cruise_profile(*problem: float) -> tuple[bool, tuple[float, ...], tuple[float, ...]]:
        r = flat_cruise(*problem)
        return r[0] != 0.0, r[1:8], r[8:15]

    return Planner(
        "compiled",
        _or_python(solve, one_axis.solve),
        _or_python(library.solve_many, _python_rows),
        _or_python(cruise_profile, cruise.cruise_profile),
        _or_python(library.rest_to_rest_many, one_axis.rest_to_rest_many),
    )


_active = [PYTHON]
_state: dict[str, Any] = {"spent": 0.0, "next": LOOK_AFTER, "build": None}
_LOCK = threading.Lock()


def active() -> Planner:
    """The planner in use."""
    return _active[0]


def use(planner: Planner) -> None:
    """Plan with ``planner`` from now on (the one place where the planner is swapped)."""
    _active[0] = planner
    if planner is not PYTHON:
        _state["next"] = float("inf")


def time_optimal(
    p0: float, v0: float, a0: float, pf: float, vf: float, af: float, jmax: float, amax: float, vmax: float
) -> Profile | None:
    """The time-optimal profile of one problem: (segment durations [s], jerk sign, duration [s]), or None."""
    found, t, sign, total = _active[0].solve(p0, v0, a0, pf, vf, af, jmax, amax, vmax)
    return (t, sign, total) if found else None


def load(wait: bool = True) -> bool:
    """Use the compiled planner: load the library, building it first (in a subprocess, waited for) if it is
    missing. False when it cannot be built (the reason is warned) or with ``MOBMAN_PLANNER=python``."""
    with _LOCK:
        if _active[0] is not PYTHON:
            return True
        if _disabled():
            return False
        if _try_library():
            return True
        if not wait:
            return False
        build = _state["build"]
        if build is None or not build.running():  # (a forked child starts its own: it waits on the lock)
            build = _state["build"] = compiled.start_build()
        if build is None:
            warnings.warn(f"the planner was not compiled: cannot write {compiled.cache_dir()}", stacklevel=2)
            return False
        if build.wait() == compiled.BUSY:
            compiled.wait_for_other_build()
        if _try_library():
            return True
        warnings.warn(f"the planner was not compiled, it stays in Python: {build.failure()}", stacklevel=2)
        _state["next"] = float("inf")
        return False


def _disabled() -> bool:
    return os.environ.get("MOBMAN_PLANNER", "").lower() == "python"


def _try_library() -> bool:
    """Use the compiled library if it is built and checks out; a library that disagrees is warned once."""
    try:
        library = compiled.import_library()
    except RuntimeError as exc:
        warnings.warn(f"{exc}; the planner stays in Python", stacklevel=3)
        _state["next"] = float("inf")
        return False
    if library is None:
        return False
    use(from_library(library))
    return True


def _spent(seconds: float) -> None:
    """Count Python planning time; at the thresholds, look for the library, build it, look again."""
    state = _state
    state["spent"] += seconds
    if state["spent"] < state["next"] or not _LOCK.acquire(blocking=False):
        return
    try:
        _advance(state)
    finally:
        _LOCK.release()


def _advance(state: dict[str, Any]) -> None:
    if _active[0] is not PYTHON or _disabled():
        state["next"] = float("inf")
        return
    if _try_library() or state["next"] == float("inf"):  # in use, or refused
        return
    build = state["build"]
    if build is None:
        if state["spent"] < BUILD_AFTER:
            state["next"] = BUILD_AFTER
            return
        build = state["build"] = compiled.start_build()
        if build is None:  # the cache directory cannot be written: the Python planner stays
            state["next"] = float("inf")
            return
    elif not build.running() and not build.busy_elsewhere():
        state["next"] = float("inf")  # it ended and left no library that checks out: the Python planner stays
        return
    state["next"] = state["spent"] + POLL_EVERY  # (another process building it: its library is looked for)
