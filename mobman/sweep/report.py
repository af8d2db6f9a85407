"""What ``mobman sweep`` writes: the table (Parquet, CSV), summary.txt, figures and kept cases, built in memory.

Figures: ``peak_effort_vs_<key>.png`` per varied key (peak |effort| of every
actuator against that key, infeasible cases red, failed cases left out) and
``pass_fail.png`` (ok / infeasible / error over the first two varied keys).
"""

from __future__ import annotations

import io
import json
import math
import re
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq
from matplotlib.figure import Figure

from mobman.analysis.limits import check_limits, limits_table
from mobman.dynamics.inverse import torques
from mobman.errors import MobmanError
from mobman.files.results import file_checks, layout, result_columns, result_files
from mobman.sweep.cases import build_case
from mobman.sweep.run import SweepRun
from mobman.sweep.spec import Sweep, SweepError

PEAK = "peak_effort_"
STATUS_STYLE = {"ok": ("tab:green", "o"), "infeasible": ("tab:red", "s"), "error": ("black", "x")}


def parquet_bytes(table: pa.Table) -> bytes:
    sink = io.BytesIO()
    pq.write_table(table, sink)
    return sink.getvalue()


def csv_bytes(table: pa.Table) -> bytes:
    sink = io.BytesIO()
    pacsv.write_csv(table, sink)
    return sink.getvalue()


def _actuators(table: pa.Table) -> list[str]:
    return [name[len(PEAK) :] for name in table.column_names if name.startswith(PEAK)]


def summary_text(run: SweepRun) -> str:
    """Counts, the feasible share and the worst case per actuator (largest peak |effort|, smallest margin)."""
    table, sweep = run.table, run.sweep
    rows = table.to_pylist()
    n = len(rows)
    status = [r["status"] for r in rows]
    lines = [
        f"sweep {sweep.source}: {n} cases ({sweep.mode} over {', '.join(sweep.keys)})",
        f"feasible {status.count('ok')} of {n} ({100.0 * status.count('ok') / n:.1f} %), "
        f"infeasible {status.count('infeasible')}, failed {status.count('error')}",
        "",
        f"{'actuator':<24} {'worst peak |effort|':>19} {'margin':>9} {'case':>6}  values",
    ]
    for name in _actuators(table):
        scored = [r for r in rows if r.get(PEAK + name) is not None]
        if not scored:
            continue
        worst = max(scored, key=lambda r: r[PEAK + name])
        values = ", ".join(f"{k}={worst[k]}" for k in sweep.keys)
        margin = worst["effort_margin_" + name]
        lines.append(f"{name:<24} {worst[PEAK + name]:>19.4g} {margin:>9.4g} {worst['case']:>6}  {values}")
    residuals = [r for r in rows if r.get("max_residual") is not None]
    if residuals:
        worst = max(residuals, key=lambda r: r["max_residual"])
        lines.append(f"largest slip residual {worst['max_residual']:.4g} m/s (case {worst['case']})")
    failures = [r for r in rows if r["status"] != "ok"]
    if failures:
        lines.append("")
        lines.append("first cases that are not ok:")
        lines.extend(f"  case {r['case']}: {r['error']}" for r in failures[:10])
    return "\n".join(lines) + "\n"


def _axis(values: list[Any]) -> tuple[np.ndarray, list[str] | None]:
    """Numbers as they are; anything else (tables, names) by the index of its distinct value, with labels."""
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        return np.asarray(values, dtype=float), None
    labels = sorted({str(v) for v in values})
    return np.array([labels.index(str(v)) for v in values], dtype=float), labels


def _label_axis(set_ticks: Any, set_labels: Any, labels: list[str] | None) -> None:
    if labels is not None:
        set_ticks(range(len(labels)))
        set_labels([lab if len(lab) <= 18 else lab[:15] + "..." for lab in labels], rotation=30, fontsize=7)


def peak_figure(table: pa.Table, key: str) -> Figure:
    """Peak |effort| of each actuator against one varied key."""
    names = _actuators(table)
    cols = min(4, max(1, len(names)))
    fig = Figure(figsize=(3.2 * cols, 2.6 * max(1, math.ceil(len(names) / cols))), layout="constrained")
    axes = np.atleast_1d(fig.subplots(max(1, math.ceil(len(names) / cols)), cols, squeeze=False)).ravel()
    x, labels = _axis(table.column(key).to_pylist())
    status = table.column("status").to_pylist()
    for ax, name in zip(axes, names):
        peak = np.array([np.nan if v is None else v for v in table.column(PEAK + name).to_pylist()], dtype=float)
        for kind in ("ok", "infeasible"):
            mask = np.array([s == kind for s in status])
            color, marker = STATUS_STYLE[kind]
            ax.scatter(x[mask], peak[mask], s=10, c=color, marker=marker, label=kind)
        ax.set_title(name, fontsize=8)
        ax.set_ylabel("peak |effort|", fontsize=7)
        ax.tick_params(labelsize=7)
        ax.ticklabel_format(axis="y", useOffset=False)
        ax.grid(True, alpha=0.3)
        _label_axis(ax.set_xticks, ax.set_xticklabels, labels)
    for ax in axes[len(names) :]:
        ax.set_visible(False)
    fig.suptitle(f"peak |effort| [N m or N] against {key}", fontsize=9)
    return fig


