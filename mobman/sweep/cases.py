"""One sweep case: build its scenario, run the dynamics and the verdict, keep one row of figures.

A row holds ``key``, ``ok``, ``status`` ("ok" | "infeasible" | "error"),
``error`` (why not ok, None when ok), ``duration`` [s] and what the metric
functions return. The metric functions are the extension point: each takes
a :class:`CaseContext` and returns named figures (columns); each check
function returns why the case fails, or None. The default checks read the
case's :class:`mobman.analysis.verdicts.Verdict` (limits, slip, ground contact, the
scenario's and the robot's warnings, cut-off profiles among them), so that a
row is ok exactly when ``mobman torques --strict`` accepts the case. Other
analyses add theirs to :data:`METRICS` and :data:`CHECKS`, or a sweep passes
its own lists. They must be module-level functions (worker processes and
Dask workers import them by name). Warnings the library raises after the
robot is loaded are not caught in a sweep (several cases may run at once in
one process); the scenario's and the robot's are.
"""

from __future__ import annotations

import functools
import os
import threading
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mobman.analysis.contact import ContactError, ContactGeometry, contact_geometry
from mobman.analysis.limits import ActuatorCheck
from mobman.analysis.verdicts import Verdict
from mobman.dynamics.inverse import TorqueResult, torques
from mobman.errors import MobmanError, MobmanWarning
from mobman.files.scenario import RobotOptions, Scenario, scenario_from_data
from mobman.robot.robot import Robot, load_robot

Value = float | int | bool | str | None


@dataclass(frozen=True)
class CaseContext:
    """What a metric sees: the case's scenario, its torque result and the verdict on it."""

    scenario: Scenario
    result: TorqueResult
    verdict: Verdict

    @property
    def checks(self) -> tuple[ActuatorCheck, ...]:
        """Each actuator against its limits (the verdict's)."""
        return self.verdict.checks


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
    """The first actuator beyond its effort, velocity or position limit (the URDF's or the scenario's [limits])."""
    exceeded = ctx.verdict.exceeded
    return exceeded[0].reason() if exceeded else None


def slip_check(ctx: CaseContext) -> str | None:
    """A slip residual above the scenario's ``check.slip_tolerance``."""
    v = ctx.verdict
    if v.slips:
        return f"slip {v.residual:.4g} m/s at t={v.residual_time:.2f} s > tolerance {v.slip_tolerance:g} m/s"
    return None


def ground_check(ctx: CaseContext) -> str | None:
    """The robot tips over or a drive wheel slides (the contact analysis with the scenario's ``ground.mu``)."""
    contact = ctx.verdict.contact
    violations = contact.violations() if contact is not None else []
    return "; ".join(violations) if violations else None


def warnings_check(ctx: CaseContext) -> str | None:
    """What ``mobman torques`` warns of: a cut-off profile, a lift-off, a missing contact analysis..."""
    return "; ".join(ctx.verdict.warnings) if ctx.verdict.warnings else None


METRICS: list[Metric] = [actuator_metrics, slip_metrics]
"""Per-case metric functions, in column order (append to extend every sweep)."""
CHECKS: list[Check] = [limits_check, slip_check, ground_check, warnings_check]
"""Per-case pass/fail checks; a case is ok when none returns a reason (with these: when the verdict is ok)."""


_LOADING = threading.RLock()  # re-entered: the geometry loads its robot


_DIGESTS: dict[tuple[str, int, int, int], str] = {}
"""A URDF's SHA-256 by (path, inode, size, modification time [ns]): read again only once the file changes."""


def file_stamp(source: str | Path | None) -> str | None:
    """The SHA-256 of a robot's URDF file, None for a named robot: part of the caches' keys, so a process that
    outlives an edit of the file (a Dask worker, a library user's) loads it again. Each case asks: the file is
    read again only when its inode, size or modification time changed."""
    if source is None or not str(source).endswith(".urdf"):
        return None
    from mobman.sweep.inputs import file_digest

    try:
        info = os.stat(source)
    except (OSError, ValueError):
        return None  # the loader says why
    key = (str(source), info.st_ino, info.st_size, info.st_mtime_ns)
    if key not in _DIGESTS:
        if len(_DIGESTS) > 64:
            _DIGESTS.clear()
        _DIGESTS[key] = file_digest(Path(), str(source))
    return _DIGESTS[key]


@functools.lru_cache(maxsize=8)
def _loaded(source: str | Path | None, options: RobotOptions, stamp: str | None) -> tuple[Robot, tuple[str, ...]]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = load_robot(source, **dict(options))
    for other in caught:  # mobman's are the verdict's; any other goes on as it came
        if not issubclass(other.category, MobmanWarning):
            warnings.warn_explicit(other.message, other.category, other.filename, other.lineno)
    return robot, tuple(str(w.message) for w in caught if issubclass(w.category, MobmanWarning))


def loaded_robot(source: str | Path | None, options: RobotOptions) -> tuple[Robot, tuple[str, ...]]:
    """:func:`load_robot`, once per process and robot, and the warnings its loading gave (every case gets them)."""
    with _LOADING:
        return _loaded(source, options, file_stamp(source))


def cached_robot(source: str | Path | None, options: RobotOptions) -> Robot:
    """:func:`load_robot`, once per process and robot (a payload copies the models, never changes these)."""
    return loaded_robot(source, options)[0]


@functools.lru_cache(maxsize=8)
def _geometry(source: str | Path | None, options: RobotOptions, stamp: str | None) -> ContactGeometry | None:
    try:
        return contact_geometry(cached_robot(source, options))
    except ContactError:  # the verdict finds it again and says why
        return None


def cached_geometry(source: str | Path | None, options: RobotOptions) -> ContactGeometry | None:
    """The robot's ground contacts, once per process and robot (a payload or [limits] does not move them)."""
    with _LOADING:
        return _geometry(source, options, file_stamp(source))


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
        loaded: list[tuple[str | Path | None, RobotOptions]] = []

        def loader(source: str | Path | None, options: RobotOptions) -> Robot:
            loaded.append((source, options))
            return cached_robot(source, options)

        scenario = scenario_from_data(task.data, task.base, task.source, loader, task.max_samples)
        result = torques(scenario.robot, scenario.motion())
        said = loaded_robot(*loaded[0])[1]
        ctx = CaseContext(scenario, result, scenario.verdict(result, said, cached_geometry(*loaded[0])))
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
