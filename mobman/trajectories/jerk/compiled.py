"""The single-problem planner compiled by numba, for processes that plan many problems.

:mod:`mobman.trajectories.jerk.one_axis` (the time-optimal profile of one problem)
and :mod:`mobman.trajectories.jerk.cruise` (synchronisation's search for a cruise
velocity) are written in the subset of Python that numba compiles; here the
functions of their ``KERNEL`` are compiled from that very source (each one's
code object, with globals that name the compiled callees), so that the
compiled planner and the Python one cannot drift apart (tests compare them
exactly, and with the batch planner, on thousands of problems). Compiled
code is cached beside the source (numba's cache, under names that carry a
digest of every source the kernels are made of: see :func:`_fingerprint`),
so only the first process after an install or a change pays the compilation
(about 5 s on the 2-core machine); later ones load it in about 0.5 s (numba's
import included; ``benchmarks/planning.py``). A loaded planner is also
checked against the Python one on :data:`CHECKS`; on a mismatch the Python
planner stays, with a warning.

Loading pays only for a process that plans many problems, so it is done
when the Python planner has spent :data:`BREAK_EVEN` seconds (the classic
rent-or-buy rule: never more than about twice the better choice made in
hindsight), or on request with :func:`load`; ``BREAK_EVEN = math.inf``
never loads it. Without numba, or with ``NUMBA_DISABLE_JIT=1``, the Python
planner stays.
"""

from __future__ import annotations

import hashlib
import sys
import threading
import types
import warnings
from collections.abc import Callable
from pathlib import Path as FilePath
from typing import Any

import numpy as np

from mobman.trajectories.jerk import cruise, one_axis

BREAK_EVEN = 0.5
"""Seconds the Python planner may spend in a process before the compiled one is loaded (about its loading time)."""

_state: dict[str, Any] = {"spent": 0.0, "tried": False, "many": None}
_LOCK = threading.Lock()


def load() -> bool:
    """Compile (or load from numba's cache) the planner and use it from now on; False without numba.

    Call it before a loop that plans many single problems, so that the loop does not pay the loading.
    Thread-safe: a second caller waits for the first one's loading.
    """
    with _LOCK:
        if not _state["tried"]:
            _state["tried"] = True
            _load()
        return _state["many"] is not None


def _load() -> None:
    try:
        import numba
    except ImportError:
        return
    if getattr(numba.config, "DISABLE_JIT", False):  # NUMBA_DISABLE_JIT=1: njit would hand back the Python functions
        return
    try:
        kernel = _compile(numba, cache=True)
        if not _agrees(kernel):  # (compiling again in this process could link the same stale code)
            raise RuntimeError(f"the compiled planner disagrees with the Python one (numba's cache in {_cache_dir()}?)")
        many = kernel["solve_many"]
        many(*(np.array([x]) for x in CHECKS[0]), np.empty((1, 7)), np.empty(1), np.empty(1))
    except Exception as exc:  # noqa: BLE001 - any numba failure leaves the Python planner, which gives the same
        warnings.warn(f"the planner was not compiled, it stays in Python: {exc}".splitlines()[0], stacklevel=3)
        return
    _state["many"] = many
    one_axis._solve = kernel["solve"]
    cruise._cruise = kernel["cruise_profile"]


CHECKS = (
    (0.0, 0.1, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0),  # VEL
    (0.0, 0.9, 0.5, 0.1, 0.0, 0.0, 2.0, 1.0, 1.0),  # overshoot and come back
    (0.0, 0.8, 0.0, -0.5, -0.3, 0.2, 2.0, 1.0, 1.0),
    (0.0, -0.5, -0.9, 3.0, 0.9, 0.0, 2.0, 1.0, 1.0),
    (1.0, 0.5, 0.0, 1.0, -0.5, 0.0, 2.0, 1.0, 1.0),
    (0.0, 0.0, 1.0, 0.0, 0.0, -1.0, 2.0, 1.0, 1.0),
    (0.0, 0.2, 0.3, 0.05, 0.1, -0.2, 30.0, 5.0, 0.7),
    (-2.0, 3.0, -4.0, 4.0, -2.5, 1.5, 3.0, 6.0, 20.0),
    (0.0, 2.498828432802669, 0.0, -3.398247034771159, 0.0, 0.0, 0.3880129891322052, 1.1905552126828864, 7.22873563),
)
"""Problems on which a loaded planner must give exactly the Python planner's profiles (time-optimal, and
synchronised to 1.5 times that duration)."""


def _agrees(kernel: dict[str, Callable[..., Any]]) -> bool:
    """Do the compiled functions give exactly the Python ones' results on :data:`CHECKS`?"""
    for problem in CHECKS:
        if kernel["solve"](*problem) != one_axis.solve(*problem):
            return False
        found, _, _, duration = one_axis.solve(*problem)
        slower = (*problem, 1.5 * duration)  # synchronised to a longer duration: the cruise search
        if found and kernel["cruise_profile"](*slower) != cruise.cruise_profile(*slower):
            return False
    return True


def _compile(numba: Any, cache: bool) -> dict[str, Callable[..., Any]]:
    """The compiled functions of both kernels, by name (compiled when first called)."""
    namespace = {**vars(one_axis), **vars(cruise)}  # cruise imports what it uses of one_axis: the same objects
    namespace["cbrt"] = numba.njit(cache=cache)(_cbrt)
    kernel = {}
    stamp = _fingerprint(numba)
    for fn in one_axis.KERNEL + cruise.KERNEL:
        clone = types.FunctionType(fn.__code__, namespace, fn.__name__, fn.__defaults__, fn.__closure__)
        clone.__qualname__ = f"{fn.__qualname__}_{stamp}"  # numba names its cache files by the qualified name
        clone.__module__ = fn.__module__
        kernel[fn.__name__] = namespace[fn.__name__] = numba.njit(cache=cache)(clone)
    if len(kernel) != len(one_axis.KERNEL) + len(cruise.KERNEL):
        raise RuntimeError("two kernel functions share a name")
    return kernel


def _fingerprint(numba: Any) -> str:
    """A digest of every source the kernels are compiled from, and numba's version.

    numba checks a cached function against its own source file's stamp only; the kernels also freeze
    constants and inline functions of other modules (``jerk_limited``, ``profile_polynomials``), so the
    digest goes into the compiled functions' names, which name the cache files: a change anywhere
    compiles afresh.
    """
    from mobman.trajectories.jerk import jerk_limited
    from mobman.trajectories.jerk import polynomials as profile_polynomials

    digest = hashlib.sha256(str(numba.__version__).encode())
    for module in (one_axis, cruise, jerk_limited, profile_polynomials, sys.modules[__name__]):
        digest.update(FilePath(module.__file__ or "").read_bytes())
    return digest.hexdigest()[:12]


def _cache_dir() -> str:
    return str(FilePath(one_axis.__file__ or "").parent / "__pycache__")


def _cbrt(x: float) -> float:
    return np.cbrt(x)  # type: ignore[no-any-return]


def loaded() -> bool:
    """Is the compiled planner in use?"""
    return _state["many"] is not None


def spent(seconds: float) -> None:
    """Count time the Python planner spent; load the compiled one once it has spent :data:`BREAK_EVEN`."""
    _state["spent"] += seconds
    if _state["spent"] >= BREAK_EVEN and not _state["tried"]:
        load()


def many() -> Callable[..., Any] | None:
    """The compiled :func:`mobman.trajectories.jerk.one_axis.solve_many`, or None until it is loaded."""
    return _state["many"]