def pass_fail_figure(table: pa.Table, keys: tuple[str, ...]) -> Figure:
    """ok / infeasible / error over the first two varied keys (one key: along a line)."""
    fig = Figure(figsize=(6, 4.5), layout="constrained")
    ax = fig.subplots()
    x, xlabels = _axis(table.column(keys[0]).to_pylist())
    if len(keys) > 1:
        y, ylabels = _axis(table.column(keys[1]).to_pylist())
    else:
        y, ylabels = np.zeros_like(x), None
    status = table.column("status").to_pylist()
    for kind, (color, marker) in STATUS_STYLE.items():
        mask = np.array([s == kind for s in status])
        if mask.any():
            ax.scatter(x[mask], y[mask], c=color, marker=marker, s=24, label=f"{kind} ({int(mask.sum())})")
    ax.set_xlabel(keys[0])
    ax.set_ylabel(keys[1] if len(keys) > 1 else "")
    _label_axis(ax.set_xticks, ax.set_xticklabels, xlabels)
    _label_axis(ax.set_yticks, ax.set_yticklabels, ylabels)
    ax.legend(fontsize=8, loc="best")
    ax.grid(True, alpha=0.3)
    ax.set_title("pass / fail" + (" (other keys vary too: points overlap)" if len(keys) > 2 else ""), fontsize=9)
    return fig


def _png(fig: Figure) -> bytes:
    sink = io.BytesIO()
    fig.savefig(sink, format="png", dpi=100)
    return sink.getvalue()


def _file_name(key: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", key)


KEPT_ERRORS = (MobmanError, ArithmeticError, ValueError, RuntimeError, IndexError, KeyError, TypeError)
"""What computing a kept case may raise (as :func:`mobman.sweep.cases.run_case` catches)."""


def kept_case_files(sweep: Sweep, case_ids: list[int], max_samples: int | None = None) -> dict[str, str | bytes]:
    """``cases/<id>/result.csv`` and ``summary.txt`` of the named cases, computed in this process.

    Computed before the sweep runs (``mobman sweep --keep``), so that a case that cannot be kept is a
    :class:`SweepError` naming it before any work. ``max_samples``: the largest time grid of a case.
    """
    files: dict[str, str | bytes] = {}
    for case_id in case_ids:
        if not 0 <= case_id < len(sweep.cases):
            raise SweepError(f"--keep {case_id}: the sweep has cases 0 to {len(sweep.cases) - 1}")
        case = sweep.cases[case_id]  # built alone: a sweep of 10^6 cases is not walked for one
        try:
            scenario = build_case(case.data, sweep.base, f"{sweep.source} {case.label(sweep.keys)}", max_samples)
            result = torques(scenario.robot, scenario.motion())
        except KEPT_ERRORS as exc:
            reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise SweepError(f"--keep {case_id}: {case.label(sweep.keys)} cannot be computed: {reason}") from None
        folder = f"cases/{case_id}"
        robot = scenario.robot
        columns = result_columns(result, layout(robot))
        files.update(result_files(f"{folder}/result", robot, columns, checks=file_checks(scenario.slip_tolerance)))
        header = case.label(sweep.keys) + "\n" + json.dumps(case.data, sort_keys=True) + "\n\n"
        files[f"{folder}/summary.txt"] = header + limits_table(check_limits(result)) + "\n"
    return files


def sweep_files(
    run: SweepRun,
    csv: bool = False,
    figures: bool = True,
    keep: list[int] | None = None,
    kept: dict[str, str | bytes] | None = None,
) -> dict[str, str | bytes]:
    """Every output file of a finished sweep, by name relative to the output directory.

    ``kept``: the files of :func:`kept_case_files` computed before the run (else the cases ``keep`` now).
    """
    files: dict[str, str | bytes] = {"sweep.parquet": parquet_bytes(run.table), "summary.txt": summary_text(run)}
    if csv:
        files["sweep.csv"] = csv_bytes(run.table)
    if figures:
        for key in run.sweep.keys:
            files[f"peak_effort_vs_{_file_name(key)}.png"] = _png(peak_figure(run.table, key))
        files["pass_fail.png"] = _png(pass_fail_figure(run.table, run.sweep.keys))
    files.update(kept if kept is not None else kept_case_files(run.sweep, keep or [], run.max_samples))
    return files


def write_sweep(run: SweepRun, out: str | Path, **kwargs: Any) -> list[Path]:
    """Write :func:`sweep_files` whole (then drop the staging folder); returns the paths written."""
    from mobman.files.output import write_directory
    from mobman.sweep.run import clear_staging

    out = Path(out)
    files = sweep_files(run, **kwargs)
    write_directory(out, files)
    clear_staging(out, run.staging)
    return sorted(out / name for name in files)
