"""One sweep case: build its scenario, run the dynamics, keep one row of figures.

A row holds ``key``, ``ok``, ``status`` ("ok" | "infeasible" | "error"),
``error`` (why not ok, None when ok), ``duration`` [s] and what the metric
functions return. The metric functions are the extension point: each takes
a :class:`CaseContext` and returns named figures (columns); each check
function returns why the case fails, or None. Other analyses (contact: tip
margin, friction) add theirs to :data:`METRICS` and :data:`CHECKS`, or a
sweep passes its own lists. They must be module-level functions (worker
processes and Dask workers import them by name).
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mobman.analysis.limits import ActuatorCheck, check_limits
from mobman.dynamics.inverse import TorqueResult, torques
from mobman.errors import MobmanError
from mobman.files.scenario import Scenario, scenario_from_data
from mobman.robot.robot import Robot, load_robot

Value = float | int | bool | str | None


@dataclass(frozen=True)
class CaseContext:
    """What a metric sees: the case's scenario, its torque result and the actuator checks."""

    scenario: Scenario
    result: TorqueResult
    checks: tuple[ActuatorCheck, ...]


Metric = Callable[[CaseContext], dict[str, Value]]
Check = Callable[[CaseContext], "str | None"]


def actuator_metrics(ctx: CaseContext) -> dict[str, Value]:
    """Per actuator: ``peak_effort_<a>`` [N m or N], ``peak_speed_<a>`` [rad/s or m/s], their margins."""
    out: dict[str, Value] = {}
    for c in ctx.checks:
        out[f"peak_effort_{c.name}"] = c.peak_torque
        out[f"peak_speed_{c.name}"] = c.peak_speed
        out[f"effort_margin_{c.name}"] = c.torque_margin
        out[f"speed_margin_{c.name}"] = c.speed_margin
    return out


def slip_metrics(ctx: CaseContext) -> dict[str, Value]:
    """``max_residual``: the largest |A(q) q_dot| of Eq. (11) [m/s]."""
    return {"max_residual": ctx.result.max_residual[0]}


def limits_check(ctx: CaseContext) -> str | None:
    """The first actuator beyond its URDF effort or velocity limit."""
    for c in ctx.checks:
        if c.torque_margin < 0:
            return f"{c.name} effort {c.peak_torque:.4g} > limit {c.effort_limit:.4g} at t={c.torque_time:.2f} s"
        if c.speed_margin < 0:
            return f"{c.name} speed {c.peak_speed:.4g} > limit {c.velocity_limit:.4g} at t={c.speed_time:.2f} s"
    return None


def slip_check(ctx: CaseContext) -> str | None:
    """A slip residual above the scenario's ``check.slip_tolerance``."""
    residual, at = ctx.result.max_residual
    if residual > ctx.scenario.slip_tolerance:
        return f"slip {residual:.4g} m/s at t={at:.2f} s > tolerance {ctx.scenario.slip_tolerance:g} m/s"
    return None


METRICS: list[Metric] = [actuator_metrics, slip_metrics]
"""Per-case metric functions, in column order (append to extend every sweep)."""
CHECKS: list[Check] = [limits_check, slip_check]
"""Per-case pass/fail checks; a case is ok when none returns a reason."""


@functools.lru_cache(maxsize=8)
def cached_robot(source: str | Path | None, options: tuple[tuple[str, Any], ...]) -> Robot:
    """:func:`load_robot`, once per process and robot (a payload copies the models, never changes these)."""
    return load_robot(source, **dict(options))


def build_case(data: dict[str, Any], base: Path, source: str, max_samples: int | None = None) -> Scenario:
    """The case's scenario (robots come from :func:`cached_robot`).

    ``max_samples``: the largest time grid allowed (default :data:`mobman.motion.MAX_SAMPLES`; ``--max-samples``).
    """
    return scenario_from_data(data, base, source, cached_robot, max_samples)


@dataclass(frozen=True)
class Task:
    """A case as a worker receives it (``max_samples``: its time-grid budget, None for the default)."""

    key: str
    data: dict[str, Any]
    base: Path
    source: str
    max_samples: int | None = None


def run_case(task: Task, metrics: Sequence[Metric], checks: Sequence[Check]) -> dict[str, Value]:
    """The case's row; any error (bad combination, solver failure) becomes ``status = "error"``, never a raise."""
    try:
        scenario = build_case(task.data, task.base, task.source, task.max_samples)
        result = torques(scenario.robot, scenario.motion())
        ctx = CaseContext(scenario, result, tuple(check_limits(scenario.robot, result)))
        figures: dict[str, Value] = {}
        for metric in metrics:
            figures.update(metric(ctx))
        reasons = [r for r in (check(ctx) for check in checks) if r is not None]
    except (MobmanError, ArithmeticError, ValueError, RuntimeError, IndexError, KeyError, TypeError) as exc:
        message = str(exc).splitlines()[0] if str(exc) else ""
        return {"key": task.key, "ok": False, "status": "error", "error": f"{type(exc).__name__}: {message}"}
    row: dict[str, Value] = {
        "key": task.key,
        "ok": not reasons,
        "status": "infeasible" if reasons else "ok",
        "error": "; ".join(reasons) if reasons else None,
        "duration": float(scenario.t[-1] - scenario.t[0]),
    }
    row.update(figures)
    return row


@dataclass(frozen=True)
class Chunk:
    """Cases computed by one task (a worker process or a Dask task)."""

    tasks: tuple[Task, ...]
    metrics: tuple[Metric, ...]
    checks: tuple[Check, ...]


@dataclass(frozen=True)
class ChunkResult:
    """The rows of a chunk, the wall-clock time its worker spent on them and the CPU time it got [s]."""

    rows: tuple[dict[str, Value], ...]
    seconds: float
    cpu_seconds: float


def run_chunk(chunk: Chunk) -> ChunkResult:
    """Every case of a chunk, in order."""
    start, cpu = time.perf_counter(), time.process_time()
    rows = tuple(run_case(task, chunk.metrics, chunk.checks) for task in chunk.tasks)
    return ChunkResult(rows, time.perf_counter() - start, time.process_time() - cpu)
