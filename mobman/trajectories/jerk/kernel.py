"""The registry of the planner's kernel: functions written in the subset of Python that numba compiles.

``@kernel`` marks a function of the time-optimal planner (and its callees);
:mod:`mobman.trajectories.jerk.compiled` compiles every registered function from
its own source, with the compiled callees in place of the Python ones, so
the compiled planner and the Python one are one program. A function called
from a kernel function must be registered too (numba refuses to compile a
call to a plain Python function, so a missing one cannot go unnoticed).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

F = TypeVar("F", bound=Callable[..., object])

KERNELS: dict[str, Callable[..., object]] = {}
"""The registered functions by name (names are unique: the compiled functions share one namespace)."""


def kernel(fn: F) -> F:
    """Register ``fn`` as a kernel function and return it unchanged (it still runs as Python)."""
    other = KERNELS.get(fn.__name__)
    if other is not None and other.__module__ != fn.__module__:  # (the same module's function again: a reload)
        raise ValueError(f"two kernel functions are named {fn.__name__}: {other.__module__} and {fn.__module__}")
    KERNELS[fn.__name__] = fn
    return fn
