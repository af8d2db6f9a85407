"""The model's efforts beside the measured ones: differences, correlation and the best-aligning time offset.

For each actuator with a recorded effort (JointState.effort, in mobman's
sign convention), on the samples where both exist: the RMS and the peak of
measured - model, Pearson's correlation, and the time offset that best
aligns them, the shift d [s] that minimises the mean of
(measured(t + d) - model(t))^2 over the overlap, searched over whole grid
steps within +-``max_offset`` and refined by the parabola through the
three best (positive: the measurement lags the model).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Arr = NDArray[np.float64]
MAX_OFFSET = 0.5
"""Offsets searched [s]: at most this far either way (and at most a quarter of the run)."""


@dataclass(frozen=True)
class EffortComparison:
    """One actuator: measured effort against the model's.

    Attributes:
        name, unit: the actuator and its effort unit (N m or N).
        rms, peak: RMS and largest |measured - model| [unit]; peak_time: when [s].
        correlation: Pearson's r (NaN when either is constant); offset: the best-aligning shift [s].
        samples: samples compared.
    """

    name: str
    unit: str
    rms: float
    peak: float
    peak_time: float
    correlation: float
    offset: float
    samples: int


def best_offset(t: Arr, measured: Arr, model: Arr, max_offset: float = MAX_OFFSET) -> float:
    """The shift d [s] minimising mean (measured(t + d) - model(t))^2 on a uniform grid ``t``."""
    step = float(t[1] - t[0])
    most = int(min(max_offset, 0.25 * (t[-1] - t[0])) / step)
    lags = np.arange(-most, most + 1)
    cost = np.empty(lags.size)
    n = len(t)
    for k, lag in enumerate(int(x) for x in lags):
        a = measured[max(lag, 0) : n + min(lag, 0)]
        b = model[max(-lag, 0) : n - max(lag, 0)]
        ok = np.isfinite(a) & np.isfinite(b)
        cost[k] = np.mean((a[ok] - b[ok]) ** 2) if ok.any() else np.inf
    i = int(np.argmin(cost))
    shift = float(lags[i])
    if 0 < i < len(lags) - 1:
        c0, c1, c2 = cost[i - 1], cost[i], cost[i + 1]
        curvature = c0 - 2 * c1 + c2
        if curvature > 0:
            shift += 0.5 * (c0 - c2) / curvature
    return shift * step


def compare_efforts(
    t: Arr, measured: Mapping[str, Arr], model: Arr, actuators: Sequence[str], units: Sequence[str]
) -> tuple[EffortComparison, ...]:
    """Each recorded actuator's comparison; ``model``: (N, m) efforts in ``actuators`` order."""
    out = []
    for k, name in enumerate(actuators):
        if name not in measured:
            continue
        m, f = measured[name], model[:, k]
        ok = np.isfinite(m) & np.isfinite(f)
        if ok.sum() < 3:
            continue
        d = m[ok] - f[ok]
        i = int(np.argmax(np.abs(d)))
        with np.errstate(invalid="ignore", divide="ignore"):
            r = float(np.corrcoef(m[ok], f[ok])[0, 1]) if np.std(m[ok]) > 0 and np.std(f[ok]) > 0 else float("nan")
        out.append(EffortComparison(name, units[k], float(np.sqrt(np.mean(d**2))), float(abs(d[i])),
                                    float(t[ok][i]), r, best_offset(t, m, f), int(ok.sum())))  # fmt: skip
    return tuple(out)


def comparison_table(rows: Sequence[EffortComparison]) -> str:
    """The comparison as a text table (one line per actuator)."""
    if not rows:
        return "measured efforts: none recorded (JointState.effort empty)"
    lines = [
        "measured effort against the model's (measured - model):",
        f"{'actuator':<22} {'RMS':>11} {'peak':>11} {'at t [s]':>9} {'corr.':>8} {'offset [s]':>11}  unit",
    ]
    for c in rows:
        lines.append(f"{c.name:<22} {c.rms:>11.4g} {c.peak:>11.4g} {c.peak_time:>9.2f} {c.correlation:>8.4f} "
                     f"{c.offset:>11.4g}  {c.unit}")  # fmt: skip
    return "\n".join(lines)


def comparison_figure(t: Arr, measured: Mapping[str, Arr], model: Arr, actuators: Sequence[str], units: Sequence[str]):  # type: ignore[no-untyped-def]
    """One panel per recorded actuator: measured and model effort against time."""
    from matplotlib.figure import Figure

    names = [n for n in actuators if n in measured]
    rows = max(len(names), 1)
    fig = Figure(figsize=(8, 1.8 * rows + 0.6), layout="constrained")
    axes = fig.subplots(rows, 1, squeeze=False, sharex=True)[:, 0]
    for ax, name in zip(axes, names):
        k = list(actuators).index(name)
        ax.plot(t, model[:, k], label="model", lw=1.2)
        ax.plot(t, measured[name], label="measured", lw=0.8, alpha=0.8)
        ax.set_ylabel(f"{name}\n[{units[k]}]", fontsize=7)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=7)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle("Measured effort (JointState.effort) against the model's")
    return fig
